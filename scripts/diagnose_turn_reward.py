"""Does the turn's reward see the push-out? Reward of each evaluation turn against its push-out.

    python scripts/diagnose_turn_reward.py CKPT_OR_FOLDER [...] [--speed 4.5] [--repeats 32] [--window 2.0]
        [--labels a b ...] [--out table.json] [--set KEY=VALUE ...]
    python scripts/diagnose_turn_reward.py --from-json a.json b.json [--labels ...]   (pool earlier --out files)
    python scripts/diagnose_turn_reward.py --landscape

Session 14 found the turn policies' push-out at 4.5 m/s moving by up to 0.3 m from checkpoint to
checkpoint of one run while the training reward stayed flat (docs/results/turn-checkpoints-session14/).
If the reward hardly changes with the push-out, PPO has little reason to turn tighter, and an arm that
could make the turn tighter is not worth learning to swing. This measures it directly: each checkpoint
(a ``model_<k>.pt`` file, or a run / zoo folder) runs the evaluation's 135° turn protocol
(tailwarp.eval.protocols.run_turn, its config.yaml with the constraint rules off, mean actions) at one
commanded speed, and for every episode that did not fall we sum, over ``--window`` s from the command,
the reward the env pays (eq. 1: r_pos · exp(0.02 · r_neg)) and each objective term's k·f.

Printed: per checkpoint, the median push-out, how long the turn section lasted (it ends once the heading
is within task.sections.turn_ends_deg of the command) and the mean yaw rate toward the command in it,
how far the path itself (the base's horizontal velocity, over 0.1 s) had turned toward the command by the
section's end and the speed there (a body can yaw 125° while its centre of mass still runs the old way),
the mean reward over the window and its objective terms;
the Spearman rank correlation of reward and push-out over the episodes of each checkpoint, and over the
checkpoints (their medians); and the least-squares slope, reward per metre of push-out, over all
episodes, with what 0.5 m less push-out (the paper's arm gain at 4.5 m/s) is worth as a fraction of the
window's reward. ``--set KEY=VALUE`` rescores the same turns under another setting (the policy still
acts as trained; ``+KEY=VALUE`` adds one, e.g. a reward term), ``--landscape`` prints what the yaw-rate and heading terms alone pay an idealised
constant-rate turn, for each yaw-rate form (no simulator).
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
import torch
import yaml
from omegaconf import OmegaConf

from tailwarp.env import make_env
from tailwarp.eval import metrics as M
from tailwarp.eval.policy import build_actor, policy_fn
from tailwarp.eval.protocols import TurnSettings, folder_eval_config, run_turn
from tailwarp.managers import combine_reward
from tailwarp.runs import load_policy_checkpoint
from tailwarp.terms.rewards import yaw_rate_form, yaw_rate_toward_command


def config_folder(path: Path) -> Path:
    """The folder whose config.yaml describes ``path`` (a checkpoint file's own folder, or the folder)."""
    return path if path.is_dir() else path.parent


def cfg_episode_s(path: Path) -> float:
    return float(folder_eval_config(config_folder(path)).task.episode_length_s)


def turn_checkpoints_parser(doc: str, repeats: int) -> argparse.ArgumentParser:
    """The arguments the turn diagnostics share: checkpoints, --from-json, --labels, --speed, --repeats,
    --out (each script adds its own)."""
    ap = argparse.ArgumentParser(description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("checkpoints", nargs="*", type=Path, help="model_<k>.pt files or run / zoo folders")
    ap.add_argument("--from-json", nargs="+", type=Path, help="pool these earlier --out files instead of measuring")
    ap.add_argument("--labels", nargs="+", help="one per checkpoint (default: the paths)")
    ap.add_argument("--speed", type=float, default=4.5)
    ap.add_argument("--repeats", type=int, default=repeats)
    ap.add_argument("--out", type=Path, help="also write the per-turn rows here (JSON)")
    return ap


def checked_labels(checkpoints: list[Path], labels: list[str] | None) -> list[str]:
    """One label per checkpoint (its path by default); SystemExit if none is given, the counts differ,
    or a path does not exist."""
    if not checkpoints:
        raise SystemExit("give checkpoints (model_<k>.pt files or run / zoo folders), or --from-json FILE ...")
    labels = labels or [str(p) for p in checkpoints]
    if len(labels) != len(checkpoints):
        raise SystemExit(f"--labels: {len(labels)} given for {len(checkpoints)} checkpoints")
    for p in checkpoints:
        if not p.exists():
            raise SystemExit(f"{p}: no such checkpoint or folder")
    return labels


def load_out_files(paths: list[Path], script: str) -> tuple[list[dict], list[str]]:
    """The results and labels of earlier ``--out`` files of ``script`` (``{"labels": [...], "results":
    [...]}``), in order; SystemExit naming the file that is missing or not one."""
    results, labels = [], []
    for p in paths:
        if not p.is_file():
            raise SystemExit(f"--from-json {p}: no such file")
        data = json.loads(p.read_text())
        if not isinstance(data, dict) or "results" not in data or len(data.get("labels", [])) != len(data["results"]):
            raise SystemExit(f"--from-json {p}: not a {script} --out file")
        results += data["results"]
        labels += data["labels"]
    return results, labels


def write_out_file(path: Path, labels: list[str], results: list[dict]) -> None:
    """Keep what was measured (``--out``), before any report can fail."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"labels": labels, "results": results}, indent=1))
    print(f"wrote {path}")


def spearman(x, y) -> float:
    x, y = np.asarray(x, float), np.asarray(y, float)
    if x.size < 3 or np.ptp(x) == 0 or np.ptp(y) == 0:
        return math.nan
    rx, ry = np.argsort(np.argsort(x)), np.argsort(np.argsort(y))
    return float(np.corrcoef(rx, ry)[0, 1])


def path_at(trace, t_end: float, span_s: float = 0.1) -> tuple[float, float]:
    """(degrees the path has turned toward the commanded heading, speed m/s) at ``t_end``: the direction
    and size of the base's mean horizontal velocity over the ``span_s`` before ``t_end``, against that
    over the ``span_s`` before the command (a gait's sway averaged out); signed so that turning toward
    the command is positive, whichever way the command turns."""
    def velocity(t1):
        return (M.interp_at(trace.t, trace.xy, t1) - M.interp_at(trace.t, trace.xy, t1 - span_s)) / span_s
    v0, v1 = velocity(trace.t_cmd), velocity(t_end)
    turned = float(M.wrap_angle(math.atan2(v1[1], v1[0]) - math.atan2(v0[1], v0[0])))
    sign = 1.0 if float(M.wrap_angle(trace.heading_after_rad - trace.heading_before_rad)) >= 0 else -1.0
    return math.degrees(sign * turned), float(np.linalg.norm(v1))


def pushout_moment_s(trace) -> float:
    """When (s) the base is farthest from the ideal line after the command: the push-out's moment."""
    after = trace.t >= trace.t_cmd
    p_cmd = M.interp_at(trace.t, trace.xy, trace.t_cmd)
    dist = M.distance_to_ray(trace.xy[after], p_cmd, trace.heading_after_rad)
    return float(trace.t[after][int(np.argmax(dist))])


def friction_use(trace, mu: float, g: float = 9.81, span_s: float = 0.1, step_s: float = 0.02) -> dict:
    """How much of the floor's friction (at most mu·g of horizontal acceleration for any body) the base's
    motion used in the turn, read from its path alone. a(t) is the base's horizontal acceleration, the
    central difference of its velocity, each over ``span_s`` (a gait's sway smoothed out; the base, not
    the whole robot's centre of mass, so an arm or legs swinging under it add noise).

    - ``decel_frac``: v² / (2·push-out) / (mu·g), v the speed before the command: the constant
      deceleration a straight stop would need to end this far out, against the friction limit. At 135°
      the point-mass bound is within 0.02 m of that stop (scripts/pushout_bound.py), so 1 is the best
      any robot can do and the shortfall is what the motion loses.
    - ``onset_s``: time from the command until |a| first reaches half of mu·g.
    - ``mean_frac``: mean |a| / (mu·g) from the command to the moment of the largest distance from the
      ideal line (the push-out's moment)."""
    h = span_s / 2
    push = M.pushout_max_m(trace.t, trace.xy, trace.t_cmd, trace.heading_after_rad)
    v0 = M.speed_before_mps(trace.t, trace.xy, trace.t_cmd)
    t_push = pushout_moment_s(trace)
    ts = np.arange(trace.t_cmd, min(t_push, trace.t[-1] - 2 * h) + 1e-9, step_s)

    def vel(tq):
        return (M.interp_at(trace.t, trace.xy, tq + h) - M.interp_at(trace.t, trace.xy, tq - h)) / span_s

    acc = np.array([np.linalg.norm(vel(tq + h) - vel(tq - h)) / span_s for tq in ts]) / (mu * g)
    reached = np.nonzero(acc >= 0.5)[0]
    return {"decel_frac": v0 ** 2 / (2 * push) / (mu * g) if push > 0 else math.nan,
            "onset_s": float(ts[reached[0]] - trace.t_cmd) if reached.size else math.nan,
            "mean_frac": float(acc.mean()) if acc.size else math.nan}


def step_reward(weighted: np.ndarray, objective: np.ndarray, factor: float, multiplicative: bool) -> np.ndarray:
    """The reward the env pays (before any termination penalty) from its terms' k·f ``[..., terms]``
    (tailwarp.managers.combine_reward, eq. 1)."""
    combined = combine_reward(torch.as_tensor(weighted), torch.as_tensor(objective, dtype=torch.bool), factor,
                              "multiplicative" if multiplicative else "additive")
    return combined.numpy()


def measure(path: Path, speed: float, repeats: int, window_s: float, overrides: tuple[str, ...] = ()) -> dict:
    """Per-episode push-out and reward sums (total and per objective term) over ``window_s`` from the command.
    ``overrides``: ``key=value`` settings applied to the checkpoint's config (the reward the same turns
    would earn under another setting, e.g. ``task.rewards.objective.yaw_rate.params.form=clipped``)."""
    cfg = folder_eval_config(config_folder(path))
    for item in overrides:
        key, sep, value = item.partition("=")
        add = key.startswith("+")  # +KEY=VALUE adds a setting (a new reward term), as on Hydra's command line
        key = key.lstrip("+")
        if not sep or (OmegaConf.select(cfg, key) is None) != add:
            raise SystemExit(f"--set {item}: expected KEY=VALUE with KEY a setting of {config_folder(path)}/config.yaml"
                             " (or +KEY=VALUE with KEY not one of them)")
        OmegaConf.update(cfg, key, yaml.safe_load(value), merge=False, force_add=add)
    env = make_env(cfg, num_envs=repeats)
    try:
        actor, _ = build_actor(load_policy_checkpoint(path), cfg, env.get_observations())
        act = policy_fn(actor)
        manager = env.rewards
        objective = manager.objective.cpu().numpy()
        names = manager.names
        factor, multiplicative = manager.reward_factor, manager.combine == "multiplicative"
        weighted, turning, rate = [], [], []
        turn_col = env.sections.names.index("turn")

        def policy(obs):
            weighted.append(manager.last_values.detach().cpu().numpy().copy())  # [N, terms] of the step just taken
            turning.append(env.sections.masks()[:, turn_col].cpu().numpy() > 0.5)  # in the turn section now
            rate.append(yaw_rate_toward_command(env).cpu().numpy())  # rad/s toward the command, as yaw_rate reads it
            return act(obs)

        traces, _ = run_turn(env, policy, TurnSettings(speeds_mps=(speed,), repeats=repeats))
        w = np.stack(weighted[1:])  # step k's reward, k = 1..T-1 (entry 0 is the reset's leftover)
        reward = step_reward(w, objective, factor, multiplicative)  # [T, N]
        t = env.dt * np.arange(1, w.shape[0] + 1)
        t_cmd = traces[0].t_cmd
        inside = (t > t_cmd) & (t <= t_cmd + window_s)
        ok = [i for i, tr in enumerate(traces) if tr.fell_at_s is None]
        sec = np.stack(turning[1:]) & inside[:, None]  # [T, N]: the turn section's steps in the window
        w_turn = np.stack(rate[1:])
        ends = {i: float(t[sec[:, i]][-1]) if sec[:, i].any() else math.nan for i in ok}  # the turn section's last step
        at_end = {i: path_at(traces[i], ends[i]) if math.isfinite(ends[i]) else (math.nan, math.nan) for i in ok}
        mu = float(cfg.sim.floor_friction)
        grip = {i: friction_use(traces[i], mu) for i in ok}
        return {
            "checkpoint": str(path), "speed_mps": speed, "episodes": len(traces), "falls": len(traces) - len(ok),
            "pushout_m": [traces[i].metrics()["pushout_max_m"] for i in ok],
            "reward": [float(reward[inside, i].sum()) for i in ok],
            "rollout_reward": [float(reward[:, i].sum()) for i in ok],  # the whole rollout: run-up, turn, after
            "rollout_s": float(t[-1]),
            "turn_section_s": [float(sec[:, i].sum() * env.dt) for i in ok],
            "turn_yaw_rate": [float(w_turn[sec[:, i], i].mean()) if sec[:, i].any() else math.nan for i in ok],
            "path_turned_deg": [at_end[i][0] for i in ok],  # at the turn section's end
            "speed_at_section_end_mps": [at_end[i][1] for i in ok],
            **{k: [grip[i][k] for i in ok] for k in ("decel_frac", "onset_s", "mean_frac")},  # friction_use
            "terms": {n: [float(w[inside, i, j].sum()) for i in ok] for j, n in enumerate(names) if objective[j]},
        }
    finally:
        env.close()


def landscape(rates, window_s: float = 2.0, angle_deg: float = 135.0, ends_deg: float = 10.0,
              dt: float = 0.02, k_yaw: float = 3.0, k_heading: float = 4.5, heading_scale: float = 2.5) -> dict:
    """The idealised turn: the body yaws at a constant ``w`` rad/s from ``angle_deg`` off the command to it
    and holds it. Per rate, the yaw-rate term (k_w·f while in the turn section, which ends once within
    ``ends_deg``, as conf/task/turn.yaml's turn_ends_deg) and the heading term (k_φ·exp(−2.5·|Δφ|)) summed
    over ``window_s`` from the command, for each of tailwarp.terms.rewards.yaw_rate's forms. It leaves out
    the velocity and air-time terms and the constraint factor: what the yaw terms alone pay for speed."""
    forms = {name: (lambda w, name=name: float(yaw_rate_form(torch.tensor([float(w)]), name)[0]))
             for name in ("saturating", "clipped", "paper")}
    out = {}
    for w in rates:
        phi, turning, heading = math.radians(angle_deg), True, 0.0
        yaw = dict.fromkeys(forms, 0.0)
        for _ in range(int(round(window_s / dt))):
            phi = max(0.0, phi - w * dt)
            turning = turning and math.degrees(phi) >= ends_deg
            heading += k_heading * math.exp(-heading_scale * phi)
            if turning:
                for name, f in forms.items():
                    yaw[name] += k_yaw * f(w)
        out[w] = {"turn_s": math.radians(angle_deg) / w, "heading": heading, "yaw_rate": yaw}
    return out


def print_landscape(window_s: float) -> None:
    rows = landscape([1.0, 2.0, 3.0, 3.6, 4.0, 5.0, 6.0, 8.0], window_s)
    print(f"Idealised 135° turns at a constant yaw rate: yaw-rate and heading terms summed over {window_s:g} s")
    print("| yaw rate (rad/s) | turn (s) | heading | yaw_rate saturating / clipped / paper | total saturating / clipped / paper |")
    print("|---|---|---|---|---|")
    for w, r in rows.items():
        y = r["yaw_rate"]
        print(f"| {w:g} | {r['turn_s']:.2f} | {r['heading']:.0f} | {y['saturating']:.0f} / {y['clipped']:.0f} / {y['paper']:.0f} | "
              f"{y['saturating'] + r['heading']:.0f} / {y['clipped'] + r['heading']:.0f} / {y['paper'] + r['heading']:.0f} |")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("checkpoints", nargs="*", type=Path)
    ap.add_argument("--speed", type=float, default=4.5)
    ap.add_argument("--repeats", type=int, default=32)
    ap.add_argument("--window", type=float, default=2.0, help="seconds after the command to sum the reward over")
    ap.add_argument("--labels", nargs="*", help="one name per checkpoint for the table (default: the path)")
    ap.add_argument("--out", type=Path, help="write every episode's numbers here (JSON)")
    ap.add_argument("--from-json", nargs="+", type=Path, metavar="FILE",
                    help="print the tables for rows an earlier --out wrote (several files are pooled), measuring nothing")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="change a setting of every checkpoint's config before measuring (repeatable), e.g. "
                         "task.rewards.objective.yaw_rate.params.form=clipped: what the same policies would earn")
    ap.add_argument("--landscape", action="store_true",
                    help="print only the idealised table (constant-rate 135° turns; no simulator) and exit")
    args = ap.parse_args(argv)
    if args.landscape:
        print_landscape(args.window)
        return
    if args.from_json:
        if args.checkpoints or args.set:
            raise SystemExit("--from-json measures nothing: leave out the checkpoints and --set")
        rows = []
        for f in args.from_json:
            if not f.is_file():
                raise SystemExit(f"--from-json {f}: no such file (write one with --out)")
            rows += json.loads(f.read_text())
        if args.labels and len(args.labels) != len(rows):
            raise SystemExit(f"--labels: {len(args.labels)} names for {len(rows)} checkpoints in --from-json")
        for label, row in zip(args.labels or [], rows):
            row["label"] = label
        report(rows, args)
        return
    if not args.checkpoints:
        raise SystemExit("name at least one checkpoint (a model_<k>.pt file or a run / zoo folder), or --landscape")
    if args.labels and len(args.labels) != len(args.checkpoints):
        raise SystemExit(f"--labels: {len(args.labels)} names for {len(args.checkpoints)} checkpoints")
    for p in args.checkpoints:
        if not p.exists():
            raise SystemExit(f"{p}: no such checkpoint file or folder")
    labels = args.labels or [str(p) for p in args.checkpoints]
    torch.manual_seed(0)
    rows = []
    for label, path in zip(labels, args.checkpoints):
        row = measure(path, args.speed, args.repeats, args.window, tuple(args.set))
        row["label"] = label
        rows.append(row)
        print(f"[{len(rows)}/{len(labels)}] {label}: {len(row['reward'])} turns measured", flush=True)
    report(rows, args)
    if args.out:
        args.out.write_text(json.dumps(rows, indent=1))
        print(f"wrote {args.out}")


def report(rows: list[dict], args) -> None:
    """Print the tables and correlations of :func:`main` for measured rows (fresh, or from --from-json)."""
    terms = [n for n in rows[0]["terms"] if all(n in r["terms"] for r in rows)]  # the terms every row has
    print(f"\n135° turns at {rows[0]['speed_mps']:g} m/s, reward summed over {args.window:g} s from the command "
          f"(mean over the episodes that did not fall){'; with ' + ', '.join(args.set) if args.set else ''}:")
    print("| checkpoint | falls | median push-out (m) | turn section (s) | its mean yaw rate (rad/s) | "
          "path turned at its end (°) | speed there (m/s) | reward | "
          + " | ".join(terms) + " | Spearman(reward, push-out) over its episodes |")
    print("|---|---|---|---|---|---|---|---|" + "---|" * len(terms) + "---|")
    for r in rows:
        cells = " | ".join(f"{np.mean(r['terms'][n]):.2f}" for n in terms)
        print(f"| {r['label']} | {r['falls']}/{r['episodes']} | {np.median(r['pushout_m']):.2f} | "
              f"{np.mean(r['turn_section_s']):.2f} | {np.nanmean(r['turn_yaw_rate']):.2f} | "
              f"{np.nanmean(r['path_turned_deg']):.0f} | {np.nanmean(r['speed_at_section_end_mps']):.2f} | "
              f"{np.mean(r['reward']):.2f} | {cells} | {spearman(r['reward'], r['pushout_m']):+.2f} |")
    print("\nFriction used (friction_use; mu = the checkpoint's sim.floor_friction; means over the episodes): "
          "a straight stop's deceleration that ends as far out, the time until the base's acceleration first "
          "reaches half of mu·g, and its mean up to the push-out's moment, each as a fraction of mu·g:")
    print("| checkpoint | median push-out (m) | straight-stop deceleration / mu·g | onset of mu·g/2 (s) | mean |a| / mu·g to the push-out |")
    print("|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['label']} | {np.median(r['pushout_m']):.2f} | {np.nanmean(r['decel_frac']):.2f} | "
              f"{np.nanmean(r['onset_s']):.2f} | {np.nanmean(r['mean_frac']):.2f} |")
    med_push = [float(np.median(r["pushout_m"])) for r in rows]
    med_reward = [float(np.median(r["reward"])) for r in rows]
    print(f"\nOver the {len(rows)} checkpoints: Spearman(median reward, median push-out) = "
          f"{spearman(med_reward, med_push):+.2f}")
    med_rate = [float(np.nanmean(r["turn_yaw_rate"])) for r in rows]
    rate = np.concatenate([r["turn_yaw_rate"] for r in rows])
    push = np.concatenate([r["pushout_m"] for r in rows])
    keep = np.isfinite(rate)
    line = (f"Turn yaw rate against push-out: Spearman {spearman(med_rate, med_push):+.2f} over the checkpoints, "
            f"{spearman(rate[keep], push[keep]):+.2f} over the episodes")
    if keep.sum() >= 3 and np.ptp(rate[keep]) > 0:
        line += f"; {np.polyfit(rate[keep], push[keep], 1)[0]:+.2f} m of push-out per rad/s (least squares)"
    print(line)
    turned = np.concatenate([r["path_turned_deg"] for r in rows])
    keep = np.isfinite(turned)
    print(f"Path turned by the turn section's end against push-out: Spearman "
          f"{spearman([float(np.nanmean(r['path_turned_deg'])) for r in rows], med_push):+.2f} over the checkpoints, "
          f"{spearman(turned[keep], push[keep]):+.2f} over the episodes")
    for key, what in (("mean_frac", "Mean |a| / mu·g to the push-out"), ("onset_s", "Onset of mu·g/2")):
        vals = np.concatenate([r[key] for r in rows])
        keep = np.isfinite(vals)
        print(f"{what} against push-out: Spearman {spearman([float(np.nanmean(r[key])) for r in rows], med_push):+.2f} "
              f"over the checkpoints, {spearman(vals[keep], push[keep]):+.2f} over the episodes")
    x = np.concatenate([r["pushout_m"] for r in rows])
    y = np.concatenate([r["reward"] for r in rows])
    if x.size >= 3 and np.ptp(x) > 0:
        slope = float(np.polyfit(x, y, 1)[0])
        print(f"Over all {x.size} episodes: reward per metre of push-out {slope:+.2f} (least squares; the "
              f"window's mean reward {y.mean():.1f}), so 0.5 m less push-out is worth {-0.5 * slope / y.mean():+.1%} of it")
        whole = np.concatenate([r["rollout_reward"] for r in rows])
        first = Path(rows[0]["checkpoint"])
        episode = f"; a training episode is {cfg_episode_s(first):g} s" if first.exists() else ""
        print(f"  and {-0.5 * slope / whole.mean():+.2%} of the reward of the whole {rows[0]['rollout_s']:.1f} s rollout "
              f"(mean {whole.mean():.0f}{episode})")
        per_term = {n: float(np.polyfit(x, np.concatenate([r["terms"][n] for r in rows]), 1)[0]) for n in terms}
        print("  by objective term (k·f summed over the window, per metre of push-out): "
              + ", ".join(f"{n} {v:+.2f}" for n, v in per_term.items()))


if __name__ == "__main__":
    main()
