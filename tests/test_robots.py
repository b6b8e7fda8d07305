"""Issue 2: the three robots, checked through the compiled models (CPU only).

Numbers come from ../shared/robot-facts.md (cited by §). ``pytest -s`` prints the standing heights,
the timestep sweep and the C-vs-warp gap that docs/robots.md reports.
"""

from __future__ import annotations

import copy
import json
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest
from omegaconf import OmegaConf

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:  # the package may not be installed in the venv
    sys.path.insert(0, str(REPO))

from tailwarp.robots import (  # noqa: E402
    ARM_JOINT_NAMES,
    LEG_JOINT_NAMES,
    RobotConfigError,
    build_robot,
    decimation,
    describe_robot,
    export_robot,
    load_robot_cfg,
    simulate_stand,
    valid_robots,
)
from tailwarp.robots.assembly import ARM_JOINTS  # noqa: E402
from tailwarp.robots.describe import arm_inertia, arm_pose, clearances  # noqa: E402

ROBOTS = ("none", "widowx", "viperx")
SIM_YAML = REPO / "conf" / "sim" / "default.yaml"
MC_MASS = 8.912  # §A1, MIT dynamics model with rotors


@pytest.fixture(scope="module")
def sim_cfg():
    return OmegaConf.load(SIM_YAML)


@pytest.fixture(scope="module")
def robots(sim_cfg):
    return {n: build_robot(load_robot_cfg(n), sim_cfg) for n in ROBOTS}


def _data(robot, qpos_overrides=None):
    m = robot.mjm
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, robot.nominal_key_id)
    if qpos_overrides is not None:
        d.qpos[:] = qpos_overrides
    mujoco.mj_kinematics(m, d)
    return d


# ----------------------------------------------------------------------------- configs


def test_valid_robots_and_contract(robots):
    assert valid_robots() == sorted(ROBOTS)
    for name, r in robots.items():
        nu = 12 if name == "none" else 18
        assert r.name == name and r.mjm.nu == nu
        assert r.actuated_joint_names == LEG_JOINT_NAMES + (ARM_JOINT_NAMES if nu == 18 else ())
        assert r.leg_ids.tolist() == list(range(12)) and r.arm_ids.tolist() == list(range(12, nu))
        for arr in (r.qpos_adr, r.dof_adr, r.nominal_joint_pos, r.torque_limit, r.kp, r.kd):
            assert arr.shape == (nu,) and not arr.flags.writeable
        assert [r.mjm.geom(g).name for g in r.foot_geom_ids] == ["FR_foot", "FL_foot", "HR_foot", "HL_foot"]
        assert r.mjm.body(r.trunk_body_id).name == "trunk" and r.mjm.geom(r.floor_geom_id).name == "floor"
        # PD law of the contract: position actuators, gear 1, kp, kv = Kd, force clipped at the limit
        m = r.mjm
        np.testing.assert_allclose(m.actuator_gainprm[:, 0], r.kp)
        np.testing.assert_allclose(m.actuator_biasprm[:, :3], np.c_[np.zeros(nu), -r.kp, -r.kd])
        np.testing.assert_allclose(m.actuator_gear[:, 0], 1.0)
        np.testing.assert_allclose(m.actuator_forcerange, np.c_[-r.torque_limit, r.torque_limit])
        assert m.actuator_forcelimited.all()
        np.testing.assert_allclose(r.torque_limit[:12], np.tile([17.0, 17.0, 26.0], 4))  # §A4
        np.testing.assert_allclose(r.nominal_joint_pos[:12], np.tile([0.0, -0.8, 1.6], 4))  # §A7
    np.testing.assert_allclose(robots["widowx"].torque_limit[12:], [4.1, 8.2, 8.2, 4.1, 4.1, 1.5])  # §B7
    np.testing.assert_allclose(robots["viperx"].torque_limit[12:], [10.6, 21.2, 21.2, 10.6, 10.6, 4.1])  # §B7


def test_legs_block_identical_in_all_robot_configs():
    legs = [OmegaConf.to_container(load_robot_cfg(n).legs) for n in ROBOTS]
    assert legs[0] == legs[1] == legs[2]


