"""Where a training iteration's time goes: `mode=bench bench.profile_iterations=K` (tailwarp/bench.py).

rsl_rl's learn loop, per iteration: `num_steps_per_env` times `alg.act` → `env.step` → `alg.process_env_step`
→ `logger.process_env_step`, then `alg.compute_returns`, `alg.update` and `logger.log`. This module runs K
iterations with each of those calls wrapped, and reports per iteration (JSON block `profile`):
- `wall_s`: the iteration, synchronised at its ends (with the phase timers only, no profiler);
- `gpu_busy_s` / `gpu_idle_fraction` / `kernels`: from K more iterations under torch.profiler's CUDA activity:
  every device event of the process (kernels, copies and memsets; those of warp's captured graphs where CUPTI
  reports them), busy time as the union of their intervals, the idle share against `wall_s` (the profiled
  iterations' own wall time, slowed by the profiler's host work, is `profiled_wall_s`); None on the CPU.
  A lower bound of the GPU's work: on an H200 (session 34, 4096 worlds) the intervals summed to less than physics
  alone takes by the wall clock, so the idle share overstates how long the GPU waits for the host;
- `phases`: for each wrapped call, `host_s` (the CPU's time inside it, no sync added: launching, Python, and
  waiting wherever the call reads the device) and `calls`;
- `host_syncs`: on CUDA, the call sites torch's sync debug mode flags in one more iteration (where the CPU
  waits for the GPU; warp's own waits are not seen by it).
A GPU busy time well below the wall time means the GPU waits for the CPU: the phases with the largest
`host_s` are where to look.
"""

from __future__ import annotations

import contextlib
import functools
import time
import warnings

import torch

PHASES = {  # name: (owner attribute path on the runner, method)
    "env.step": ("env", "step"),
    "alg.act": ("alg", "act"),
    "alg.process_env_step": ("alg", "process_env_step"),
    "logger.process_env_step": ("logger", "process_env_step"),
    "alg.compute_returns": ("alg", "compute_returns"),
    "alg.update": ("alg", "update"),
    "logger.log": ("logger", "log"),
}


def kernel_stats(prof) -> tuple[int, float]:
    """(number of device events: kernels, copies, memsets; seconds the device was busy: the union of their
    intervals) of a finished torch.profiler run; (0, 0.0) when it recorded none."""
    spans = sorted((e.time_range.start, e.time_range.end) for e in prof.events()
                   if e.device_type == torch.autograd.DeviceType.CUDA)
    busy, end = 0.0, float("-inf")
    for start, stop in spans:
        if stop > end:
            busy += stop - max(start, end)
            end = stop
    return len(spans), busy / 1e6  # the profiler's clock is in microseconds


_CLASS_METHOD = object()  # marks a phase method that was the class's, not set on the instance


def _wrap_phases(runner, timings: dict[str, list[float]]) -> list[tuple[object, str, object]]:
    """Put a host timer around each phase's method (an instance attribute over what was there); returns what
    to put back: (owner, method name, the instance's own attribute or _CLASS_METHOD)."""
    wrapped = []
    for name, (owner_name, method) in PHASES.items():
        owner = getattr(runner, owner_name)
        inner = getattr(owner, method)

        @functools.wraps(inner)
        def timed(*args, _inner=inner, _name=name, **kwargs):
            t0 = time.perf_counter()
            out = _inner(*args, **kwargs)
            timings[_name].append(time.perf_counter() - t0)
            return out

        wrapped.append((owner, method, vars(owner).get(method, _CLASS_METHOD)))
        setattr(owner, method, timed)
    return wrapped


def _sync_sites(runner) -> list[str]:
    """Call sites of one more iteration where torch's sync debug mode warns (CUDA only)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        torch.cuda.set_sync_debug_mode("warn")
        try:
            runner.learn(1)
        finally:
            torch.cuda.set_sync_debug_mode("default")
    return sorted({f"{w.filename}:{w.lineno}: {str(w.message).splitlines()[0]}" for w in caught
                   if "debug mode is a prototype" not in str(w.message)})


def _timed_learn(runner, iterations: int, device: torch.device, activities=None):
    """Seconds per iteration of ``runner.learn(iterations)``, synchronised at both ends; under torch.profiler
    with ``activities`` when given. Returns (seconds, profiler or None)."""
    from torch.profiler import profile

    cuda = device.type == "cuda"
    if cuda:
        torch.cuda.synchronize(device)
    t0 = time.perf_counter()
    with profile(activities=activities) if activities else contextlib.nullcontext() as prof:
        runner.learn(iterations)
        if cuda:
            torch.cuda.synchronize(device)
    return (time.perf_counter() - t0) / iterations, prof


def profile_iterations(runner, iterations: int, device: torch.device) -> dict:
    """Run ``iterations`` PPO iterations of an rsl_rl runner (already warmed up) with the phase timers, then on
    CUDA as many again under torch.profiler (apart, so that the host's timing is not the profiler's) and one with
    torch's sync debug mode; the per-iteration figures described in the module docstring."""
    from torch.profiler import ProfilerActivity

    cuda = device.type == "cuda"
    timings: dict[str, list[float]] = {name: [] for name in PHASES}
    wrapped = _wrap_phases(runner, timings)
    try:
        wall, _ = _timed_learn(runner, iterations, device)
    finally:
        for owner, method, before in reversed(wrapped):
            if before is _CLASS_METHOD:
                delattr(owner, method)
            else:
                setattr(owner, method, before)
    result = {
        "iterations": iterations, "wall_s": wall,
        "phases": {name: {"host_s": sum(t) / iterations, "calls": len(t) / iterations} for name, t in timings.items()},
        "gpu_busy_s": None, "gpu_idle_fraction": None, "kernels": None, "profiled_wall_s": None, "host_syncs": [],
    }
    if cuda:
        profiled_wall, prof = _timed_learn(runner, iterations, device, [ProfilerActivity.CPU, ProfilerActivity.CUDA])
        kernels, busy = kernel_stats(prof)
        # the kernels take as long with the profiler as without; the host does not: the idle share is against wall_s
        result.update(gpu_busy_s=busy / iterations, profiled_wall_s=profiled_wall, kernels=kernels / iterations,
                      gpu_idle_fraction=max(0.0, 1.0 - busy / iterations / wall), host_syncs=_sync_sites(runner))
    return result


def describe(profile: dict) -> str:
    """The profile as a few printed lines, largest phase first."""
    lines = [f"[bench] profile of {profile['iterations']} training iterations: {profile['wall_s']:.3f} s an iteration"
             + (f", GPU busy {profile['gpu_busy_s']:.3f} s ({100 * (1 - profile['gpu_idle_fraction']):.0f} %), "
                f"{profile['kernels']:.0f} kernels" if profile["gpu_busy_s"] is not None else "")]
    for name, p in sorted(profile["phases"].items(), key=lambda kv: -kv[1]["host_s"]):
        lines.append(f"[bench]   {name:<24} host {p['host_s']:.4f} s in {p['calls']:.0f} calls")
    lines += [f"[bench]   host sync: {site}" for site in profile["host_syncs"]]
    return "\n".join(lines)
