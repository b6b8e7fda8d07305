"""Safe checkpoint IO: atomic writes, weights_only reads, the run folder's checkpoint set."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import torch

from tailwarp.checkpoints import (
    CheckpointError,
    atomic_write_bytes,
    checkpoint_iterations,
    describe_layout_difference,
    latest_checkpoint,
    list_checkpoints,
    load_checkpoint,
    prune_superseded,
    save_checkpoint,
)


def _ckpt(iterations: int = 3) -> dict:
    return {
        "actor_state_dict": {"mlp.0.weight": torch.randn(4, 3)},
        "critic_state_dict": {"mlp.0.weight": torch.randn(4, 3)},
        "optimizer_state_dict": {"state": {}, "param_groups": [{"lr": 1e-3, "params": [0]}]},
        "iter": iterations,
        "infos": {"format": "tailwarp-checkpoint/1", "iterations_done": iterations,
                  "curriculum_state": {"iteration": iterations, "vx": 1.25}, "layout": [["a", 3]]},
    }


def test_roundtrip(tmp_path):
    ck = _ckpt()
    save_checkpoint(tmp_path / "model_3.pt", ck)
    back = load_checkpoint(tmp_path / "model_3.pt")
    assert torch.equal(back["actor_state_dict"]["mlp.0.weight"], ck["actor_state_dict"]["mlp.0.weight"])
    assert back["infos"] == ck["infos"] and checkpoint_iterations(back) == 3
    assert [p.name for p in tmp_path.iterdir()] == ["model_3.pt"]  # no temporary file left behind


def test_plain_rsl_rl_checkpoint_counts_iterations_rsl_rl_style(tmp_path):
    ck = _ckpt()
    ck["infos"] = None  # rsl_rl's own save(): iter = index of the last iteration
    save_checkpoint(tmp_path / "m.pt", ck)
    assert checkpoint_iterations(load_checkpoint(tmp_path / "m.pt")) == 4


def test_atomic_write_keeps_the_old_file_when_writing_fails(tmp_path):
    target = tmp_path / "model_5.pt"
    save_checkpoint(target, _ckpt(5))
    before = target.read_bytes()

    def crash(f):
        f.write(b"PK\x03\x04 half a checkpoint")
        raise KeyboardInterrupt  # the process dies mid-write

    with pytest.raises(KeyboardInterrupt):
        atomic_write_bytes(target, crash)
    assert target.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["model_5.pt"]
    assert checkpoint_iterations(load_checkpoint(target)) == 5


def test_a_killed_writer_never_leaves_a_partial_checkpoint(tmp_path):
    """SIGKILL a process in the middle of writing a large checkpoint: the target is absent or whole."""
    target = tmp_path / "model_7.pt"
    script = textwrap.dedent(f"""
        import os, signal, torch
        from tailwarp.checkpoints import atomic_write_bytes
        def writer(f):
            torch.save({{"actor_state_dict": {{"w": torch.zeros(2_000_000)}}, "critic_state_dict": {{}}, "iter": 7}}, f)
            os.kill(os.getpid(), signal.SIGKILL)   # dies after writing, before the rename
        atomic_write_bytes({str(target)!r}, writer)
    """)
    r = subprocess.run([sys.executable, "-c", script], cwd=Path(__file__).resolve().parents[1], timeout=120)
    assert r.returncode != 0
    assert not target.exists()
    with pytest.raises(CheckpointError, match="no checkpoint file"):
        load_checkpoint(target)


class _Marker:
    """Unpickling this runs code: it would create the marker file."""

    def __init__(self, path: str):
        self.path = path

    def __reduce__(self):
        return (open, (self.path, "w"))


def test_a_checkpoint_that_needs_a_pickled_object_is_refused_and_nothing_runs(tmp_path):
    marker = tmp_path / "PWNED"
    ck = _ckpt()
    ck["infos"]["payload"] = _Marker(str(marker))
    torch.save(ck, tmp_path / "evil.pt")
    assert not marker.exists()
    with pytest.raises(CheckpointError) as e:
        load_checkpoint(tmp_path / "evil.pt")
    assert "refused" in str(e.value) and "weights_only" in str(e.value) and "open" in str(e.value)
    assert not marker.exists()


def test_numpy_values_are_refused_too(tmp_path):
    import numpy as np

    ck = _ckpt()
    ck["infos"]["x"] = np.float64(1.0)
    torch.save(ck, tmp_path / "np.pt")
    with pytest.raises(CheckpointError, match="refused.*numpy"):
        load_checkpoint(tmp_path / "np.pt")


@pytest.mark.parametrize("keep", [0, 10, 0.5, -20])
def test_truncated_checkpoint_gives_a_clear_error(tmp_path, keep):
    save_checkpoint(tmp_path / "full.pt", _ckpt())
    data = (tmp_path / "full.pt").read_bytes()
    n = int(len(data) * keep) if isinstance(keep, float) else (keep if keep >= 0 else len(data) + keep)
    (tmp_path / "cut.pt").write_bytes(data[:n])
    with pytest.raises(CheckpointError, match=r"(truncated|empty)") as e:
        load_checkpoint(tmp_path / "cut.pt")
    assert "cut.pt" in str(e.value) and "\n" not in str(e.value)


def test_garbage_and_wrong_content(tmp_path):
    (tmp_path / "g.pt").write_bytes(b"not a checkpoint" * 50)
    with pytest.raises(CheckpointError, match="truncated or corrupt"):
        load_checkpoint(tmp_path / "g.pt")
    torch.save({"weights": torch.zeros(1)}, tmp_path / "other.pt")
    with pytest.raises(CheckpointError, match="missing actor_state_dict"):
        load_checkpoint(tmp_path / "other.pt")
    torch.save([1, 2], tmp_path / "list.pt")
    with pytest.raises(CheckpointError, match="not rsl_rl's checkpoint dict"):
        load_checkpoint(tmp_path / "list.pt")


def test_checkpoint_set_and_pruning(tmp_path):
    for k in (0, 2, 3):
        save_checkpoint(tmp_path / f"model_{k}.pt", _ckpt(k))
    (tmp_path / "notes.txt").write_text("x")
    assert [k for k, _ in list_checkpoints(tmp_path)] == [0, 2, 3]
    assert latest_checkpoint(tmp_path).name == "model_3.pt"
    # resumed to 5 with save_interval 2: model_3 (the old end, off the grid) is superseded
    for k in (4, 5):
        save_checkpoint(tmp_path / f"model_{k}.pt", _ckpt(k))
    removed = prune_superseded(tmp_path, 2, keep=tmp_path / "model_5.pt")
    assert [p.name for p in removed] == ["model_3.pt"]
    assert [k for k, _ in list_checkpoints(tmp_path)] == [0, 2, 4, 5]
    with pytest.raises(CheckpointError, match="has no checkpoint"):
        latest_checkpoint(tmp_path / "empty")


def test_layout_difference():
    a = {"policy": [["joint_pos", 12], ["command", 3]], "actions": ["FR_hip"]}
    assert describe_layout_difference(a, a) == ""
    b = {"policy": [["joint_pos", 18], ["command", 3]], "actions": ["FR_hip", "arm_waist"]}
    d = describe_layout_difference(a, b)
    assert "policy: checkpoint only joint_pos[12]; env only joint_pos[18]" in d
    assert "actions: env only arm_waist" in d
    assert "critic: missing in the checkpoint" in describe_layout_difference(a, {**a, "critic": []})
    assert "different order" in describe_layout_difference(
        {"policy": [["a", 1], ["b", 1]]}, {"policy": [["b", 1], ["a", 1]]})


def test_os_replace_is_used_in_the_same_folder(tmp_path, monkeypatch):
    """The temporary file lives next to the target (a rename across filesystems would not be atomic)."""
    seen = []
    real = os.replace

    def spy(src, dst):
        seen.append((Path(src).parent, Path(dst).parent))
        return real(src, dst)

    monkeypatch.setattr(os, "replace", spy)
    save_checkpoint(tmp_path / "sub" / "model_1.pt", _ckpt(1))
    assert seen == [(tmp_path / "sub", tmp_path / "sub")]


def test_narrow_actions_keeps_the_named_rows_and_leaves_other_checkpoints_alone():
    from tailwarp.checkpoints import narrow_actions

    actor = {"obs_normalizer._mean": torch.zeros(1, 5), "mlp.0.weight": torch.randn(8, 5), "mlp.0.bias": torch.randn(8),
             "mlp.2.weight": torch.randn(3, 8), "mlp.2.bias": torch.randn(3), "distribution.std_param": torch.tensor([1.0, 2.0, 3.0])}
    ckpt = {"actor_state_dict": actor, "critic_state_dict": {}, "iter": 1,
            "infos": {"observation_layout": {"policy": [["x", 5]], "actions": ["a", "b", "c"]}}}
    out, dropped = narrow_actions(ckpt, ["c", "a"])
    assert dropped == ["b"]
    assert torch.equal(out["actor_state_dict"]["mlp.2.weight"], actor["mlp.2.weight"][[2, 0]])
    assert torch.equal(out["actor_state_dict"]["distribution.std_param"], torch.tensor([3.0, 1.0]))
    assert out["actor_state_dict"]["mlp.0.weight"] is actor["mlp.0.weight"]  # hidden layers untouched
    assert out["infos"]["observation_layout"] == {"policy": [["x", 5]], "actions": ["c", "a"]}
    assert ckpt["infos"]["observation_layout"]["actions"] == ["a", "b", "c"]  # the input is not modified
    for same in (["a", "b", "c"], ["a", "z"], ["a", "b", "c", "d"]):  # equal, not a subset, a superset
        assert narrow_actions(ckpt, same) == (ckpt, [])
    bad = {**ckpt, "actor_state_dict": {**actor, "distribution.std_param": torch.ones(6)}}  # a 2n noise head
    with pytest.raises(CheckpointError, match="distribution.std_param has 6 rows"):
        narrow_actions(bad, ["a"])
