"""Helpers for env tests: compose the real config, build small CPU envs, and fake envs for terms."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import torch
from hydra import compose, initialize_config_dir

import tailwarp.config  # noqa: F401  (registers the schema)
from tailwarp.config import normalize_overrides

CONF_DIR = str(Path(__file__).resolve().parents[1] / "conf")


def compose_cfg(*overrides: str):
    """The composed config for `overrides` (CLI syntax, `stage=2` accepted), small CPU defaults first."""
    base = ["device=cpu", "num_envs=4", "agent.num_steps_per_env=4", "sim.max_bad_fraction=0.3"]
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        return compose(config_name="config", overrides=normalize_overrides(base + list(overrides)))


def make_small_env(*overrides: str, **kwargs):
    from tailwarp.env import make_env

    return make_env(compose_cfg(*overrides), **kwargs)


def fake_env(n: int = 2, nu: int = 18, arm: bool = True, **state):
    """A stand-in env with just the attributes terms read; `state` fills `env.state` fields."""
    dev = torch.device("cpu")
    legs = torch.arange(12)
    arm_ids = torch.arange(12, nu) if arm else torch.arange(0)
    defaults = dict(
        base_pos_w=torch.zeros(n, 3), base_lin_vel_w=torch.zeros(n, 3), base_ang_vel_b=torch.zeros(n, 3),
        rot=torch.eye(3).expand(n, 3, 3).clone(), base_yaw=torch.zeros(n), tilt_rad=torch.zeros(n),
        joint_pos=torch.zeros(n, nu), joint_vel=torch.zeros(n, nu), torque=torch.zeros(n, nu),
        foot_pos_w=torch.zeros(n, 4, 3), foot_contact=torch.ones(n, 4, dtype=torch.bool),
        nonfoot_contact=torch.zeros(n, dtype=torch.bool), trunk_contact=torch.zeros(n, dtype=torch.bool),
    )
    defaults.update(state)
    return SimpleNamespace(
        device=dev, num_envs=n, state=SimpleNamespace(**defaults),
        nominal_joint_pos=torch.zeros(nu), nominal_base_height=0.28, foot_radius=0.02,
        leg_ids=legs, arm_ids=arm_ids, all_ids=torch.arange(nu),
        q_des=torch.zeros(n, nu), q_des_prev=torch.zeros(n, nu),
        commands=SimpleNamespace(vx=torch.zeros(n), vy=torch.zeros(n), heading=torch.zeros(n), turned=torch.zeros(n, dtype=torch.bool),
                                 turn_origin=torch.zeros(n, 2)),
        feet=SimpleNamespace(stance_time=torch.zeros(n, 4), air_time=torch.zeros(n, 4)),
        episode_length_buf=torch.zeros(n, dtype=torch.long), max_episode_length=100,
    )


def load_script(name: str):
    """Import `scripts/<name>.py` (not a package) as a module, for the tests of the analysis scripts."""
    import importlib.util

    path = Path(__file__).resolve().parents[1] / "scripts" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