def test_kv_is_integrated_implicitly(robots):
    """implicitfast puts d(force)/d(qdot) of the position actuators (-kv) and of joint damping into qDeriv."""
    r = robots["widowx"]
    m = r.mjm
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    d = _data(r)
    d.ctrl[:] = r.nominal_joint_pos
    mujoco.mj_step(m, d)
    diag = np.array([
        d.qDeriv[m.D_rowadr[i] + np.flatnonzero(m.D_colind[m.D_rowadr[i]: m.D_rowadr[i] + m.D_rownnz[i]] == i)[0]]
        for i in range(m.nv)
    ])
    np.testing.assert_allclose(diag[r.dof_adr], -(m.dof_damping[r.dof_adr] + r.kd), rtol=1e-9)


def test_decimation(sim_cfg):
    assert decimation(sim_cfg) * sim_cfg.timestep == pytest.approx(sim_cfg.control_dt)
    with pytest.raises(ValueError, match="integer multiple"):
        decimation({"timestep": 0.003, "control_dt": 0.02})


# ----------------------------------------------------------------------------- errors


def test_bad_robot_name_lists_valid_robots(sim_cfg):
    for call in (lambda: load_robot_cfg("tailbot"), lambda: build_robot({"name": "tailbot"}, sim_cfg)):
        with pytest.raises(RobotConfigError, match="tailbot") as e:
            call()
        assert "none, viperx, widowx" in str(e.value)


@pytest.mark.parametrize("part", ["base", "arm"])
def test_missing_mjcf_names_file_and_lists_robots(sim_cfg, part):
    cfg = load_robot_cfg("viperx")
    if part == "base":
        cfg.mjcf = "robots/nowhere/missing.xml"
    else:
        cfg.arm.mjcf = "robots/nowhere/missing.xml"
    with pytest.raises(RobotConfigError) as e:
        build_robot(cfg, sim_cfg)
    msg = str(e.value)
    assert "robots/nowhere/missing.xml" in msg and part in msg and "none, viperx, widowx" in msg


@pytest.mark.parametrize("name", ["widowx", "viperx"])
def test_arm_dynamics_sets(sim_cfg, name):
    """`robot.arm.dynamics` picks the arm's armature and damping: ideal (default) or servo (§B7)."""
    cfg = load_robot_cfg(name)
    assert cfg.arm.dynamics == "ideal"
    arm = lambda r, field: getattr(r.mjm, field)[r.dof_adr[r.arm_ids]]  # noqa: E731
    ideal = build_robot(cfg, sim_cfg)
    np.testing.assert_allclose(arm(ideal, "dof_damping"), 0.1)
    np.testing.assert_allclose(arm(ideal, "dof_armature"), 0.01)
    cfg.arm.dynamics = "servo"
    servo = build_robot(cfg, sim_cfg)
    sets = cfg.arm.dynamics_sets.servo
    np.testing.assert_allclose(arm(servo, "dof_damping"), [sets.damping[j] for j in ARM_JOINTS])
    np.testing.assert_allclose(arm(servo, "dof_armature"), [sets.armature[j] for j in ARM_JOINTS])
    # the legs are untouched by the arm's choice
    legs = ideal.dof_adr[ideal.leg_ids]
    np.testing.assert_array_equal(ideal.mjm.dof_damping[legs], servo.mjm.dof_damping[legs])


def test_arm_dynamics_errors_name_the_setting(sim_cfg):
    cfg = load_robot_cfg("widowx")
    cfg.arm.dynamics = "magic"
    with pytest.raises(RobotConfigError, match=r"dynamics: unknown set 'magic'.*\['ideal', 'servo'\]"):
        build_robot(cfg, sim_cfg)
    cfg = load_robot_cfg("widowx")
    cfg.arm.damping = 0.5  # a second source for the same number
    with pytest.raises(RobotConfigError, match="both directly and through dynamics"):
        build_robot(cfg, sim_cfg)


def test_shank_collision_end_sets_the_capsule_and_is_checked(sim_cfg):
    """`robot.legs.shank_collision_end_m`: each shank capsule runs from the knee to that depth;
    null keeps the MJCF's (0.155 m, what policies trained before session 5 record by omission)."""
    half = lambda r: [float(r.mjm.geom(f"{leg}_shank").size[1]) for leg in ("FR", "FL", "HR", "HL")]  # noqa: E731
    cfg = load_robot_cfg("none")
    assert cfg.legs.shank_collision_end_m == 0.115
    np.testing.assert_allclose(half(build_robot(cfg, sim_cfg)), 0.115 / 2)
    cfg.legs.shank_collision_end_m = None
    np.testing.assert_allclose(half(build_robot(cfg, sim_cfg)), 0.155 / 2)
    cfg.legs.shank_collision_end_m = 0.18  # below the foot sphere's centre (0.175)
    with pytest.raises(RobotConfigError, match=r"shank_collision_end_m = 0.18 must lie in \(0, 0.175\)"):
        build_robot(cfg, sim_cfg)


