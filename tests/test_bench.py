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
