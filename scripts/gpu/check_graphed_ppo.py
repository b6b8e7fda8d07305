"""Check and time GraphedPPO's CUDA graph against rsl_rl's PPO and SyncFreePPO, without a simulator.

Each algorithm gets the same networks (conf/agent/ppo.yaml: actor and critic 512-256-128, 5 epochs × 4
mini-batches) and the same random rollouts (NUM_ENVS × 24 steps of random observations, rewards and dones),
then updates. Printed per algorithm: the median update time (GraphedPPO's first two updates, the eager warm-up
and the capture, left out), rsl_rl's acting time per env step, the largest parameter difference from PPO after
each update, and, from torch.profiler over one update, how many kernels ran and how long the GPU was busy
against the update's wall time (busy ≪ wall: the CPU's launching bounds it).

    python scripts/gpu/check_graphed_ppo.py --device cuda --out $OUT/graphed.json     # GPU machine
    python scripts/gpu/check_graphed_ppo.py --device cpu --num-envs 64 --updates 3    # here: no graph, a smoke run
"""

from __future__ import annotations

import argparse
import inspect
import json
import statistics
import time
import warnings
from pathlib import Path

import torch
from omegaconf import OmegaConf
from rsl_rl.algorithms import PPO
from rsl_rl.models import MLPModel
from rsl_rl.storage import RolloutStorage
from tensordict import TensorDict

from tailwarp.bench_profile import kernel_stats
from tailwarp.ppo import SyncFreePPO
from tailwarp.ppo_graphed import GraphedPPO

ROOT = Path(__file__).resolve().parents[2]
GAUSS = "tailwarp.distributions:SyncFreeGaussian"
ALGORITHMS = {"PPO": (PPO, None), "SyncFreePPO": (SyncFreePPO, None), "GraphedPPO": (GraphedPPO, None),
              "GraphedPPO+SyncFreeGaussian": (GraphedPPO, GAUSS)}


def build(cls, distribution: str | None, n: int, t: int, obs_dim: int, act_dim: int, device: str):
    agent = OmegaConf.to_container(OmegaConf.load(ROOT / "conf/agent/ppo.yaml"), resolve=True)
    if distribution:
        agent["actor"]["distribution_cfg"]["class_name"] = distribution
    accepted = inspect.signature(PPO.__init__).parameters  # the runner's keys (share_cnn_encoders) stay out
    alg_kw = {k: v for k, v in agent["algorithm"].items() if k in accepted}
    torch.manual_seed(0)
    obs = TensorDict({"policy": torch.zeros(n, obs_dim, device=device), "critic": torch.zeros(n, obs_dim, device=device)},
                     batch_size=[n])
    groups = agent["obs_groups"]
    make = lambda cfg, out, name: MLPModel(obs, groups, name, out, hidden_dims=cfg["hidden_dims"],  # noqa: E731
                                           activation=cfg["activation"], obs_normalization=cfg["obs_normalization"],
                                           distribution_cfg=cfg["distribution_cfg"]).to(device)
    actor, critic = make(agent["actor"], act_dim, "actor"), make(agent["critic"], 1, "critic")
    storage = RolloutStorage("rl", n, t, obs, [act_dim], device)
    return cls(actor, critic, storage, device=device, **alg_kw)


def sync(device: str) -> None:
    if device.startswith("cuda"):
        torch.cuda.synchronize()


def rollout(alg, seed: int, n: int, t: int, obs_dim: int, device: str) -> float:
    """Fill the storage with a random rollout (the same for every algorithm given the seed); seconds per step."""
    gen = torch.Generator(device=device).manual_seed(seed)
    torch.manual_seed(seed)
    new_obs = lambda: TensorDict({g: torch.randn(n, obs_dim, generator=gen, device=device)  # noqa: E731
                                  for g in ("policy", "critic")}, batch_size=[n])
    obs = new_obs()
    sync(device)
    t0 = time.perf_counter()
    with torch.inference_mode():
        for _ in range(t):
            alg.act(obs)
            obs = new_obs()
            dones = (torch.rand(n, generator=gen, device=device) < 0.05).float()
            alg.process_env_step(obs, torch.randn(n, generator=gen, device=device), dones, {})
        alg.compute_returns(obs)
    sync(device)
    return (time.perf_counter() - t0) / t


def record_syncs(alg) -> list[str]:
    """On CUDA, list where GraphedPPO's first (eager) loop makes the CPU wait for the GPU (torch's sync debug mode):
    the operations a CUDA graph cannot hold."""
    found: list[str] = []
    loop = alg._loop

    def first_loop():
        alg._loop = loop
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            torch.cuda.set_sync_debug_mode("warn")
            try:
                loop()
            finally:
                torch.cuda.set_sync_debug_mode("default")
        found.extend(sorted({f"{w.filename}:{w.lineno}: {str(w.message).splitlines()[0]}" for w in caught
                             if "debug mode is a prototype" not in str(w.message)}))  # the mode's own notice
    alg._loop = first_loop
    return found