# ----------------------------------------------------------------------------- mass and inertia


def test_total_masses(robots):
    none, wx, vx = robots["none"], robots["widowx"], robots["viperx"]
    assert none.total_mass_kg == pytest.approx(8.9, abs=0.2) and none.arm_mass_kg == 0.0
    for r, paper in ((wx, 2.35), (vx, 3.6)):  # documented choice: the paper's totals (docs/robots.md)
        chosen = load_robot_cfg(r.name).arm.total_mass_kg
        assert chosen == paper
        assert r.arm_mass_kg == pytest.approx(chosen, rel=0.05)
        assert r.total_mass_kg == pytest.approx(none.total_mass_kg + r.arm_mass_kg, abs=1e-9)
    print(f"\nmasses: none {none.total_mass_kg:.3f} kg, widowx {wx.total_mass_kg:.3f} (arm {wx.arm_mass_kg:.3f}),"
          f" viperx {vx.total_mass_kg:.3f} (arm {vx.arm_mass_kg:.3f})")


def _tensor(ixx, iyy, izz, ixy, ixz, iyz):
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def _lump(parts):
    mass = sum(p[0] for p in parts)
    com = sum(p[0] * np.asarray(p[1], float) for p in parts) / mass
    inertia = np.zeros((3, 3))
    for mb, c, i_b in parts:
        r = np.asarray(c, float) - com
        inertia += i_b + mb * (r @ r * np.eye(3) - np.outer(r, r))
    return mass, com, inertia


def _body_tensor(m, b):
    q = m.body_iquat[b]
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, q)
    R = R.reshape(3, 3)
    return R @ np.diag(m.body_inertia[b]) @ R.T


def _check_body(m, name, mass, com, inertia, scale=1.0):
    b = m.body(name).id
    assert m.body_mass[b] == pytest.approx(mass * scale, rel=1e-6), name
    np.testing.assert_allclose(m.body_ipos[b], com, atol=2e-7, err_msg=name)
    np.testing.assert_allclose(_body_tensor(m, b), inertia * scale, atol=2e-9, rtol=1e-5, err_msg=name)


def test_minicheetah_lumped_inertials(robots):
    """§A3 parts lumped by the parallel-axis theorem; right legs mirrored in y (MIT flipAlongAxis)."""
    m = robots["none"].mjm
    e6 = 1e-6
    rotor_x, rotor_y = _tensor(63, 33, 33, 0, 0, 0) * e6, _tensor(33, 63, 33, 0, 0, 0) * e6
    trunk = _lump([(3.3, (0, 0, 0), _tensor(11253, 36203, 42673, 0, 0, 0) * e6)]
                  + [(0.055, (sx * 0.125, sy * 0.049, 0), rotor_x) for sx in (1, -1) for sy in (1, -1)])
    abad = _lump([(0.54, (0, 0.036, 0), _tensor(381, 560, 444, 58, 0.45, 0.95) * e6), (0.055, (0, 0.04, 0), rotor_y)])
    thigh = list(_lump([(0.634, (0, -0.016, -0.02), _tensor(1983, 2103, 408, 245, -13, -1.5) * e6),
                        (0.055, (0, 0, 0), rotor_y)]))
    thigh[2] = thigh[2] + np.diag([0, 0, 1e-4])  # §A3 finding 1: minimal Izz fix
    shank = (0.064, np.array([0, 0, -0.061]), np.diag([245, 248, 6]) * e6)
    _check_body(m, "trunk", *trunk)
    S = np.diag([1.0, -1.0, 1.0])
    for leg in ("FL", "HL", "FR", "HR"):
        mirror = leg[1] == "R"
        for body, (mass, com, inertia) in (("abad", abad), ("thigh", thigh), ("shank", shank)):
            _check_body(m, f"{leg}_{body}", mass, S @ com if mirror else com, S @ inertia @ S if mirror else inertia)
    ev = np.linalg.eigvalsh(_body_tensor(m, m.body("FL_thigh").id))
    assert ev[0] + ev[1] >= ev[2]  # physical after the fix


