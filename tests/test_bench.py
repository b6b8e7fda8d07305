"""mode=bench reports every figure it promises (the numbers themselves are measurements, not tested)."""

import json

from envtools import compose_cfg


def test_bench_reports_physics_env_training_and_breakdown(tmp_path):
    from tailwarp.bench import run_bench

    out = tmp_path / "bench.json"
    cfg = compose_cfg("mode=bench", "robot=none", "bench.steps=3", "bench.train_iterations=1", f"out={out}")
    result = run_bench(cfg)
    assert json.loads(out.read_text()) == json.loads(json.dumps(result))
    for key in ("physics_steps_per_s", "env_steps_per_s", "env_over_physics", "train_steps_per_s", "env_step_ms"):
        assert result[key] > 0, key
    assert result["decimation"] == 4 and result["num_envs"] == 4 and result["device"] == "cpu"
    assert set(result["step_breakdown_ms"]) == {"physics", "state_update", "terminations", "rewards", "observations", "reset_none"}
    assert result["gpu_memory_gb"] == {}  # CPU: no device memory to report
    split = result["train_iteration_s"]
    assert set(split) == {"collect_s", "learn_s"} and split["collect_s"] > 0 and split["learn_s"] > 0
    assert result["train_logger"] == "none"


def test_bench_times_training_with_the_chosen_logger(tmp_path, monkeypatch):
    """bench.train_logger=tailwarp times tailwarp's runner and logger, as in training (its episode
    bookkeeping runs: the flush is called), in a temporary log folder that is removed afterwards."""
    import tempfile

    import pytest

    from tailwarp.bench import run_bench
    from tailwarp.ppo_runner import TailwarpLogger

    flushes = []
    flush = TailwarpLogger.flush_finished_episodes
    monkeypatch.setattr(TailwarpLogger, "flush_finished_episodes", lambda self: (flushes.append(1), flush(self))[1])
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    cfg = compose_cfg("mode=bench", "robot=none", "bench.steps=3", "bench.train_iterations=1", "bench.train_logger=tailwarp")
    result = run_bench(cfg)
    assert result["train_logger"] == "tailwarp" and result["train_steps_per_s"] > 0
    assert len(flushes) == 2  # the warm-up iteration and the timed one
    assert not list(tmp_path.glob("tailwarp-bench-*"))  # the log folder is gone
    with pytest.raises(ValueError, match="bench.train_logger='tensorboard'"):
        run_bench(compose_cfg("mode=bench", "robot=none", "bench.steps=3", "bench.train_logger=tensorboard"))
