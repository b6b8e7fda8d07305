"""`python -m tailwarp mode=bench device=cuda num_envs=4096`: throughput of physics, env and training.

Printed (and written as JSON to `out` when given):
- `physics_steps_per_s`: world-steps/s of the captured mujoco_warp substeps alone (no env logic);
- `env_steps_per_s`: world control-steps/s of `env.step` (random actions, auto-resets included);
- `env_over_physics`: env_steps_per_s ÷ (physics_steps_per_s ÷ decimation): 1.0 = no overhead;
- `train_steps_per_s`: env steps/s of rsl_rl PPO iterations (collection + update);
- `train_iteration_s`: rsl_rl's own split of one iteration, `collect_s` and `learn_s` (mean);
- `step_breakdown_ms`: each part of one env step timed alone (synchronised), to see where time goes;
- `gpu_memory_gb`: device memory in use (all allocators, from `cudaMemGetInfo`) and torch's peak;
- `profile` (with `bench.profile_iterations=K`, else null): after the timed training, K iterations with the host's
  time in each phase of rsl_rl's loop, K more under torch.profiler for the GPU's busy time against the wall time,
  and one in torch's sync debug mode for where the host waits (tailwarp/bench_profile.py).
"""

from __future__ import annotations

import contextlib
import copy
import io
import json
import tempfile
import time
from pathlib import Path

import torch
from omegaconf import DictConfig, OmegaConf

from tailwarp.bench_profile import describe as describe_profile
from tailwarp.bench_profile import profile_iterations
from tailwarp.env import make_env
from tailwarp.sim.batched_sim import resolve_device


def _sync(device: torch.device) -> None:
    if device.type == "cuda":
        torch.cuda.synchronize(device)


def _timed(fn, repeats: int, device: torch.device) -> float:
    """Seconds per call of `fn` (after one warm-up call)."""
    fn()
    _sync(device)
    t0 = time.perf_counter()
    for _ in range(repeats):
        fn()
    _sync(device)
    return (time.perf_counter() - t0) / repeats


def step_breakdown(env, repeats: int) -> dict[str, float]:
    """Milliseconds per call of each stage of `env.step`, each run alone and synchronised."""
    dev = env.device
    masks = env.sections.masks()
    parts = {
        "physics": env.sim.step,
        "state_update": env.state.update,
        "terminations": lambda: env.terminations.compute(masks),
        "rewards": lambda: env.rewards.compute(masks),
        "observations": env.observations.compute,
        "reset_none": lambda: env._reset(torch.zeros(env.num_envs, dtype=torch.bool, device=dev)),
    }
    return {k: 1e3 * _timed(fn, repeats, dev) for k, fn in parts.items()}


def _gpu_in_use(device: torch.device) -> float:
    free, total = torch.cuda.mem_get_info(device)
    return (total - free) / 1e9


def _gpu_memory(device: torch.device, in_use_before_gb: float) -> dict[str, float]:
    """Device memory: all allocators (`cudaMemGetInfo`), also what this bench added, and torch's peak.

    `bench_gb` (= in use now − in use before the env was built) is the figure to compare: in a Hydra
    multirun the earlier jobs' memory is not all given back, so `in_use_gb` grows from job to job."""
    if device.type != "cuda":
        return {}
    now = _gpu_in_use(device)
    return {"in_use_gb": now, "bench_gb": now - in_use_before_gb,
            "torch_peak_gb": torch.cuda.max_memory_allocated(device) / 1e9}


def _record_iteration_times(runner) -> dict[str, list[float]]:
    """rsl_rl's own split of each PPO iteration, as it hands it to its logger: `collect_s` (acting and
    env steps) and `learn_s` (returns and the update). Host clocks without a device sync, so GPU work
    queued during collection can land in `learn_s`; their sum is the iteration less what lies outside both
    clocks (~0.01 s of 0.373 at 4096 worlds, session 32)."""
    times: dict[str, list[float]] = {"collect_s": [], "learn_s": []}
    log = runner.logger.log

    def log_and_record(**kw):
        times["collect_s"].append(float(kw["collect_time"]))
        times["learn_s"].append(float(kw["learn_time"]))
        return log(**kw)

    runner.logger.log = log_and_record
    return times


TRAIN_LOGGERS = ("none", "tailwarp", "rsl_rl")


