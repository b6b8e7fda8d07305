"""What the assembled robot is: masses, joints, arm inertia, clearance, and how it stands.

``describe_robot`` backs ``python -m tailwarp mode=describe``; everything it returns is plain JSON.
"""

from __future__ import annotations

import copy
from typing import Any

import mujoco
import numpy as np

from .assembly import ARM_PREFIX, RobotModel, build_robot


def arm_pose(robot: RobotModel, name: str) -> np.ndarray:
    """Arm joint angles (actuator order) of a named pose.

    ``nominal``  the configured folded pose.
    ``extended`` arm straight and horizontal, pointing backward (a tail): the shoulder puts the
                 shoulder-to-elbow segment (x_e, 0, z_e) of §B3 horizontal, the elbow lines the
                 forearm up with it, everything else 0.
    """
    q = robot.nominal_joint_pos[robot.arm_ids].copy()
    if name == "nominal":
        return q
    if name != "extended":
        raise ValueError(f"unknown arm pose {name!r} (nominal, extended)")
    m = robot.mjm
    elbow = m.body(ARM_PREFIX + "upper_forearm_link").pos  # shoulder-to-elbow offset (§B3)
    lean = np.arctan2(elbow[0], elbow[2])  # the upper arm's L offset from its axis
    q[:] = 0.0
    q[1] = -(np.pi / 2 + lean)  # shoulder: segment horizontal, pointing -x
    q[2] = -(np.pi / 2 - lean)  # elbow: forearm along the segment
    return q


def _posed_data(robot: RobotModel, q_arm: np.ndarray | None = None) -> mujoco.MjData:
    m = robot.mjm
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, robot.nominal_key_id)
    if q_arm is not None:
        d.qpos[robot.qpos_adr[robot.arm_ids]] = q_arm
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    return d


def arm_inertia(robot: RobotModel, q_arm: np.ndarray) -> dict[str, Any]:
    """The whole arm's (base link included) mass, COM and inertia about its COM, in the trunk frame."""
    m = robot.mjm
    d = _posed_data(robot, q_arm)
    ids = robot.arm_body_ids
    R_t, p_t = d.xmat[robot.trunk_body_id].reshape(3, 3), d.xpos[robot.trunk_body_id]
    mass = m.body_mass[ids]
    com_w = (mass[:, None] * d.xipos[ids]).sum(0) / mass.sum()
    inertia = np.zeros((3, 3))
    for b, mb in zip(ids, mass):
        R = d.ximat[b].reshape(3, 3)
        r = d.xipos[b] - com_w
        inertia += R @ np.diag(m.body_inertia[b]) @ R.T + mb * (r @ r * np.eye(3) - np.outer(r, r))
    inertia_t = R_t.T @ inertia @ R_t
    # inertia of the parts that the shoulder moves, about the shoulder axis (compare §B4: WX ~0.18, VX ~0.46 at CAD mass)
    sh = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, ARM_PREFIX + "shoulder")
    up = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, ARM_PREFIX + "upper_arm_link")
    axis, anchor = d.xaxis[sh], d.xanchor[sh]
    moving = [b for b in ids if b >= up]
    i_axis = 0.0
    for b in moving:
        R = d.ximat[b].reshape(3, 3)
        r = d.xipos[b] - anchor
        r_perp = r - (r @ axis) * axis
        i_axis += axis @ R @ np.diag(m.body_inertia[b]) @ R.T @ axis + m.body_mass[b] * r_perp @ r_perp
    return {
        "mass_kg": float(mass.sum()),
        "com_in_trunk_m": (R_t.T @ (com_w - p_t)).round(5).tolist(),
        "tensor_trunk_frame": inertia_t.round(6).tolist(),
        "principal": np.linalg.eigvalsh(inertia_t).round(6).tolist(),
        "moving_inertia_about_shoulder_axis": round(float(i_axis), 5),
    }


def clearances(robot: RobotModel, q_arm: np.ndarray | None = None, distmax: float = 0.2) -> dict[str, float]:
    """Smallest distance (m) from each collidable arm geom to the trunk and leg geoms, at the nominal stand."""
    m = robot.mjm
    d = _posed_data(robot, q_arm)
    arm_geoms = [g for g in range(m.ngeom) if m.geom_bodyid[g] in set(robot.arm_body_ids.tolist()) and m.geom_contype[g]]
    body_geoms = [
        g for g in range(m.ngeom)
        if m.geom_contype[g] and g != robot.floor_geom_id and m.geom_bodyid[g] not in set(robot.arm_body_ids.tolist())
    ]
    base = m.body(ARM_PREFIX + "base_link").id if len(robot.arm_body_ids) else -1
    out = {}
    for g in arm_geoms:
        if m.geom_bodyid[g] == base:
            continue  # the base sits on the trunk (parent-child, never collides)
        dist = min(mujoco.mj_geomDistance(m, d, g, h, distmax, None) for h in body_geoms)
        out[m.geom(g).name] = round(float(dist), 4)
    return out