def profile_update(alg, device: str) -> dict:
    """Kernels launched and GPU busy time in one update, against its wall time."""
    from torch.profiler import ProfilerActivity, profile

    acts = [ProfilerActivity.CPU] + ([ProfilerActivity.CUDA] if device.startswith("cuda") else [])
    sync(device)
    t0 = time.perf_counter()
    with profile(activities=acts) as prof:
        alg.update()
        sync(device)
    wall = time.perf_counter() - t0
    kernels, busy_s = kernel_stats(prof)  # busy: the union of the kernels' intervals (one stream: their sum)
    top = prof.key_averages().table(sort_by="self_cuda_time_total" if kernels else "self_cpu_time_total", row_limit=12)
    return {"wall_ms": 1e3 * wall, "kernels": kernels, "gpu_busy_ms": 1e3 * busy_s, "top": top}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--device", default="cuda")
    ap.add_argument("--num-envs", type=int, default=4096)
    ap.add_argument("--steps", type=int, default=24, help="env steps per env per rollout (agent.num_steps_per_env)")
    ap.add_argument("--obs", type=int, default=87, help="observation size (WidowX balance: 87)")
    ap.add_argument("--act", type=int, default=18, help="action size (WidowX: 18)")
    ap.add_argument("--updates", type=int, default=8)
    ap.add_argument("--out", type=Path, default=None)
    a = ap.parse_args()
    if a.device.startswith("cuda") and not torch.cuda.is_available():
        raise SystemExit(f"check_graphed_ppo: --device {a.device} but torch sees no CUDA device")
    shape = (a.num_envs, a.steps, a.obs, a.act, a.device)
    algs = {name: build(cls, dist, *shape) for name, (cls, dist) in ALGORITHMS.items()}
    result = {"device": torch.cuda.get_device_name() if a.device.startswith("cuda") else "cpu",
              "num_envs": a.num_envs, "steps": a.steps, "algorithms": {}}
    params = {}
    for name, alg in algs.items():
        update_s, act_s, losses, snaps = [], [], [], []
        syncs = record_syncs(alg) if isinstance(alg, GraphedPPO) and alg.graphed else []
        for k in range(a.updates):
            act_s.append(rollout(alg, 100 + k, a.num_envs, a.steps, a.obs, a.device))
            sync(a.device)
            t0 = time.perf_counter()
            losses.append(alg.update())
            sync(a.device)
            update_s.append(time.perf_counter() - t0)
            snaps.append(torch.cat([p.detach().flatten() for p in list(alg.actor.parameters())
                                    + list(alg.critic.parameters())]).clone())
        params[name] = snaps
        rollout(alg, 999, a.num_envs, a.steps, a.obs, a.device)
        prof = profile_update(alg, a.device)
        timed = update_s[2:] if len(update_s) > 2 else update_s
        result["algorithms"][name] = {
            "graphed": bool(getattr(alg, "_graph", None) is not None),
            "update_ms_median": 1e3 * statistics.median(timed), "update_ms_all": [1e3 * s for s in update_s],
            "act_ms_per_step_median": 1e3 * statistics.median(act_s), "losses": losses,
            "profile": {k: v for k, v in prof.items() if k != "top"},
            "capture_error": getattr(alg, "capture_error", None), "syncs_in_first_loop": syncs}
        print(f"== {name}: update {1e3 * statistics.median(timed):.1f} ms (median of {len(timed)}), "
              f"acting {1e3 * statistics.median(act_s):.2f} ms per env step; profiled update {prof['wall_ms']:.1f} ms wall, "
              f"{prof['kernels']} kernels, GPU busy {prof['gpu_busy_ms']:.1f} ms")
        print(prof["top"])
        if isinstance(alg, GraphedPPO):
            print(f"{name}: graphed {result['algorithms'][name]['graphed']}, capture error {alg.capture_error}; "
                  f"host reads in its first loop: {len(syncs)}")
            for where in syncs:
                print("   ", where)
    for name in [n for n in ALGORITHMS if n != "PPO"]:
        diff = [float((p - q).abs().max()) for p, q in zip(params[name], params["PPO"])]
        loss_diff = [max(abs(x[k] - y[k]) / max(abs(y[k]), 1e-6) for k in y)
                     for x, y in zip(result["algorithms"][name]["losses"], result["algorithms"]["PPO"]["losses"])]
        result["algorithms"][name]["max_param_diff_vs_ppo"] = diff
        result["algorithms"][name]["max_loss_rel_diff_vs_ppo"] = loss_diff
        print(f"{name} against PPO, update by update: largest parameter difference "
              + " ".join(f"{d:.1e}" for d in diff) + "; largest relative loss difference "
              + " ".join(f"{d:.1e}" for d in loss_diff))
    if a.out:
        a.out.parent.mkdir(parents=True, exist_ok=True)
        a.out.write_text(json.dumps(result, indent=1))
        print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
