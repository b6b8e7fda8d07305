"""Assemble the Mini Cheetah, optionally with a WidowX 250s / ViperX 300s arm, into one MjModel.

``build_robot(robot_cfg, sim_cfg) -> RobotModel`` is the contract of docs/architecture.md.
One MJCF file per robot part lives under ``robots/``; the arm is attached to the trunk's mount
site with ``MjSpec.attach`` (no hand-merged copies). Everything that is a choice rather than a
fact of the hardware's geometry (joint dynamics, PD gains, torque limits, the mount pose, the
nominal pose, the arm's total mass, the simulation options) comes from the configs
``conf/robot/<name>.yaml`` and ``conf/sim/*.yaml``.

Collision design (the one place it is stated; docs/robots.md repeats it)
-----------------------------------------------------------------------
Each geom's ``contype`` is its own group bit and its ``conaffinity`` the bits it may touch
(MuJoCo collides a pair when ``type_a & aff_b or type_b & aff_a``):

    group  bit  geoms                               collides with
    floor   1   the plane                           trunk, legs, arm
    trunk   2   trunk box                           floor, arm
    legs    4   thigh and shank capsules, feet      floor, arm
    arm     8   every arm link (base..gripper)      floor, trunk, legs

* Feet are the only intended ground contacts. The trunk, thighs, shanks and arm still collide
  with the floor, so falls and landings are physical; the env's terminations and rewards detect
  them (every geom that touches the floor and is not in ``foot_geom_ids``).
* The arm may hit the ground (landings, self-righting) and may hit the trunk and the legs.
  In the nominal (folded) pose it touches nothing: tests/test_robots.py checks that no
  contact other than feet-floor occurs while standing.
* Off: legs vs trunk, legs vs legs, arm vs arm (adjacent links overlap at the joints and the
  servo ranges keep distant links apart), and the arm's base vs the trunk (parent and child,
  which MuJoCo filters anyway). Visual-only geoms have contype = conaffinity = 0.
* The floor has ``priority`` 1, so its friction (``sim.floor_friction``) and contact softness
  (``sim.floor_solref``) are those of every floor contact, whatever the robot geoms' own values.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

REPO_ROOT = Path(__file__).resolve().parents[2]
CONF_ROBOT_DIR = REPO_ROOT / "conf" / "robot"

LEGS = ("FR", "FL", "HR", "HL")
LEG_JOINTS = ("hip_abad", "hip", "knee")
ARM_JOINTS = ("waist", "shoulder", "elbow", "forearm_roll", "wrist_angle", "wrist_rotate")
ARM_PREFIX = "arm_"
LEG_JOINT_NAMES = tuple(f"{leg}_{j}" for leg in LEGS for j in LEG_JOINTS)
ARM_JOINT_NAMES = tuple(ARM_PREFIX + j for j in ARM_JOINTS)

TRUNK_BODY = "trunk"
MOUNT_SITE = "arm_mount"
FOOT_GEOMS = tuple(f"{leg}_foot" for leg in LEGS)
FLOOR_GEOM = "floor"
NOMINAL_KEY = "nominal"

# collision group bits, see the module docstring
FLOOR_BIT, TRUNK_BIT, LEG_BIT, ARM_BIT = 1, 2, 4, 8

_INTEGRATORS = {
    "euler": mujoco.mjtIntegrator.mjINT_EULER,
    "rk4": mujoco.mjtIntegrator.mjINT_RK4,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
}
_SOLVERS = {"newton": mujoco.mjtSolver.mjSOL_NEWTON, "cg": mujoco.mjtSolver.mjSOL_CG}
_CONES = {"pyramidal": mujoco.mjtCone.mjCONE_PYRAMIDAL, "elliptic": mujoco.mjtCone.mjCONE_ELLIPTIC}


class RobotConfigError(ValueError):
    """A robot config names an unknown robot, a missing MJCF file, or a malformed setting."""


@dataclasses.dataclass(frozen=True)
class RobotModel:
    """The assembled robot (docs/architecture.md). Arrays are numpy and read-only."""

    name: str
    mjm: mujoco.MjModel
    actuated_joint_names: tuple[str, ...]
    qpos_adr: np.ndarray  # [nu] int
    dof_adr: np.ndarray  # [nu] int
    leg_ids: np.ndarray  # indices into the actuated list (0..11)
    arm_ids: np.ndarray  # (12..17), empty for robot=none
    nominal_joint_pos: np.ndarray  # [nu] rad
    torque_limit: np.ndarray  # [nu] N m
    kp: np.ndarray  # [nu] N m / rad
    kd: np.ndarray  # [nu] N m s / rad
    trunk_body_id: int
    foot_geom_ids: np.ndarray  # [4] FR, FL, HR, HL
    floor_geom_id: int
    nominal_base_height: float  # m, trunk height with the feet touching the ground in the nominal pose
    total_mass_kg: float
    arm_mass_kg: float
    # beyond the contract
    joint_range: np.ndarray  # [nu, 2] rad
    arm_body_ids: np.ndarray  # bodies of the arm (base link first), empty for robot=none
    ee_site_id: int  # the arm's gripper tip site (URDF ee_gripper), -1 for robot=none
    nominal_key_id: int  # keyframe "nominal": trunk at nominal_base_height, joints at nominal


# ----------------------------------------------------------------------------- config helpers


def valid_robots() -> list[str]:
    """Robot names that have a config file ``conf/robot/<name>.yaml`` (files starting with _ excluded)."""
    return sorted(p.stem for p in CONF_ROBOT_DIR.glob("*.yaml") if not p.stem.startswith("_"))


def _valid_list() -> str:
    return ", ".join(valid_robots()) or "(none found in conf/robot/)"


def load_robot_cfg(name: str) -> Any:
    """Load ``conf/robot/<name>.yaml`` with OmegaConf (what Hydra would compose for ``robot=<name>``)."""
    from omegaconf import OmegaConf

    path = CONF_ROBOT_DIR / f"{name}.yaml"
    if name.startswith("_") or not path.is_file():
        raise RobotConfigError(f"unknown robot {name!r} (no {path}); valid robots: {_valid_list()}")
    return OmegaConf.load(path)


def resolve_path(path: str | Path) -> Path:
    """MJCF paths in the configs are relative to the repo root (not the cwd, which Hydra may change)."""
    p = Path(path).expanduser()
    return p if p.is_absolute() else REPO_ROOT / p


def _plain(cfg: Any) -> dict:
    if cfg is None:
        return {}
    if isinstance(cfg, Mapping) and not hasattr(cfg, "_metadata"):
        return dict(cfg)
    from omegaconf import OmegaConf

    return OmegaConf.to_container(cfg, resolve=True)  # DictConfig


def _get(cfg: Mapping, key: str, where: str) -> Any:
    if key not in cfg or cfg[key] is None:
        raise RobotConfigError(f"{where}: missing setting {key!r}")
    return cfg[key]


def _per_joint(value: Any, joints: tuple[str, ...], where: str) -> np.ndarray:
    """A scalar applies to every joint; a mapping must name each joint exactly once."""
    if isinstance(value, Mapping):
        if set(value) != set(joints):
            raise RobotConfigError(f"{where}: expected keys {list(joints)}, got {list(value)}")
        return np.array([float(value[j]) for j in joints])
    if isinstance(value, (int, float)):
        return np.full(len(joints), float(value))
    raise RobotConfigError(f"{where}: expected a number or a mapping over {list(joints)}, got {value!r}")


def _mjcf(path: Any, robot: str, what: str) -> mujoco.MjSpec:
    p = resolve_path(path)
    if not p.is_file():
        raise RobotConfigError(
            f"robot {robot!r}: {what} MJCF file {p} not found; valid robots: {_valid_list()}"
        )
    return mujoco.MjSpec.from_file(str(p))


def decimation(sim_cfg: Any) -> int:
    """Physics steps per policy step, ``control_dt / timestep``; it must be an integer."""
    sim = _plain(sim_cfg)
    dt, cdt = float(_get(sim, "timestep", "sim")), float(_get(sim, "control_dt", "sim"))
    n = round(cdt / dt)
    if n < 1 or abs(n * dt - cdt) > 1e-9 * max(1.0, cdt):
        raise ValueError(f"sim: control_dt {cdt} is not an integer multiple of timestep {dt}")
    return n


# ----------------------------------------------------------------------------- assembly


def _apply_sim_options(spec: mujoco.MjSpec, sim: Mapping) -> None:
    opt = spec.option
    opt.timestep = float(_get(sim, "timestep", "sim"))
    for key, table, attr in (
        ("integrator", _INTEGRATORS, "integrator"),
        ("solver", _SOLVERS, "solver"),
        ("cone", _CONES, "cone"),
    ):
        val = str(_get(sim, key, "sim")).lower()
        if val not in table:
            raise ValueError(f"sim.{key}: {val!r} is not one of {sorted(table)}")
        setattr(opt, attr, table[val])
    opt.iterations = int(_get(sim, "iterations", "sim"))
    opt.ls_iterations = int(_get(sim, "ls_iterations", "sim"))
    opt.impratio = float(_get(sim, "impratio", "sim"))
    if sim.get("tolerance") is not None:
        opt.tolerance = float(sim["tolerance"])
    if sim.get("ls_tolerance") is not None:
        opt.ls_tolerance = float(sim["ls_tolerance"])


def _add_floor(spec: mujoco.MjSpec, friction: float, solref: Any) -> None:
    tex = spec.add_texture(
        name="floor_grid", type=mujoco.mjtTexture.mjTEXTURE_2D, builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        width=256, height=256, rgb1=[0.32, 0.36, 0.40], rgb2=[0.22, 0.25, 0.28],
    )
    mat = spec.add_material(name="floor_mat", texrepeat=[8, 8], reflectance=0.1)
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = tex.name
    spec.worldbody.add_geom(
        name=FLOOR_GEOM, type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 0.05], material="floor_mat",
        contype=FLOOR_BIT, conaffinity=TRUNK_BIT | LEG_BIT | ARM_BIT, priority=1, condim=3,
        friction=[friction, 0.005, 0.0001], solref=[float(x) for x in solref],
    )
    spec.worldbody.add_light(name="sun", pos=[0, 0, 3], dir=[0, 0, -1], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL)


def _euler_quat(euler: Any, where: str) -> np.ndarray:
    e = np.asarray(euler, dtype=float)
    if e.shape != (3,):
        raise RobotConfigError(f"{where}: expected 3 Euler angles (rad), got {euler!r}")
    q = np.zeros(4)
    mujoco.mju_euler2Quat(q, e, "xyz")
    return q


def _attach_arm(spec: mujoco.MjSpec, arm: Mapping, robot: str) -> None:
    where = f"robot {robot!r}: arm"
    arm_spec = _mjcf(_get(arm, "mjcf", where), robot, "arm")
    total = arm.get("total_mass_kg")
    if total is not None:  # scale masses and inertias together: COMs and radii of gyration stay CAD
        bodies = [b for b in arm_spec.bodies if b.name != "world"]
        cad = sum(b.mass for b in bodies)
        s = float(total) / cad
        for b in bodies:
            b.mass *= s
            b.inertia = np.asarray(b.inertia) * s
            b.fullinertia = np.asarray(b.fullinertia) * s
    mount = _get(arm, "mount", where)
    site = spec.site(MOUNT_SITE)
    if site is None:
        raise RobotConfigError(f"{where}: the base MJCF has no site {MOUNT_SITE!r}")
    site.pos = np.asarray(_get(mount, "pos", where + ".mount"), dtype=float)
    site.quat = _euler_quat(_get(mount, "euler", where + ".mount"), where + ".mount.euler")
    spec.attach(arm_spec, prefix=ARM_PREFIX, site=site)


ARM_DYNAMICS_KEYS = ("armature", "damping")


def arm_joint_dynamics(arm: Mapping, where: str) -> dict:
    """The arm group with `armature` and `damping` taken from the chosen `dynamics_sets[dynamics]`.

    Two sets ship per arm (conf/robot/*.yaml): `ideal` (PD joints with a small rotor inertia, as we read
    the paper's simulation) and `servo` (the Dynamixel back-EMF damping and reflected inertia, robot-facts
    §B7). Giving `armature`/`damping` directly as well would leave two sources for one number: an error.
    """
    if "dynamics" not in arm:
        return dict(arm)  # plain group: armature and damping given directly
    sets = _get(arm, "dynamics_sets", where)
    choice = arm["dynamics"]
    if choice not in sets:
        raise RobotConfigError(f"{where}.dynamics: unknown set {choice!r}; valid: {sorted(sets)}")
    both = [k for k in ARM_DYNAMICS_KEYS if k in arm]
    if both:
        raise RobotConfigError(
            f"{where}: {both} given both directly and through dynamics={choice!r}; "
            f"set robot.arm.dynamics_sets.{choice}.<key> instead"
        )
    chosen = sets[choice] or {}
    missing = [k for k in ARM_DYNAMICS_KEYS if k not in chosen]
    if missing:
        raise RobotConfigError(f"{where}.dynamics_sets.{choice}: missing {missing}")
    return {**arm, **{k: chosen[k] for k in ARM_DYNAMICS_KEYS}}


def _group_params(group: Mapping, joints: tuple[str, ...], where: str) -> dict[str, np.ndarray]:
    return {
        k: _per_joint(_get(group, k, where), joints, f"{where}.{k}")
        for k in ("nominal", "kp", "kd", "torque_limit", "armature", "damping", "frictionloss")
    }


def _check_robot_cfg(robot_cfg: Any) -> tuple[dict, str]:
    rc = _plain(robot_cfg)
    name = rc.get("name")
    if name not in valid_robots():
        raise RobotConfigError(f"unknown robot {name!r}; valid robots: {_valid_list()}")
    return rc, name


def _set_shank_collision_end(spec: mujoco.MjSpec, end_m: float, robot: str) -> None:
    """Each shank's collision capsule runs from the knee to `end_m` below it (the MJCF: 0.155 m).

    It must end above the foot sphere's centre; the foot sphere stays as it is."""
    for leg in LEGS:
        shank, foot = spec.geom(f"{leg}_shank"), spec.geom(f"{leg}_foot")
        if shank is None or foot is None:
            raise RobotConfigError(f"robot {robot!r}: legs.shank_collision_end_m needs geoms {leg}_shank and {leg}_foot in the MJCF")
        foot_depth = -float(foot.pos[2])
        if not 0.0 < end_m < foot_depth:
            raise RobotConfigError(f"robot {robot!r}: legs.shank_collision_end_m = {end_m} must lie in (0, {foot_depth}) m "
                                   f"(the foot sphere's centre is {foot_depth} m below the knee)")
        shank.fromto = [0.0, 0.0, 0.0, 0.0, 0.0, -end_m]


def build_spec(robot_cfg: Any, sim_cfg: Any) -> tuple[mujoco.MjSpec, dict]:
    """The assembled, uncompiled spec and the per-joint parameters (actuator order)."""
    rc, name = _check_robot_cfg(robot_cfg)
    sim = _plain(sim_cfg)
    decimation(sim)
    spec = _mjcf(_get(rc, "mjcf", f"robot {name!r}"), name, "base")
    spec.modelname = f"minicheetah_{name}"
    shank_end = (rc.get("legs") or {}).get("shank_collision_end_m")
    if shank_end is not None:
        _set_shank_collision_end(spec, float(shank_end), name)
    _apply_sim_options(spec, sim)
    _add_floor(spec, float(_get(sim, "floor_friction", "sim")), sim.get("floor_solref") or (0.02, 1.0))

    per_leg = _group_params(_get(rc, "legs", f"robot {name!r}"), LEG_JOINTS, f"robot {name!r}: legs")
    params = {k: np.tile(v, len(LEGS)) for k, v in per_leg.items()}
    joints = list(LEG_JOINT_NAMES)
    if rc.get("arm") is not None:
        arm = rc["arm"]
        _attach_arm(spec, arm, name)
        arm_p = _group_params(arm_joint_dynamics(arm, f"robot {name!r}: arm"), ARM_JOINTS, f"robot {name!r}: arm")
        params = {k: np.concatenate([params[k], arm_p[k]]) for k in params}
        joints += list(ARM_JOINT_NAMES)

    for i, jn in enumerate(joints):
        j = spec.joint(jn)
        if j is None:
            raise RobotConfigError(f"robot {name!r}: joint {jn!r} not in the MJCF")
        j.armature = params["armature"][i]
        j.damping = [params["damping"][i], 0.0, 0.0]  # linear term; higher polynomial terms 0
        j.frictionloss = params["frictionloss"][i]
        lo, hi = j.range
        if not lo <= params["nominal"][i] <= hi:
            raise RobotConfigError(f"robot {name!r}: nominal {jn} = {params['nominal'][i]} outside [{lo}, {hi}]")
        act = spec.add_actuator(name=jn, target=jn, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        # position servo: force = kp (ctrl - q) - kv qdot, clipped to +-torque_limit, gear 1.
        # kv is integrated implicitly by implicit/implicitfast (actuator velocity derivative).
        act.set_to_position(kp=params["kp"][i], kv=params["kd"][i])
        act.gear[0] = 1.0
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-params["torque_limit"][i], params["torque_limit"][i]]
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE  # q_des clamped to the joint range
        act.ctrlrange = [lo, hi]
    params["joints"] = tuple(joints)
    return spec, params


def _standing_height(mjm: mujoco.MjModel, qpos_adr: np.ndarray, nominal: np.ndarray, feet: np.ndarray) -> float:
    d = mujoco.MjData(mjm)
    d.qpos[:] = mjm.qpos0
    d.qpos[qpos_adr] = nominal
    d.qpos[:3] = 0.0
    mujoco.mj_kinematics(mjm, d)
    return float(-np.min(d.geom_xpos[feet, 2] - mjm.geom_size[feet, 0]))


def _ro(a: Any, dtype: Any = None) -> np.ndarray:
    a = np.array(a, dtype=dtype)
    a.setflags(write=False)
    return a


def _assemble(robot_cfg: Any, sim_cfg: Any) -> tuple[mujoco.MjSpec, mujoco.MjModel, dict]:
    """Spec and compiled model, with the keyframe "nominal" (trunk at the touching height)."""
    spec, p = build_spec(robot_cfg, sim_cfg)
    mjm = spec.compile()
    jids = np.array([mujoco.mj_name2id(mjm, mujoco.mjtObj.mjOBJ_JOINT, j) for j in p["joints"]])
    assert (mjm.actuator_trnid[:, 0] == jids).all(), "actuator order must follow the joint list"
    p["jids"] = jids
    p["feet"] = np.array([mujoco.mj_name2id(mjm, mujoco.mjtObj.mjOBJ_GEOM, g) for g in FOOT_GEOMS])
    p["height"] = _standing_height(mjm, mjm.jnt_qposadr[jids], p["nominal"], p["feet"])
    qpos = mjm.qpos0.copy()
    qpos[:3] = (0.0, 0.0, p["height"])
    qpos[mjm.jnt_qposadr[jids]] = p["nominal"]
    spec.add_key(name=NOMINAL_KEY, qpos=qpos, ctrl=p["nominal"])
    return spec, spec.compile(), p


def build_robot(robot_cfg: Any, sim_cfg: Any) -> RobotModel:
    """Build the robot named by ``robot_cfg.name`` with the options of ``sim_cfg``."""
    _, mjm, p = _assemble(robot_cfg, sim_cfg)
    joints, jids, feet = p["joints"], p["jids"], p["feet"]
    arm_bodies = np.array(
        [b for b in range(mjm.nbody) if mjm.body(b).name.startswith(ARM_PREFIX)], dtype=int
    )
    nleg = len(LEG_JOINT_NAMES)
    return RobotModel(
        name=_plain(robot_cfg)["name"],
        mjm=mjm,
        actuated_joint_names=joints,
        qpos_adr=_ro(mjm.jnt_qposadr[jids], int),
        dof_adr=_ro(mjm.jnt_dofadr[jids], int),
        leg_ids=_ro(np.arange(nleg)),
        arm_ids=_ro(np.arange(nleg, len(joints))),
        nominal_joint_pos=_ro(p["nominal"]),
        torque_limit=_ro(p["torque_limit"]),
        kp=_ro(p["kp"]),
        kd=_ro(p["kd"]),
        trunk_body_id=int(mujoco.mj_name2id(mjm, mujoco.mjtObj.mjOBJ_BODY, TRUNK_BODY)),
        foot_geom_ids=_ro(feet, int),
        floor_geom_id=int(mujoco.mj_name2id(mjm, mujoco.mjtObj.mjOBJ_GEOM, FLOOR_GEOM)),
        nominal_base_height=p["height"],
        total_mass_kg=float(mjm.body_mass.sum()),
        arm_mass_kg=float(mjm.body_mass[arm_bodies].sum()) if len(arm_bodies) else 0.0,
        joint_range=_ro(mjm.jnt_range[jids]),
        arm_body_ids=_ro(arm_bodies, int),
        ee_site_id=int(mujoco.mj_name2id(mjm, mujoco.mjtObj.mjOBJ_SITE, ARM_PREFIX + "ee")),
        nominal_key_id=int(mujoco.mj_name2id(mjm, mujoco.mjtObj.mjOBJ_KEY, NOMINAL_KEY)),
    )


def export_robot(robot_cfg: Any, sim_cfg: Any, path: str | Path) -> Path:
    """Write the assembled model (floor, actuators, options, keyframe) as one MJCF file."""
    spec, _, _ = _assemble(robot_cfg, sim_cfg)
    out = Path(path).expanduser().resolve()
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(spec.to_xml())
    return out
