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


def _keep_round(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "scripts/keep_round.py", *args], cwd=REPO, capture_output=True, text=True)


def test_keep_round_turns_a_rounds_packs_into_committable_policy_folders(tmp_path):
    """scripts/keep_round.py: every run in a round's packs (loose run-*.tgz and bundled packs_*.tar) becomes a
    small policy folder <task>-<robot>-seed<k> (a clash gets -2) whose policy is the run's, with no optimizer."""
    import tarfile

    import torch

    runs = [train(compose(*TINY, "task=balance", robot, f"seed={seed}", f"run_root={tmp_path / root}"),
                  env_factory=dummy_env.make_env)
            for robot, seed, root in [("robot=none", 0, "a"), ("robot=widowx", 1, "a"), ("robot=none", 0, "b")]]
    packs = tmp_path / "out"
    for root, tag in [("a", "a"), ("b", "b")]:
        r = subprocess.run([sys.executable, "scripts/gpu/pack_runs.py", str(tmp_path / root), str(packs), "--tag", tag],
                           cwd=REPO, capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
    bundled = sorted(packs.glob("run-*--b.tgz"))
    with tarfile.open(packs / "packs_0.tar", "w") as t:  # train_round.sh's bundle of packs
        for f in bundled:
            t.add(f, arcname=f.name)
            f.unlink()
    out = tmp_path / "candidates"
    kept = _keep_round(str(packs), "--round", "s99", "--out", str(out), "--note", "tiny")
    assert kept.returncode == 0, kept.stdout + kept.stderr
    assert "git add" in kept.stdout
    names = sorted(p.name for p in (out / "s99").iterdir())
    assert names == ["balance-none-seed0", "balance-none-seed0-2", "balance-widowx-seed1"]
    folder = out / "s99" / "balance-widowx-seed1"
    m = json.loads((folder / "manifest.json").read_text())
    assert (m["robot"], m["seed"], m["checkpoint"], m["zoo"]["note"]) == ("widowx", 1, "policy.pt", "tiny")
    assert m["zoo"]["source_run"].startswith("run-balance-widowx-stage1--a.tgz:balance/widowx/stage1/")
    kept_policy = load_policy_checkpoint(folder / "policy.pt")
    original = load_policy_checkpoint(runs[1])
    assert "optimizer_state_dict" not in kept_policy
    for k, v in original["actor_state_dict"].items():
        assert torch.equal(kept_policy["actor_state_dict"][k], v), k
    again = _keep_round(str(packs), "--round", "s99", "--out", str(out))  # a second call does not mix into the first
    assert again.returncode == 2 and "already holds a round" in again.stderr
    assert sorted(p.name for p in (out / "s99").iterdir()) == names
    empty = tmp_path / "empty"
    empty.mkdir()
    none = _keep_round(str(empty), "--round", "s98", "--out", str(out))
    assert none.returncode == 2 and "no run-*.tgz pack" in none.stderr