# §B4 parts of the fused gripper, in the gripper_link frame (offsets: URDF fixed joints, fingers closed)
_GRIPPER_PARTS = {
    "widowx": [
        (0.072885, (0.021631, 2.5e-7, 0.01141), _tensor(1.836e-5, 2.537e-5, 1.674e-5, 0, -4.3e-7, 0)),
        (0.00434, (0.0485 + 0.000846, -1.7e-6, 4.2e-5), _tensor(1.116e-6, 5.92e-7, 5.74e-7, 0, 0, 3.2e-7)),
        (0.034199, (0.043 + 0.009687, 8e-7, 0.004962), _tensor(2.843e-5, 7.41e-6, 2.860e-5, 0, 1.39e-6, 0)),
        (0.016246, (0.066 + 0.013816, 0.015, 0), _tensor(1.55e-6, 4.73e-6, 3.75e-6, 4.56e-7, 0, 0)),
        (0.016246, (0.066 + 0.013816, -0.015, 0), _tensor(1.55e-6, 4.73e-6, 3.75e-6, -4.56e-7, 0, 0)),
    ],
    "viperx": [
        (0.097666, (0.023001, 0, 0.011523), _tensor(2.436e-5, 3.268e-5, 2.119e-5, 0, -2.8e-7, 0)),
        (0.008009, (0.0485 + 0.002378, 0, 0), _tensor(4.30e-6, 2.04e-6, 2.38e-6, 0, 0, 6.6e-7)),
        (0.150986, (0.042825 + 0.006794, -4e-7, -0.000776), _tensor(3.283e-4, 7.90e-5, 3.095e-4, 0, -1.75e-6, 1.3e-7)),
        (0.034796, (0.0687 + 0.017344, 0.021 - 0.0060692, 0), _tensor(1.255e-5, 2.433e-5, 1.417e-5, 2.40e-6, 0, 0)),
        (0.034796, (0.0687 + 0.017344, -0.021 + 0.0060692, 0), _tensor(1.255e-5, 2.433e-5, 1.417e-5, -2.40e-6, 0, 0)),
    ],
}
_CAD_ARM_MASS = {"widowx": 2.134879, "viperx": 3.738939}  # §B4 link sum without the dummy frames


@pytest.mark.parametrize("name", ["widowx", "viperx"])
def test_fused_gripper_and_mass_scaling(robots, name):
    m = robots[name].mjm
    scale = load_robot_cfg(name).arm.total_mass_kg / _CAD_ARM_MASS[name]
    _check_body(m, "arm_gripper_link", *_lump(_GRIPPER_PARTS[name]), scale=scale)
    mass, _, inertia = _lump(_GRIPPER_PARTS[name])
    ev = np.linalg.eigvalsh(inertia)
    assert ev[0] + ev[1] >= ev[2]
    standalone = mujoco.MjModel.from_xml_path(str(REPO / load_robot_cfg(name).arm.mjcf))
    assert standalone.body_mass.sum() == pytest.approx(_CAD_ARM_MASS[name], abs=1e-9)


@pytest.mark.parametrize("name", ["widowx", "viperx"])
def test_arm_inertia_matches_fact_sheet_tail_numbers(robots, name):
    """§B4 'arm straight and horizontal': inertia about the shoulder axis ~0.18 (WX) / ~0.46 (VX) at CAD mass."""
    r = robots[name]
    scale = load_robot_cfg(name).arm.total_mass_kg / _CAD_ARM_MASS[name]
    ext = arm_inertia(r, arm_pose(r, "extended"))
    expected = {"widowx": 0.18, "viperx": 0.46}[name] * scale
    assert ext["moving_inertia_about_shoulder_axis"] == pytest.approx(expected, rel=0.1)
    nom = arm_inertia(r, arm_pose(r, "nominal"))
    assert max(nom["principal"]) < max(ext["principal"])  # folded is compact
    # the folded arm is central: its COM over the trunk's origin (x, y within 5 mm)
    assert np.abs(nom["com_in_trunk_m"][:2]).max() < 0.005
    print(f"\n{name}: arm COM in trunk {nom['com_in_trunk_m']}, principal about COM nominal {nom['principal']},"
          f" extended {ext['principal']}; about shoulder axis extended {ext['moving_inertia_about_shoulder_axis']}")


