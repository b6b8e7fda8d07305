"""scripts/plot_training.py: training curves from a run's TensorBoard events (all rounds merged)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from envtools import load_script

pt = load_script("plot_training")


def _run(tmp_path: Path, name: str, rounds: list[range]) -> Path:
    """A run folder with one event file per round (as a resumed run has) and its manifest."""
    from torch.utils.tensorboard import SummaryWriter

    run = tmp_path / name
    for k, its in enumerate(rounds):
        w = SummaryWriter(log_dir=str(run), filename_suffix=f".{k}")
        for it in its:
            w.add_scalar("Train/mean_step_reward", 0.1 * it, it)
            w.add_scalar("Curriculum/vx_mps", 1.0 + it / 100, it)
        w.close()
    resumes = [{"at_iteration": r.start} for r in rounds[1:]]
    (run / "manifest.json").write_text(json.dumps({"task": "turn", "robot": name, "stage": 2, "resumes": resumes}))
    return run


def test_rounds_are_merged_and_the_figure_is_written(tmp_path):
    a = _run(tmp_path, "none", [range(0, 5), range(5, 9)])
    b = _run(tmp_path, "widowx", [range(0, 3)])
    scalars = pt.read_scalars(a)
    assert sorted(scalars["Train/mean_step_reward"]) == list(range(9))  # both files, in order
    assert scalars["Curriculum/vx_mps"][8] == pytest.approx(1.08)
    assert pt.run_label(a) == "turn/none/stage2" and pt.resume_points(a) == [5]
    out = tmp_path / "fig" / "curves.png"
    tags = pt.plot([a, b], out)
    assert tags == ["Train/mean_step_reward", "Curriculum/vx_mps"]  # defaults found, then the curriculum
    assert out.is_file() and out.stat().st_size > 10_000
    with pytest.raises(ValueError, match="none of the requested tags"):
        pt.plot([a], out, tags=[])
    with pytest.raises(FileNotFoundError, match="no TensorBoard event files"):
        pt.read_scalars(tmp_path)


def test_runs_sharing_a_label_are_told_apart_by_their_run_root(tmp_path):
    a = _run(tmp_path / "x", "widowx", [range(0, 3)])
    b = _run(tmp_path / "y", "widowx", [range(0, 3)])
    c = _run(tmp_path / "z", "none", [range(0, 3)])
    (a / "config.yaml").write_text("run_root: ./runs_armfree\n")
    (b / "config.yaml").write_text("run_root: /work/main/runs_armstd\n")
    assert pt.run_labels([a, b, c]) == ["turn/widowx/stage2 (runs_armfree)", "turn/widowx/stage2 (runs_armstd)",
                                        "turn/none/stage2"]
    (b / "config.yaml").write_text("run_root: ./runs_armfree\n")  # the same root too: then the run folder's name
    b = b.rename(b.parent / "20260101-000000-seed1")
    assert pt.run_labels([a, b]) == ["turn/widowx/stage2 (runs_armfree) (widowx)",
                                     "turn/widowx/stage2 (runs_armfree) (20260101-000000-seed1)"]
    with pytest.raises(ValueError, match="1 labels for 2 runs"):
        pt.plot([a, b], tmp_path / "f.png", labels=["only one"])


def test_iterations_without_an_ended_episode_are_dropped_from_episode_means():
    old = {"Episode/length_s": {0: 0.5, 1: 0.0, 2: 9.5}, "Episode_Reward/lin_vel": {0: 3.0, 1: 0.0, 2: 800.0},
           "Train/mean_step_reward": {0: 1.0, 1: 2.0, 2: 3.0}}
    out = pt.drop_empty_iterations(old)  # logs before session 6: zeros where no episode ended
    assert sorted(out["Episode/length_s"]) == [0, 2] and sorted(out["Episode_Reward/lin_vel"]) == [0, 2]
    assert sorted(out["Train/mean_step_reward"]) == [0, 1, 2]  # a per-step mean: always kept
    new = {"Episode/ended": {0: 4.0, 1: 0.0}, "Episode_Termination/time_out": {0: 0.0}, "Episode/length_s": {0: 0.4}}
    out = pt.drop_empty_iterations(new)  # with Episode/ended, a 0 share of time-outs is a real value
    assert out["Episode_Termination/time_out"] == {0: 0.0} and out["Episode/length_s"] == {0: 0.4}


def test_a_run_resumed_across_the_log_change_drops_both_kinds_of_empty_iteration():
    mixed = {"Episode/length_s": {0: 0.0, 1: 0.5, 3: 0.4}, "Episode/ended": {2: 0.0, 3: 5.0},
             "Episode_Reward/heading": {0: 0.0, 1: 2.0, 3: 3.0}}
    out = pt.drop_empty_iterations(mixed)  # iterations 0-1 logged before session 6, 2-3 after
    assert out["Episode/length_s"] == {1: 0.5, 3: 0.4} and out["Episode_Reward/heading"] == {1: 2.0, 3: 3.0}
