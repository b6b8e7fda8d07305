"""The real command line (``python -m tailwarp`` in a subprocess) on the real env, CPU, tiny settings.

Issue 4's "What it must show": stage 1 → stage 2 handoff; resume 3 + 2 = 5; misspelt override and
stage 2 without a stage-1 run; a multirun with its own run folders (and a failing job that does not
stop the others); checkpoints with pickled objects refused, truncated ones reported.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import torch
from conftest import run_cli

from tailwarp.checkpoints import list_checkpoints, load_checkpoint

# 8 worlds, 8 steps per iteration, small saves grid. With 8 worlds one diverging world is 12.5% of
# them, above the default sim.max_bad_fraction meant for thousands; this is a plumbing test.
TINY = ["debug=tiny", "num_envs=8", "agent.num_steps_per_env=8", "agent.save_interval=2",
        "sim.max_bad_fraction=0.5"]


def _ok(r):
    assert r.returncode == 0, f"rc={r.returncode}\nSTDOUT\n{r.stdout[-3000:]}\nSTDERR\n{r.stderr[-5000:]}"
    return r


def _runs(root: Path, stage: int = 1, robot: str = "widowx") -> list[Path]:
    base = root / "turn" / robot / f"stage{stage}"
    return sorted(p for p in base.iterdir() if p.is_dir()) if base.is_dir() else []


def _manifest(run: Path) -> dict:
    return json.loads((run / "manifest.json").read_text())


def _names(run: Path) -> list[str]:
    return [p.name for _, p in list_checkpoints(run)]


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    """A 3-job multirun over seeds whose middle job fails validation (seed=-1): two stage-1 runs of
    5 iterations each, and the failure reported at the end."""
    root = tmp_path_factory.mktemp("sweep")
    r = run_cli("-m", *TINY, f"run_root={root}", "max_iterations=5", "seed=0,-1,1")
    return root, r


def test_multirun_gives_each_job_its_own_run_folder_and_reports_the_failed_one(sweep):
    root, r = sweep
    assert r.returncode != 0  # one job failed
    runs = _runs(root)
    assert len(runs) == 2, r.stdout + r.stderr
    seeds = sorted(_manifest(run)["seed"] for run in runs)
    assert seeds == [0, 1]  # the job after the failing one still ran
    for run in runs:
        m = _manifest(run)
        assert m["finished"] and m["iterations_done"] == 5 and (run / "config.yaml").is_file()
    assert "2 of 3 jobs finished, 1 failed" in r.stderr
    assert "FAILED" in r.stderr and "seed=-1" in r.stderr and "seed: must be non-negative" in r.stderr
    summary = json.loads(next((root / ".multirun").glob("*/summary.json")).read_text())
    assert [j["status"] for j in summary] == ["ok", "failed", "ok"]
    assert {j["run_dir"] for j in summary if j["status"] == "ok"} == {str(p) for p in runs}


def test_stage_2_starts_from_stage_1s_final_policy(sweep):
    root, _ = sweep
    newest = max(_runs(root), key=lambda p: _manifest(p)["timing"]["created_unix"])
    r = _ok(run_cli(*TINY, f"run_root={root}", "task=turn", "robot=widowx", "stage=2", "max_iterations=2"))
    (stage2,) = _runs(root, stage=2)
    m = _manifest(stage2)
    assert m["init_from"]["checkpoint"] == str(newest / "model_5.pt")
    assert m["finished"] and m["stage"] == 2 and m["iterations_done"] == 2
    final1, start2 = load_checkpoint(newest / "model_5.pt"), load_checkpoint(stage2 / "model_0.pt")
    for key in ("actor_state_dict", "critic_state_dict"):  # with the observation normalizers
        for name, value in final1[key].items():
            assert torch.equal(value, start2[key][name]), (key, name)
    assert start2["iter"] == 0 and start2["optimizer_state_dict"]["state"] == {}
    assert "starting from" in r.stdout and str(newest / "model_5.pt") in r.stdout


def test_resume_3_then_2_equals_5_in_one_go(sweep, tmp_path):
    root, _ = sweep
    one_go = next(p for p in _runs(root) if _manifest(p)["seed"] == 0)
    _ok(run_cli(*TINY, f"run_root={tmp_path}", "max_iterations=3", "seed=0"))
    (run,) = _runs(tmp_path)
    assert not _manifest(run)["finished"] or _manifest(run)["iterations_done"] == 3
    r = _ok(run_cli(*TINY, f"run_root={tmp_path}", "resume=true", "max_iterations=5", "seed=0"))
    assert _runs(tmp_path) == [run]  # continued in place
    a, b = _manifest(one_go), _manifest(run)
    assert b["iterations_done"] == a["iterations_done"] == 5
    assert _names(run) == _names(one_go) == ["model_0.pt", "model_2.pt", "model_4.pt", "model_5.pt"]
    assert b["curriculum_state"] == a["curriculum_state"]
    assert b["curriculum_state"]["iteration"] == 5
    ca, cb = load_checkpoint(one_go / "model_5.pt"), load_checkpoint(run / "model_5.pt")
    assert ca["iter"] == cb["iter"] == 5 and ca["infos"]["curriculum_state"] == cb["infos"]["curriculum_state"]
    assert "resuming iterations 3→5" in r.stdout


def test_misspelt_override_names_the_key(tmp_path):
    r = run_cli(*TINY, f"run_root={tmp_path}", "num_env=8")
    assert r.returncode != 0
    assert "num_env" in r.stderr and "did you mean 'num_envs'" in r.stderr
    assert len([ln for ln in r.stderr.strip().splitlines() if ln.strip()]) == 1, r.stderr
    r = run_cli(*TINY, f"run_root={tmp_path}", "num_envs=eight")
    assert r.returncode != 0 and "num_envs" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert not (tmp_path / "turn").exists()


def test_stage_2_without_a_stage_1_run_says_so(tmp_path):
    r = run_cli(*TINY, f"run_root={tmp_path}", "task=turn", "robot=viperx", "stage=2")
    assert r.returncode != 0
    assert "newest finished stage-1 run of task=turn robot=viperx" in r.stderr
    assert str(tmp_path / "turn" / "viperx" / "stage1") in r.stderr
    assert "Traceback" not in r.stderr and not (tmp_path / "turn" / "viperx" / "stage2").exists()


def test_aerial_has_no_stage_2(tmp_path):
    r = run_cli(*TINY, f"run_root={tmp_path}", "task=aerial", "stage=2")
    assert r.returncode != 0 and "task 'aerial' has no stage 2" in r.stderr and "Traceback" not in r.stderr


class _WritesMarker:
    def __init__(self, path):
        self.path = path

    def __reduce__(self):
        return (open, (self.path, "w"))


def test_checkpoint_with_a_pickled_object_is_refused_and_nothing_in_it_runs(sweep, tmp_path):
    root, _ = sweep
    good = load_checkpoint(_runs(root)[0] / "model_5.pt")
    marker = tmp_path / "MARKER"
    good["infos"]["extra"] = _WritesMarker(str(marker))
    torch.save(good, tmp_path / "evil.pt")
    r = run_cli(*TINY, f"run_root={tmp_path}", f"init_from={tmp_path / 'evil.pt'}")
    assert r.returncode != 0
    assert "refused" in r.stderr and "weights_only" in r.stderr and "Traceback" not in r.stderr
    assert not marker.exists()


def test_truncated_checkpoint_gives_a_clear_error(sweep, tmp_path):
    root, _ = sweep
    data = (_runs(root)[0] / "model_5.pt").read_bytes()
    (tmp_path / "cut.pt").write_bytes(data[: len(data) // 2])
    r = run_cli(*TINY, f"run_root={tmp_path}", f"init_from={tmp_path / 'cut.pt'}")
    assert r.returncode != 0
    assert "truncated or corrupt" in r.stderr and "cut.pt" in r.stderr
    assert "Traceback" not in r.stderr and "pickle" not in r.stderr.lower()


def test_modes_dispatch_lazily(compose_cfg, capsys, monkeypatch):
    """describe prints the robot as JSON; a mode whose module is missing fails alone, with one line."""
    import sys

    from tailwarp.__main__ import dispatch
    from tailwarp.config import ConfigError

    dispatch(compose_cfg("mode=describe", "robot=none"))
    info = json.loads(capsys.readouterr().out)
    assert info["robot"] == "none" and info["nu"] == 12
    monkeypatch.setitem(sys.modules, "tailwarp.bench", None)  # as if tailwarp/bench.py did not exist
    with pytest.raises(ConfigError, match="mode=bench: this checkout has no tailwarp.bench"):
        dispatch(compose_cfg("mode=bench", "device=cpu"))