# ----------------------------------------------------------------------------- lengths


def test_leg_lengths(robots):
    r = robots["none"]
    m = r.mjm
    q0 = m.key_qpos[r.nominal_key_id].copy()
    q0[r.qpos_adr] = 0.0  # zero configuration: legs straight down (§A2)
    d = _data(r, q0)
    trunk = d.xpos[r.trunk_body_id]
    for leg, side in (("FR", -1), ("FL", 1), ("HR", -1), ("HL", 1)):
        front = 1 if leg[0] == "F" else -1
        abad, hip, knee = (d.xanchor[m.joint(f"{leg}_{j}").id] for j in ("hip_abad", "hip", "knee"))
        np.testing.assert_allclose(abad - trunk, [front * 0.19, side * 0.049, 0], atol=1e-12)  # §A2
        np.testing.assert_allclose(hip - abad, [0, side * 0.062, 0], atol=1e-12)
        assert np.linalg.norm(knee - hip) == pytest.approx(0.209, abs=1e-12)
        foot = m.geom(f"{leg}_foot").id
        contact = d.geom_xpos[foot] - [0, 0, m.geom_size[foot, 0]]
        np.testing.assert_allclose(knee - contact, [0, 0, 0.195], atol=1e-12)  # §A6, §A9
        np.testing.assert_allclose(m.jnt_axis[m.joint(f"{leg}_hip").id], [0, -1, 0])
        np.testing.assert_allclose(m.jnt_axis[m.joint(f"{leg}_knee").id], [0, -1, 0])
        np.testing.assert_allclose(m.jnt_axis[m.joint(f"{leg}_hip_abad").id], [1, 0, 0])
    # nominal stand height from kinematics: 0.209 cos0.8 + 0.175 cos0.8 + 0.02 (§A7)
    assert r.nominal_base_height == pytest.approx((0.209 + 0.175) * np.cos(0.8) + 0.02, abs=1e-9)


# §B3 joint origins (parent -> child) and axes
_ARM_B3 = {
    "widowx": {"shoulder_link": (0, 0, 0.072), "upper_arm_link": (0, 0, 0.03865),
               "upper_forearm_link": (0.04975, 0, 0.25), "lower_forearm_link": (0.175, 0, 0),
               "wrist_link": (0.075, 0, 0), "gripper_link": (0.065, 0, 0), "ee": (0.093575, 0, 0),
               "home_ee": (0.458325, 0, 0.36065)},
    "viperx": {"shoulder_link": (0, 0, 0.079), "upper_arm_link": (0, 0, 0.04805),
               "upper_forearm_link": (0.05955, 0, 0.30), "lower_forearm_link": (0.20, 0, 0),
               "wrist_link": (0.10, 0, 0), "gripper_link": (0.069744, 0, 0), "ee": (0.1072, 0, 0),
               "home_ee": (0.536494, 0, 0.42705)},
}
_ARM_AXES = {"waist": (0, 0, 1), "shoulder": (0, 1, 0), "elbow": (0, 1, 0), "forearm_roll": (1, 0, 0),
             "wrist_angle": (0, 1, 0), "wrist_rotate": (1, 0, 0)}


@pytest.mark.parametrize("name", ["widowx", "viperx"])
def test_arm_joint_offsets_and_mount(robots, name):
    r = robots[name]
    m = r.mjm
    for body, offset in _ARM_B3[name].items():
        if body in ("ee", "home_ee"):
            continue
        np.testing.assert_allclose(m.body("arm_" + body).pos, offset, atol=1e-12, err_msg=body)
    np.testing.assert_allclose(m.site("arm_ee").pos, _ARM_B3[name]["ee"], atol=1e-12)
    for j, axis in _ARM_AXES.items():
        np.testing.assert_allclose(m.jnt_axis[m.joint("arm_" + j).id], axis, err_msg=j)
    # through the kinematics: PoE home pose M (§B1/§B3), arm zero configuration, relative to the arm base
    q = m.key_qpos[r.nominal_key_id].copy()
    q[r.qpos_adr[r.arm_ids]] = 0.0
    d = _data(r, q)
    base = m.body("arm_base_link").id
    R_b = d.xmat[base].reshape(3, 3)
    np.testing.assert_allclose(R_b.T @ (d.site_xpos[r.ee_site_id] - d.xpos[base]), _ARM_B3[name]["home_ee"], atol=1e-9)
    # the arm base sits at the configured mount pose on the trunk
    mount = load_robot_cfg(name).arm.mount
    R_t = d.xmat[r.trunk_body_id].reshape(3, 3)
    np.testing.assert_allclose(R_t.T @ (d.xpos[base] - d.xpos[r.trunk_body_id]), mount.pos, atol=1e-9)
    # joint ranges = firmware/URDF §B5
    ranges = {"widowx": {"shoulder": (-1.88496, 1.98968), "elbow": (-2.14675, 1.60570), "wrist_angle": (-1.74533, 2.14675)},
              "viperx": {"shoulder": (-1.85005, 1.25664), "elbow": (-1.76278, 1.60570), "wrist_angle": (-1.86750, 2.23402)}}
    for j, rng in ranges[name].items():
        np.testing.assert_allclose(m.jnt_range[m.joint("arm_" + j).id], rng)


