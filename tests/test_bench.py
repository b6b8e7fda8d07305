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


def test_bench_profiles_where_an_iterations_time_goes(monkeypatch):
    """bench.profile_iterations=K: K more iterations with each phase of rsl_rl's loop timed. Every phase is
    counted as often as the loop calls it, the phases (called one after another) fit in the iteration, and
    the methods are the env's and algorithm's own again afterwards."""
    import pytest

    from tailwarp import bench_profile
    from tailwarp.bench import run_bench

    runners = []
    profile = bench_profile.profile_iterations
    monkeypatch.setattr("tailwarp.bench.profile_iterations", lambda r, k, d: (runners.append(r), profile(r, k, d))[1])
    cfg = compose_cfg("mode=bench", "robot=none", "bench.steps=3", "bench.train_iterations=1",
                      "bench.profile_iterations=2", "agent.num_steps_per_env=5")
    p = run_bench(cfg)["profile"]
    assert p["iterations"] == 2 and p["gpu_busy_s"] is None and p["host_syncs"] == []  # CPU: no device figures
    calls = {name: ph["calls"] for name, ph in p["phases"].items()}
    assert calls == {"env.step": 5, "alg.act": 5, "alg.process_env_step": 5, "logger.process_env_step": 5,
                     "alg.compute_returns": 1, "alg.update": 1, "logger.log": 1}
    assert all(ph["host_s"] > 0 for ph in p["phases"].values())
    assert sum(ph["host_s"] for ph in p["phases"].values()) <= p["wall_s"]
    (runner,) = runners
    assert "step" not in vars(runner.env) and "update" not in vars(runner.alg)
    assert vars(runner.logger).get("log") is not None  # bench's own recorder of rsl_rl's split is put back
    with pytest.raises(ValueError, match="bench.profile_iterations needs bench.train_iterations > 0"):
        run_bench(compose_cfg("mode=bench", "robot=none", "bench.steps=3", "bench.train_iterations=0",
                              "bench.profile_iterations=1"))


def test_kernel_busy_time_is_the_union_of_kernel_intervals():
    """Overlapping kernels (two streams) count once; a gap counts nothing."""
    from types import SimpleNamespace

    import torch

    from tailwarp.bench_profile import kernel_stats

    cuda, cpu = torch.autograd.DeviceType.CUDA, torch.autograd.DeviceType.CPU
    ev = lambda a, b, dev=cuda: SimpleNamespace(device_type=dev, time_range=SimpleNamespace(start=a, end=b))  # noqa: E731
    prof = SimpleNamespace(events=lambda: [ev(0, 10), ev(5, 12), ev(20, 30), ev(21, 25), ev(0, 100, cpu)])
    assert kernel_stats(prof) == (4, 22e-6)
    assert kernel_stats(SimpleNamespace(events=lambda: [])) == (0, 0.0)


def test_the_cuda_profile_adds_gpu_busy_time_and_the_sync_sites(monkeypatch):
    """profile_iterations' CUDA branch, run here with the device calls stubbed and a fake runner: the phase
    timers count each call, a profiled pass follows (GPU figures present, zero kernels on this CPU build), and
    the sync-debug pass reports where the loop warned, without the mode's own notice."""
    import warnings

    import torch

    from tailwarp import bench_profile

    mode = {"now": "default"}
    monkeypatch.setattr(torch.cuda, "synchronize", lambda device=None: None)
    monkeypatch.setattr(torch.cuda, "set_sync_debug_mode", lambda m: mode.update(now=m))

    class Part:
        def __getattr__(self, name):
            return lambda *a, **k: None

    class Runner:
        env, alg, logger = Part(), Part(), Part()

        def learn(self, k):
            for _ in range(k):
                for _ in range(3):
                    self.alg.act(), self.env.step(), self.alg.process_env_step(), self.logger.process_env_step()
                self.alg.compute_returns(), self.alg.update(), self.logger.log()
                if mode["now"] == "warn":
                    warnings.warn("Synchronization debug mode is a prototype feature")
                    warnings.warn("called a synchronizing CUDA operation")

    runner = Runner()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "CUDA is not available, disabling CUDA profiling"
        p = bench_profile.profile_iterations(runner, 2, torch.device("cuda"))
    assert p["phases"]["env.step"]["calls"] == 3 and p["phases"]["alg.update"]["calls"] == 1
    assert p["gpu_busy_s"] == 0.0 and p["kernels"] == 0 and p["gpu_idle_fraction"] == 1.0 and p["profiled_wall_s"] > 0
    assert len(p["host_syncs"]) == 1 and "called a synchronizing CUDA operation" in p["host_syncs"][0]
    assert mode["now"] == "default" and "step" not in vars(runner.env)
    assert "GPU busy 0.000 s (0 %)" in bench_profile.describe(p)
