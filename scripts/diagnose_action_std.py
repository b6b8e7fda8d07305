"""Which joints does a policy use? Its learned action noise says it, without a simulator.

    python scripts/diagnose_action_std.py [POLICY ...] [--figure docs/figures/action-std.png]

POLICY: zoo folders, run folders or checkpoint files (default: every folder of runs/zoo/ with a
policy.pt). For each, prints the std of the Gaussian over each action group (front legs, hind legs,
arm) as the policy samples it: rsl_rl's learned `distribution.std_param` clamped by the run's
`std_range`, and how many of the group's actions sit at that cap.

Why it tells: PPO moves an action's std by two forces, the policy gradient (which shrinks the noise of
an action whose value matters to the return) and the entropy bonus (`entropy_coef`, which grows every
std alike). An action whose std has climbed to the cap (the presets cap it at 0.5 or 0.8: docs/training.md,
"Settings used") is one whose noise the return does not notice. Measured on the shipped policies
(session 12): in the turn the front legs sit at 0.39-0.40, the hind legs and the WidowX's arm at the
cap 0.8; in balance and aerial every action sits at the cap 0.5.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import torch
import yaml

from tailwarp.runs import load_policy_checkpoint, run_checkpoint

GROUPS = (("front legs", ("FR_", "FL_")), ("hind legs", ("HR_", "HL_")), ("arm", ("arm_",)))


def _config(path: Path) -> dict:
    """The run config next to a policy (its folder's config.yaml), {} if there is none."""
    folder = path if path.is_dir() else path.parent
    cfg = folder / "config.yaml"
    return yaml.safe_load(cfg.read_text()) if cfg.is_file() else {}


def action_std(path: Path) -> dict:
    """`{"name", "iterations", "init_std", "actions": [names], "std": [floats], "groups": {group: mean}}`
    of one policy. Raises ValueError for a checkpoint without a per-action std or action names."""
    ckpt = load_policy_checkpoint(path)
    actor = ckpt["actor_state_dict"]
    cfg = _config(path)
    dist = ((cfg.get("agent") or {}).get("actor") or {}).get("distribution_cfg") or {}
    lo, hi = (dist.get("std_range") or [1e-6, 1e6])[:2]
    if "distribution.std_param" in actor:
        std = actor["distribution.std_param"].clamp(float(lo), float(hi))
    elif "distribution.log_std_param" in actor:
        std = actor["distribution.log_std_param"].exp().clamp(float(lo), float(hi))
    else:
        raise ValueError(f"{path}: its actor has no learned action std (distribution.std_param)")
    actions = [str(a) for a in ((ckpt.get("infos") or {}).get("observation_layout") or {}).get("actions", [])]
    if len(actions) != std.numel():
        raise ValueError(f"{path}: {std.numel()} action stds but {len(actions)} action names in its layout")
    caps = torch.full_like(std, float(hi))
    arm_cap = cfg.get("arm_std_max")  # the run's cap of the arm's actions (tailwarp.ppo_runner.cap_action_std)
    if arm_cap is not None:
        arm = torch.tensor([a.startswith("arm_") for a in actions], dtype=torch.bool)
        caps[arm] = torch.clamp(caps[arm], max=float(arm_cap))
    std = torch.minimum(std, caps)
    at_cap = std >= caps * (1 - 1e-6)
    groups = {}
    for group, prefixes in GROUPS:
        idx = [i for i, a in enumerate(actions) if a.startswith(prefixes)]
        if idx:
            groups[group] = {"mean": float(std[idx].mean()), "at_cap": int(at_cap[idx].sum()), "n": len(idx)}
    name = path.name if path.is_dir() else f"{path.parent.name}/{path.name}"
    return {"name": name, "iterations": ckpt.get("iter"), "init_std": dist.get("init_std"), "cap": float(hi),
            "actions": actions, "std": [float(s) for s in std], "groups": groups}


def table(rows: list[dict]) -> str:
    """One line per policy: each group's mean std and `(k/n at the cap)`."""
    head = f"{'policy':<28} {'iters':>6} {'cap':>5}" + "".join(f" {g + ' (at cap)':>18}" for g, _ in GROUPS)
    lines = [head]
    for r in rows:
        cells = ""
        for g, _ in GROUPS:
            c = r["groups"].get(g)
            cells += f" {c['mean']:>10.2f} ({c['at_cap']}/{c['n']})" if c else f" {'-':>18}"
        lines.append(f"{r['name']:<28} {str(r['iterations']):>6} {r['cap']:>5.2g}{cells}")
    return "\n".join(lines)


def figure(rows: list[dict], out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(11, 4.2))
    width = 0.8 / max(len(rows), 1)
    names = max((r["actions"] for r in rows), key=len)
    for k, r in enumerate(rows):
        x = [names.index(a) + (k - (len(rows) - 1) / 2) * width for a in r["actions"]]
        ax.bar(x, r["std"], width, label=f"{r['name']} ({r['iterations']} it)")
    for cap in {r["cap"] for r in rows if r["cap"] < 10}:
        ax.axhline(cap, color="k", lw=0.8, ls="--")
    ax.set_xticks(range(len(names)), [n.replace("arm_", "arm\n") for n in names], fontsize=7, rotation=90)
    ax.set_ylabel("learned action std (policy units; × action scale = rad)")
    ax.set_title("Action noise per joint; at the cap (dashed: the run's std_range) the return does not notice it")
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    plt.close(fig)


def main(argv: list[str] | None = None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("policies", nargs="*", type=Path, help="zoo/run folders or checkpoints (default: runs/zoo/*)")
    ap.add_argument("--zoo", type=Path, default=Path("runs/zoo"))
    ap.add_argument("--figure", type=Path, default=None, help="write a bar chart of every action's std here")
    args = ap.parse_args(argv)
    paths = args.policies or sorted(p for p in args.zoo.iterdir() if (p / "policy.pt").is_file())
    if not paths:
        raise SystemExit(f"no policies given and none in {args.zoo}")
    for p in paths:
        if p.is_dir():
            run_checkpoint(p)  # a clear error for a folder without a checkpoint
    rows = [action_std(p) for p in paths]
    print(table(rows))
    if args.figure is not None:
        figure(rows, args.figure)
        print(f"figure: {args.figure}")
    return rows


if __name__ == "__main__":
    main()