# ----------------------------------------------------------------------------- standing, collisions


@pytest.mark.parametrize("name", ROBOTS)
def test_stands_two_seconds(robots, name):
    r = robots[name]
    st = simulate_stand(r, seconds=2.0)
    print(f"\nstand {name}: trunk height {st['trunk_height_m']:.4f} m (kinematic nominal {r.nominal_base_height:.4f}),"
          f" tilt {st['tilt_deg']:.2f} deg, pitch {st['pitch_deg']:.2f} deg, max leg joint error"
          f" {st['max_leg_joint_error_rad']:.3f} rad, arm {st['max_arm_joint_error_rad']}")
    assert st["trunk_height_m"] > 0.20
    assert st["tilt_deg"] < 10.0
    assert st["non_foot_contacts"] == []
    assert st["max_speed"] < 0.05  # settled
    if len(r.arm_ids):  # the folded arm sags under Kp 17 but stays off its joint limits (config comment)
        m = r.mjm
        d = mujoco.MjData(m)
        mujoco.mj_resetDataKeyframe(m, d, r.nominal_key_id)
        for _ in range(round(2.0 / m.opt.timestep)):
            mujoco.mj_step(m, d)
        q = d.qpos[r.qpos_adr[r.arm_ids]]
        lo, hi = r.joint_range[r.arm_ids].T
        assert np.minimum(q - lo, hi - q).min() > 0.1


@pytest.mark.parametrize("name", ["widowx", "viperx"])
def test_folded_arm_clear_of_trunk_and_legs(robots, name):
    cl = clearances(robots[name])
    assert min(cl.values()) > 0.03, cl


def test_collision_bits(robots):
    """The collision design of tailwarp/robots/assembly.py, read back from the compiled model."""
    m = robots["viperx"].mjm

    def collide(a, b):
        ga, gb = m.geom(a).id, m.geom(b).id
        return bool(m.geom_contype[ga] & m.geom_conaffinity[gb] or m.geom_contype[gb] & m.geom_conaffinity[ga])

    on = [("floor", "FR_foot"), ("floor", "trunk"), ("floor", "HL_thigh"), ("floor", "arm_gripper"),
          ("trunk", "arm_upper_arm"), ("trunk", "arm_gripper"), ("FR_thigh", "arm_gripper"), ("HL_shank", "arm_wrist")]
    off = [("trunk", "FR_thigh"), ("trunk", "FL_foot"), ("FR_shank", "HR_foot"), ("FL_thigh", "FR_thigh"),
           ("arm_upper_arm", "arm_gripper"), ("arm_base", "arm_wrist")]
    assert all(collide(a, b) for a, b in on)
    assert not any(collide(a, b) for a, b in off)
    visual = [g for g in range(m.ngeom) if m.geom_group[g] == 2]
    assert visual and all(m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0 for g in visual)
    assert m.geom_priority[m.geom("floor").id] > m.geom_priority.max(initial=0) - 1


# ----------------------------------------------------------------------------- timestep


