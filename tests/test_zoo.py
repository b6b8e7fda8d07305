"""Every shipped policy (runs/zoo/<task>-<robot>/) loads on the CPU and runs one evaluation episode."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
ZOO = sorted(p.parent for p in (REPO / "runs" / "zoo").glob("*/manifest.json"))
# one short scenario per task: one speed / one drop / one push
ONE_EPISODE = {
    "turn": {"speeds_mps": [4.5], "command_time_s": 0.4, "after_s": 1.0},
    "aerial": {"heights_m": [1.5], "angles_deg": [105.0], "horizon_s": 1.0},
    "balance": {"grid_step_Ns": 100.0, "max_impulse_Ns": 100.0, "x_axis": False, "impulse_time_s": 0.2, "window_s": 1.0},
}


def test_the_zoo_ships_every_trained_policy():
    names = {p.name for p in ZOO}
    assert {"aerial-none", "aerial-widowx", "aerial-viperx", "balance-none", "balance-widowx", "turn-none", "turn-widowx",
            "balance-widowx-locked", "turn-widowx-locked", "balance-none-standing", "balance-widowx-standing",
            "balance-widowx-locked-standing"} <= names
    for folder in ZOO:
        assert (folder / "policy.pt").stat().st_size < 4e6  # small enough to ship
        assert (folder / "eval" / "metrics.json").is_file()  # shipped with its evaluation


@pytest.mark.parametrize("folder", ZOO, ids=[p.name for p in ZOO])
def test_shipped_policy_runs_one_evaluation_episode(folder, tmp_path, compose_cfg):
    from tailwarp.eval import run_eval

    m = json.loads((folder / "manifest.json").read_text())
    task, robot = m["task"], m["robot"]  # robot: widowx-locked for the locked-arm variant (robot.arm_locked=true)
    base, locked = robot.removesuffix("-locked"), robot.endswith("-locked")
    cfg = compose_cfg(f"task={task}", f"robot={base}", f"robot.arm_locked={str(locked).lower()}", "device=cpu", "mode=eval",
                      f"checkpoint={folder}", f"out={tmp_path}")
    out = run_eval(cfg, {task: ONE_EPISODE[task]})
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["task"] == task and metrics["robot"] == base
    assert metrics["checkpoint"].endswith("policy.pt")


def test_folder_eval_config_and_policy_load_a_shipped_folder(tmp_path):
    """The diagnosis scripts' loader: a zoo folder's config on the CPU with the constraint rules off, and
    its policy acting in an env built from that config; a folder without config.yaml is named."""
    import torch

    from tailwarp.env import make_env
    from tailwarp.eval.policy import folder_policy
    from tailwarp.eval.protocols import folder_eval_config

    folder = REPO / "runs" / "zoo" / "aerial-viperx"
    cfg = folder_eval_config(folder)
    assert cfg.device == "cpu" and cfg.sim.max_bad_fraction == 1.0
    env = make_env(cfg, num_envs=2)
    try:
        a = folder_policy(folder, cfg, env)(env.get_observations())
        assert a.shape == (2, env.num_actions) and torch.isfinite(a).all()
    finally:
        env.close()
    with pytest.raises(FileNotFoundError, match="no config.yaml"):
        folder_eval_config(tmp_path)


@pytest.mark.parametrize("name, walks", [("balance-widowx", True), ("balance-widowx-standing", False)])
def test_the_default_balance_policy_walks_where_the_standing_one_stands(name, walks, tmp_path, compose_cfg):
    """Session 20: the balance policies of sessions 10-14 stand (0.00 m/s at 1 m/s commanded; shipped as
    `-standing` since session 22); the default ones walk. One push at 2.0 s, the speed measured over the
    0.5 s before it."""
    from tailwarp.eval import run_eval

    cfg = compose_cfg("task=balance", "robot=widowx", "device=cpu", "mode=eval", f"checkpoint={REPO / 'runs' / 'zoo' / name}",
                      f"out={tmp_path}")
    one_push = {**ONE_EPISODE["balance"], "impulse_time_s": 2.0, "window_s": 0.2}
    metrics = json.loads((run_eval(cfg, {"balance": one_push}) / "metrics.json").read_text())
    speed = metrics["speed_before_impulse_mps_median"]
    assert (speed > 0.5) if walks else (speed < 0.2), speed
