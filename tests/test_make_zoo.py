"""scripts/make_zoo.py: a run folder becomes a small shipped policy folder, named <task>-<robot>[-NAME]."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from conftest import compose

import dummy_env
from tailwarp.runner import load_policy_checkpoint, train

REPO = Path(__file__).resolve().parents[1]
TINY = ["debug=tiny", "agent.num_steps_per_env=8", "agent.save_interval=2", "num_envs=8", "max_iterations=2",
        "agent.actor.hidden_dims=[32,32]", "agent.critic.hidden_dims=[32,32]"]


def _make_zoo(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "scripts/make_zoo.py", *args], cwd=REPO, capture_output=True, text=True)


def test_make_zoo_ships_a_run_under_its_task_and_robot_or_a_named_variant(tmp_path):
    run = train(compose(*TINY, "task=balance", "robot=none", f"run_root={tmp_path / 'runs'}"), env_factory=dummy_env.make_env)
    zoo = tmp_path / "zoo"
    plain = _make_zoo(str(run), "--zoo", str(zoo))
    named = _make_zoo(str(run), "--zoo", str(zoo), "--name", "walking", "--checkpoint", "model_0.pt",
                      "--note", "from a walking start")
    assert plain.returncode == 0 and named.returncode == 0, plain.stderr + named.stderr
    assert sorted(p.name for p in zoo.iterdir()) == ["balance-none", "balance-none-walking"]
    for folder in zoo.iterdir():
        m = json.loads((folder / "manifest.json").read_text())
        assert m["checkpoint"] == "policy.pt" and m["zoo"]["source_run"] == str(run)
        assert "optimizer_state_dict" not in load_policy_checkpoint(folder / "policy.pt")
    zoo_block = lambda name: json.loads((zoo / name / "manifest.json").read_text())["zoo"]  # noqa: E731
    assert (zoo_block("balance-none")["source_checkpoint"], zoo_block("balance-none")["iterations"]) == ("model_2.pt", 2)
    assert (zoo_block("balance-none-walking")["source_checkpoint"], zoo_block("balance-none-walking")["iterations"]) == ("model_0.pt", 0)
    assert zoo_block("balance-none-walking")["note"] == "from a walking start"
    missing = _make_zoo(str(run), "--zoo", str(zoo), "--checkpoint", "model_9.pt")
    assert missing.returncode != 0 and "model_9.pt is not a checkpoint file" in missing.stderr