def _scenario(robot, dt, kind, seed, control_dt):
    """Stress one model at timestep dt; returns the largest speed seen and whether anything blew up."""
    m = copy.copy(robot.mjm)
    m.opt.timestep = dt
    d = mujoco.MjData(m)
    rng = np.random.default_rng(seed)
    mujoco.mj_resetDataKeyframe(m, d, robot.nominal_key_id)
    nom = robot.nominal_joint_pos
    if kind == "drop":  # the paper's aerial task: fall from 1.5 m, any orientation, tumbling
        d.qpos[2] = 1.5
        quat = rng.normal(size=4)
        d.qpos[3:7] = quat / np.linalg.norm(quat)
        d.qvel[3:6] = rng.uniform(-5, 5, 3)
    per = round(control_dt / dt)
    maxv, pen = 0.0, 0.0
    for i in range(round(3.0 / dt)):
        if i % per == 0:
            if kind == "drop" and i * dt >= 1.0:
                d.ctrl[:] = nom  # after the landing: hold the stand and settle
            elif kind == "aggressive":  # the policy's action bound: nominal +- 0.3 * 3
                d.ctrl[:] = nom + 0.9 * rng.uniform(-1, 1, nom.size)
            else:  # early-training exploration: q_des = nominal + 0.3 * N(0, 1)
                d.ctrl[:] = nom + 0.3 * np.clip(rng.normal(size=nom.size), -3, 3)
        mujoco.mj_step(m, d)
        if not (np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all()):
            return {"ok": False, "maxv": np.inf, "pen": np.inf, "endv": np.inf, "warn": 0, "ncon": 0, "nefc": 0}
        maxv = max(maxv, float(np.abs(d.qvel).max()))
        if d.ncon:
            pen = max(pen, float(-d.contact.dist[: d.ncon].min()))
    warn = int(sum(d.warning[w].number for w in range(len(d.warning))))
    return {"ok": True, "maxv": maxv, "pen": pen, "endv": float(np.abs(d.qvel).max()), "warn": warn}


def test_timestep_stability_sweep(robots, sim_cfg):
    """The chosen timestep is clean for every robot, and twice it still does not blow up (the margin).

    Clean: finite state, no MuJoCo warnings, no speed above 100 rad/s (the legs' no-load speed is
    40 rad/s, §A4), the dropped robots settle, and the standing height equals the 0.002 s reference
    within 1 mm.
    """
    chosen = float(sim_cfg.timestep)
    cdt = float(sim_cfg.control_dt)
    sweep = sorted({0.002, 0.004, 0.005, 0.01, chosen, 2 * chosen})
    seeds = range(3)
    print(f"\ntimestep sweep (chosen {chosen}); per robot and dt: stand height, max |qvel| over policy-noise /"
          " aggressive / 1.5 m drop runs, max penetration, max |qvel| 2 s after landing")
    results = {}
    for name, r in robots.items():
        ref = simulate_stand(r, timestep=0.002)["trunk_height_m"]
        for dt in sweep:
            if abs(round(cdt / dt) * dt - cdt) > 1e-9:
                continue
            runs = {k: [_scenario(r, dt, k, s, cdt) for s in seeds] for k in ("policy", "aggressive", "drop")}
            allruns = [o for v in runs.values() for o in v]
            height = simulate_stand(r, timestep=dt)["trunk_height_m"]
            res = {
                "finite": all(o["ok"] for o in allruns),
                "maxv": max(o["maxv"] for o in allruns),
                "pen": max(o["pen"] for o in allruns),
                "settle": max(o["endv"] for o in runs["drop"]),
                "warn": sum(o["warn"] for o in allruns),
                "dz": abs(height - ref),
            }
            results[name, dt] = res
            print(f"  {name:7s} dt {dt:.3f}: stand {height:.4f} m, max|qvel| {res['maxv']:7.1f},"
                  f" pen {1000 * res['pen']:5.1f} mm, settle {res['settle']:.3f}, warnings {res['warn']},"
                  f" finite {res['finite']}")
    for name in robots:
        c = results[name, chosen]
        assert c["finite"] and c["warn"] == 0 and c["maxv"] < 100 and c["settle"] < 0.5 and c["dz"] < 1e-3, (name, c)
        assert results[name, 2 * chosen]["finite"], (name, "no margin at 2x the chosen timestep")


# ----------------------------------------------------------------------------- C vs warp