def simulate_stand(robot: RobotModel, seconds: float = 2.0, timestep: float | None = None) -> dict[str, Any]:
    """Hold the nominal pose with the PD actuators on flat ground (C MuJoCo) from the nominal keyframe.

    Returns the trunk height and tilt at the end, the largest leg-joint error, and every geom pair
    that touched other than foot-floor at any step.
    """
    m = robot.mjm if timestep is None else _copy_with_timestep(robot.mjm, timestep)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, robot.nominal_key_id)
    d.ctrl[:] = robot.nominal_joint_pos
    allowed = {frozenset((robot.floor_geom_id, int(f))) for f in robot.foot_geom_ids}
    touched: set[tuple[str, str]] = set()
    for _ in range(round(seconds / m.opt.timestep)):
        mujoco.mj_step(m, d)
        for g1, g2 in d.contact.geom[: d.ncon]:
            if frozenset((int(g1), int(g2))) not in allowed:
                touched.add(tuple(sorted((m.geom(g1).name, m.geom(g2).name))))
    q = d.qpos[robot.qpos_adr]
    err = q - robot.nominal_joint_pos
    R = d.xmat[robot.trunk_body_id].reshape(3, 3)
    return {
        "seconds": seconds,
        "timestep": float(m.opt.timestep),
        "trunk_height_m": round(float(d.xpos[robot.trunk_body_id][2]), 4),
        "tilt_deg": round(float(np.degrees(np.arccos(np.clip(R[2, 2], -1.0, 1.0)))), 3),
        "pitch_deg": round(float(np.degrees(np.arcsin(np.clip(-R[2, 0], -1.0, 1.0)))), 3),
        "max_leg_joint_error_rad": round(float(np.abs(err[robot.leg_ids]).max()), 4),
        "max_arm_joint_error_rad": round(float(np.abs(err[robot.arm_ids]).max()), 4) if len(robot.arm_ids) else None,
        "max_speed": round(float(np.abs(d.qvel).max()), 5),
        "non_foot_contacts": sorted("|".join(p) for p in touched),
    }


def _copy_with_timestep(mjm: mujoco.MjModel, timestep: float) -> mujoco.MjModel:
    m = copy.copy(mjm)  # the robot's own model stays untouched
    m.opt.timestep = timestep
    return m


def describe_robot(robot_cfg: Any, sim_cfg: Any) -> dict[str, Any]:
    """JSON-able description of the assembled robot (``python -m tailwarp mode=describe``)."""
    robot = build_robot(robot_cfg, sim_cfg)
    m = robot.mjm
    has_arm = len(robot.arm_ids) > 0
    out: dict[str, Any] = {
        "robot": robot.name,
        "total_mass_kg": round(robot.total_mass_kg, 4),
        "arm_mass_kg": round(robot.arm_mass_kg, 4),
        "nq": int(m.nq),
        "nv": int(m.nv),
        "nu": int(m.nu),
        "nbody": int(m.nbody),
        "ngeom": int(m.ngeom),
        "timestep": float(m.opt.timestep),
        "nominal_base_height_m": round(robot.nominal_base_height, 4),
        "joints": [
            {
                "name": n,
                "range": [round(float(x), 5) for x in robot.joint_range[i]],
                "torque_limit": float(robot.torque_limit[i]),
                "kp": float(robot.kp[i]),
                "kd": float(robot.kd[i]),
                "nominal": round(float(robot.nominal_joint_pos[i]), 5),
                "armature": float(m.dof_armature[robot.dof_adr[i]]),
                "damping": float(m.dof_damping[robot.dof_adr[i]]),
                "frictionloss": float(m.dof_frictionloss[robot.dof_adr[i]]),
            }
            for i, n in enumerate(robot.actuated_joint_names)
        ],
        "arm_inertia_about_com_kgm2": None,
        "standing": simulate_stand(robot),
    }
    if has_arm:
        out["arm_inertia_about_com_kgm2"] = {
            "about": "whole arm (base link included) about its own COM, trunk frame (x fwd, y left, z up); "
            "'principal' = eigenvalues of the tensor",
            **{pose: {"q_arm": arm_pose(robot, pose).round(5).tolist(), **arm_inertia(robot, arm_pose(robot, pose))}
               for pose in ("nominal", "extended")},
        }
        out["arm_clearance_nominal_m"] = clearances(robot)
    return out