def _bench_runner(env, cfg: DictConfig, logger: str, log_dir: str, device: str):
    """The runner timed for the training figure (`bench.train_logger`): rsl_rl's without a log folder
    (`none`), or with one, with rsl_rl's logger (`rsl_rl`) or tailwarp's (`tailwarp`, as in training)."""
    train_cfg = copy.deepcopy(OmegaConf.to_container(cfg.agent, resolve=True))
    if logger == "tailwarp":
        from tailwarp.ppo_runner import TailwarpRunner

        return TailwarpRunner(env, train_cfg, log_dir=log_dir, device=device)
    from rsl_rl.runners import OnPolicyRunner

    with contextlib.redirect_stdout(io.StringIO()):
        return OnPolicyRunner(env, train_cfg, log_dir=log_dir if logger == "rsl_rl" else None, device=device)


def _close_writer(runner) -> None:
    """Each rsl_rl `learn()` opens a TensorBoard writer and leaves it open: close it."""
    writer = runner.logger.writer
    if writer is not None and hasattr(writer, "close"):
        writer.close()


def run_bench(cfg: DictConfig) -> dict:
    steps = int(cfg.bench.steps)
    train_iterations = int(cfg.bench.train_iterations)
    want = torch.device(resolve_device(str(cfg.device)))
    cuda = want.type == "cuda"
    if cuda:  # a clean slate for the memory figures (multirun: earlier jobs ran in this process)
        import gc

        gc.collect()
        torch.cuda.empty_cache()
        torch.cuda.reset_peak_memory_stats()
    in_use_before = _gpu_in_use(want) if cuda else 0.0
    env = make_env(cfg)
    dev, n = env.device, env.num_envs
    print(f"[bench] robot={cfg.robot.name} task={cfg.task.name} num_envs={n} device={dev} "
          f"decimation={env.decimation} timestep={cfg.sim.timestep}", flush=True)
    name = torch.cuda.get_device_name(dev) if dev.type == "cuda" else "cpu"

    env.sim.step()  # compiles + captures
    physics_s = _timed(env.sim.step, steps, dev) / env.decimation
    physics = n / physics_s
    with torch.inference_mode():
        actions = 0.3 * torch.randn(n, env.num_actions, device=dev)
        env_s = _timed(lambda: env.step(actions), steps, dev)
        breakdown = step_breakdown(env, max(10, steps // 4))
    env_rate = n / env_s

    train_rate, train_split, profile = None, None, None
    profile_k = int(cfg.bench.get("profile_iterations", 0))
    if profile_k > 0 and train_iterations <= 0:
        raise ValueError("bench.profile_iterations needs bench.train_iterations > 0 (the profile follows the timed training)")
    logger = str(cfg.bench.get("train_logger", "none"))
    if logger not in TRAIN_LOGGERS:
        raise ValueError(f"bench.train_logger={logger!r}: choose one of {list(TRAIN_LOGGERS)}")
    if train_iterations > 0:
        with tempfile.TemporaryDirectory(prefix="tailwarp-bench-") as log_dir:
            runner = _bench_runner(env, cfg, logger, log_dir, str(dev))
            runner.learn(1)  # warm-up (allocations, first update)
            _close_writer(runner)
            split = _record_iteration_times(runner)
            _sync(dev)
            t0 = time.perf_counter()
            runner.learn(train_iterations)
            _sync(dev)
            train_rate = train_iterations * env.num_steps_per_env * n / (time.perf_counter() - t0)
            _close_writer(runner)  # before the folder goes: TensorBoard's writer flushes from a thread
            train_split = {k: sum(v) / len(v) for k, v in split.items()} if split["collect_s"] else None
            if profile_k > 0:
                profile = profile_iterations(runner, profile_k, dev)
                _close_writer(runner)
                print(describe_profile(profile), flush=True)

    result = {
        "device": name, "robot": str(cfg.robot.name), "task": str(cfg.task.name), "num_envs": n,
        "decimation": env.decimation, "timestep": float(cfg.sim.timestep),
        "physics_steps_per_s": physics, "env_steps_per_s": env_rate,
        "env_over_physics": env_rate / (physics / env.decimation),
        "train_steps_per_s": train_rate, "train_logger": logger, "train_iteration_s": train_split,
        "step_breakdown_ms": breakdown, "profile": profile,
        "env_step_ms": 1e3 * env_s, "gpu_memory_gb": _gpu_memory(dev, in_use_before),
    }
    print(json.dumps(result, indent=2), flush=True)
    if cfg.get("out"):
        out = Path(str(cfg.out))
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(result, indent=2) + "\n")
    env.close()
    return result