def test_c_mujoco_and_mujoco_warp_agree(robots):
    """200 steps from a drop onto the ground with moving PD targets, C (float64) vs mujoco_warp CPU (float32)."""
    wp = pytest.importorskip("warp")
    mjw = pytest.importorskip("mujoco_warp")
    wp.config.quiet = True
    worst = {}
    with wp.ScopedDevice("cpu"):
        for name, r in robots.items():
            m = r.mjm
            d = mujoco.MjData(m)
            mujoco.mj_resetDataKeyframe(m, d, r.nominal_key_id)
            d.qpos[2] += 0.03  # start 3 cm up: impact, then contact with the ground
            d.ctrl[:] = r.nominal_joint_pos
            mujoco.mj_forward(m, d)
            mw = mjw.put_model(m)
            dw = mjw.put_data(m, d, nworld=1, nconmax=32, njmax=128)
            mjw.step(mw, dw)  # compile outside the capture, then reset the state
            dw = mjw.put_data(m, d, nworld=1, nconmax=32, njmax=128)
            with wp.ScopedCapture() as cap:
                mjw.step(mw, dw)
            gap, ncon = 0.0, 0
            amp = 0.2 * np.sin(np.arange(m.nu))  # a different phase per joint
            for i in range(200):
                ctrl = r.nominal_joint_pos + amp * np.sin(2 * np.pi * 2.0 * i * m.opt.timestep)
                d.ctrl[:] = ctrl
                dw.ctrl.assign(ctrl[None].astype(np.float32))
                mujoco.mj_step(m, d)
                wp.capture_launch(cap.graph)
                gap = max(gap, float(np.abs(dw.qpos.numpy()[0] - d.qpos).max()))
                ncon = max(ncon, d.ncon)
            assert ncon >= 4  # it did land on its feet
            worst[name] = gap
    print(f"\nC vs mujoco_warp (CPU) max |dqpos| over 200 steps: {json.dumps({k: f'{v:.2e}' for k, v in worst.items()})}")
    assert max(worst.values()) < 1e-3


# ----------------------------------------------------------------------------- describe, export


@pytest.mark.parametrize("name", ROBOTS)
def test_describe_is_json(sim_cfg, name):
    desc = json.loads(json.dumps(describe_robot(load_robot_cfg(name), sim_cfg)))
    for key in ("robot", "total_mass_kg", "arm_mass_kg", "nq", "nv", "nu", "joints", "arm_inertia_about_com_kgm2"):
        assert key in desc
    assert desc["robot"] == name and len(desc["joints"]) == desc["nu"]
    assert {"name", "range", "torque_limit"} <= set(desc["joints"][0])
    if name == "none":
        assert desc["arm_mass_kg"] == 0 and desc["arm_inertia_about_com_kgm2"] is None
    else:
        for pose in ("nominal", "extended"):
            t = np.array(desc["arm_inertia_about_com_kgm2"][pose]["tensor_trunk_frame"])
            assert t.shape == (3, 3) and np.allclose(t, t.T)


@pytest.mark.parametrize("name", ROBOTS)
def test_export_round_trip(robots, sim_cfg, name, tmp_path):
    path = export_robot(load_robot_cfg(name), sim_cfg, tmp_path / f"{name}.xml")
    m2 = mujoco.MjModel.from_xml_path(str(path))
    m = robots[name].mjm
    assert (m2.nq, m2.nv, m2.nu, m2.ngeom, m2.nkey) == (m.nq, m.nv, m.nu, m.ngeom, m.nkey)
    assert m2.opt.timestep == m.opt.timestep and m2.opt.integrator == m.opt.integrator
    # MjSpec.to_xml writes 6 significant digits
    np.testing.assert_allclose(m2.body_mass, m.body_mass, rtol=1e-5)
    np.testing.assert_allclose(m2.body_inertia, m.body_inertia, rtol=1e-5, atol=1e-8)
    np.testing.assert_allclose(m2.actuator_biasprm, m.actuator_biasprm)
    np.testing.assert_allclose(m2.actuator_forcerange, m.actuator_forcerange)
    np.testing.assert_allclose(m2.dof_armature, m.dof_armature)
    np.testing.assert_array_equal(m2.geom_contype, m.geom_contype)
    traj = []
    for model in (m, m2):
        d = mujoco.MjData(model)
        mujoco.mj_resetDataKeyframe(model, d, 0)
        for _ in range(100):
            mujoco.mj_step(model, d)
        traj.append(d.qpos.copy())
    # the settling stand amplifies the 1e-7 rounding of the written numbers (dry joint friction)
    np.testing.assert_allclose(traj[0], traj[1], atol=1e-3)
