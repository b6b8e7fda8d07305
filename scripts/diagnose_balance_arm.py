"""Does the arm take up the push? The angular momentum of the arm's motion after a push, walking.

    python scripts/diagnose_balance_arm.py FOLDER [...] [--labels a b ...] [--level-deg 30] [--band 50 100]
        [--after-s 1.0] [--hold-arm | --freeze-arm] [--pulse-s 0.5] [--out table.json] [--plot figure.png]
    python scripts/diagnose_balance_arm.py --from-json a.json [...] [--plot figure.png] [--pair A B ...]
        (earlier --out files; --pair compares two of them push by push, repeatable)

Session 22 found the walking WidowX robot surviving the pushes a little more often than the bare one, and
the same robot trained with its arm locked doing as well: the arm's mass helps, its motion does not. A
tail can help against a push only by taking up angular momentum that the feet's forces put into the
trunk as they stop the push (they act below the centre of mass, so stopping a sideways push rolls the
robot over them). This measures how much it takes up, in the evaluation's balance protocol
(tailwarp.eval.protocols.run_balance: walking at 1 m/s, one 0.1 s push at 2.5 s, the checkpoint's
config.yaml with the constraint rules off, mean actions, seed 0 as in ``mode=eval``), for the sideways
pushes (the grid's y-z plane) within ``--level-deg`` of the horizontal whose size lies in ``--band``
(N·s; the paper's training range by default): those the robots can ride out (walking, the vertical ones
are all but lost; scripts/balance_by_direction.py). ``--with-x-axis`` adds the grid's fore-aft pushes,
which put no roll into the robot.

Each control step's state is replayed through C MuJoCo (scripts/diagnose_turn_grip.py's GripProbe), from
the push until ``--after-s`` later or the fall. Per push, the peak change from the state just before it
of the angular momentum about the whole robot's centre of mass, roll component (about the trunk's
heading), N·m·s:

- ``arm_L``: the part the arm's joint motion carries (the robot's angular momentum less that of the same
  state with the arm's joint velocities set to 0; an arm carried rigidly by the trunk has none);
- ``body_L``: the rest, the trunk and legs (and a locked or held arm, which moves with the trunk);
- ``push_L``: the push's own angular impulse about the centre of mass (it acts at the trunk's centre
  of mass, which lies off the robot's, most for the arm robot);
- ``roll_deg``: the trunk's peak |roll| in that time;
- ``arm_share``: the arm's signed share of the whole robot's roll momentum change, ΔL_arm / ΔL_total, at
  the step where |ΔL_total| peaks: positive where the arm carries part of what the feet and the push put
  into the robot, as a tail does (the trunk then takes up less), negative where it adds to the trunk's;
- ``arm_com_cm``: how far the arm's joint motion moves the whole robot's centre of mass sideways, along
  the push, in the trunk's frame (cm, the mean over the window of its change from just before the push):
  negative where the arm swings its weight against the push, back over the feet the push rolls the robot
  away from (a restoring moment of gravity, not momentum), positive where it swings with the push. The
  trunk's own roll and the legs do not count; a held, frozen or locked arm's is small, not 0 (its servos
  give under the load: walking, −0.12 to −0.17 cm against −0.28 to −0.43 moving, session 24).

``--pulse-s`` delivers the same impulses over a longer pulse (``task.events.impulse.duration_s``; the
policies trained on 0.1 s; the push's own moment is taken with the lever at the pulse's start).
``--hold-arm`` holds the arm at its nominal pose (``eval.hold_arm``: its actions set to 0, the legs the
policy's). ``--freeze-arm`` keeps the arm's actions, from each world's push on, at those the policy chose
just before it (``eval.freeze_arm``): the arm stops answering the push and its servos hold it where it
was, a pose of the policy's own gait, nearer its training than the nominal pose (the legs still the
policy's; the arm's observed joint velocities then differ from training, so this too is a what-if).
The robot's start-state noise is drawn for these worlds only, so a push's outcome can differ from the
same push in ``mode=eval``'s full grid.

``--pair A B`` compares the survival of two labelled policies over the same pushes (the same seed, so the
same start noise): the pushes only A survived, those only B did, and McNemar's exact two-sided p (a
binomial test on those two counts). That p is for one draw of start noise: a push's outcome can change
with the draw (session 24: the WidowX against its locked arm over the 80 sideways pushes was 42 / 43
with the noise of these 81 worlds, 47 / 38 with that of ``mode=eval``'s 337), so ``--seeds 0 1 2``
repeats every push under each env seed and pools them (80 × 3 pairs, each matched within its seed).

A locked arm (``robot.arm_locked``) is held at its pose by its servos, not welded: under the push's load
it gives a little, so its arm_L is small, not zero.

One more world walks without a push (J = 0, the same start): its ``arm_L`` and ``body_L`` over the same
window are the gait's own roll swing, the floor under the pushes' figures (``no push`` in the table).

Printed per checkpoint: the pushes, how many were survived, and the medians of these over all pushes,
over the survived and over the lost ones (a push whose robot fell before it counts as lost, unmeasured;
medians, because a push whose total barely changes gives a wild share); ``arm/body`` is the median of
arm_L / body_L. A tail that mattered would carry a sizeable share of the body's roll momentum, and more
in the pushes survived.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from diagnose_turn_grip import GripProbe, _body_L, heading_axes, roll_pitch_deg  # noqa: E402

from tailwarp.config import robot_label  # noqa: E402
from tailwarp.env import make_env  # noqa: E402
from tailwarp.eval.metrics import paired_survival, push_elevation_deg  # noqa: E402
from tailwarp.eval.policy import arm_action_columns, arm_frozen_from, arm_held, build_actor, policy_fn  # noqa: E402
from tailwarp.eval.protocols import BalanceSettings, folder_eval_config, impulse_steps, run_balance  # noqa: E402
from tailwarp.runs import load_policy_checkpoint  # noqa: E402

KEYS = ("arm_L", "body_L", "push_L", "roll_deg", "arm_share", "arm_com_cm")


class PickedPushes(BalanceSettings):
    """The balance protocol's settings over a chosen set of grid points (``[P, 3]`` N·s, heading frame).
    (Not a dataclass of its own: the tests load this script without registering it as a module.)"""

    def __init__(self, points, **settings):
        super().__init__(**settings)
        self.points = np.array(points, dtype=float).reshape(-1, 3)

    def impulses(self) -> np.ndarray:
        return self.points.copy()


def level_pushes(level_deg: float, band: tuple[float, float], s: BalanceSettings | None = None,
                 x_axis: bool = False) -> np.ndarray:
    """The evaluation grid's points (``[P, 3]``) within ``level_deg`` of the horizontal, |J| in ``band``:
    the sideways ones (the y-z plane), and with ``x_axis`` the fore-aft ones too."""
    J = (s or BalanceSettings()).impulses()
    size = np.linalg.norm(J, axis=1)
    keep = (size >= band[0] - 1e-9) & (size <= band[1] + 1e-9) & (np.abs(push_elevation_deg(J)) <= level_deg + 1e-9)
    if not x_axis:
        keep &= J[:, 0] == 0.0
    return J[keep]


def push_response(states: list[dict], impulse_w: np.ndarray, lever_w: np.ndarray) -> dict:
    """KEYS of one push from ``states`` (GripProbe states, the one just before the push first): the roll
    component is taken about the trunk's heading in that first state. ``impulse_w`` the push (N·s, world
    frame), ``lever_w`` the trunk's centre of mass less the robot's at the push (m, world)."""
    x, _ = heading_axes(states[0]["R"])
    first = states[0]
    arm0 = first["L_arm"] if np.isfinite(first["L_arm"]).all() else None
    arm, body, total, roll = [], [], [], []
    side = float(np.dot(impulse_w, heading_axes(first["R"])[1]))  # the push's sideways part, heading frame
    com = np.array([s.get("arm_y", math.nan) for s in states], dtype=float)
    com_cm = float(np.mean(com - com[0]) * math.copysign(100.0, side)) if abs(side) > 1e-9 else math.nan
    for s in states:
        body.append(float((_body_L(s) - _body_L(first)) @ x))
        total.append(float((s["L_total"] - first["L_total"]) @ x))
        arm.append(float((s["L_arm"] - arm0) @ x) if arm0 is not None else math.nan)
        roll.append(abs(roll_pitch_deg(s["R"])[0]))
    peak = int(np.argmax(np.abs(total)))
    share = arm[peak] / total[peak] if arm0 is not None and abs(total[peak]) > 1e-9 else math.nan
    return {"arm_L": float(np.max(np.abs(arm))) if arm0 is not None else math.nan, "body_L": float(np.max(np.abs(body))),
            "push_L": abs(float(np.cross(lever_w, impulse_w) @ x)), "roll_deg": max(roll), "arm_share": share,
            "arm_com_cm": com_cm}


def arm_com_lateral(probe: GripProbe) -> float:
    """In ``probe.d``'s current state (after ``probe.state``): the offset (m) along the trunk's y axis,
    in the trunk's frame, of the whole robot's centre of mass from the trunk's that the arm's moving links
    (the subtree of its first joint) put there; NaN without an arm. Its change is the arm's sideways shift
    of the robot's weight."""
    if not probe.arm_dofs.size:
        return math.nan
    m, d = probe.m, probe.d
    moving = int(m.dof_bodyid[probe.arm_dofs[0]])
    offset = d.xmat[probe.root].reshape(3, 3).T @ (d.subtree_com[moving] - d.xipos[probe.root])
    return float(m.body_subtreemass[moving] / probe.mass * offset[1])


def measure(path: Path, points: np.ndarray, after_s: float, hold_arm: bool = False, pulse_s: float | None = None,
            seed: int = 0, freeze_arm: bool = False) -> dict:
    """Per-push KEYS of the checkpoint or folder ``path`` over the grid ``points``, which were survived, and
    ``no_push``: arm_L, body_L and survived of one more world that walks without a push (its arm held or
    frozen alike, from the same step: a control for the what-ifs). ``hold_arm``: the arm's actions set
    to 0; ``freeze_arm``: kept from the push on (tailwarp.eval.policy.arm_frozen_from); ``pulse_s``: the
    push's pulse length, default the task's; ``seed``: the env's."""
    cfg = folder_eval_config(path if path.is_dir() else path.parent)
    if pulse_s is not None:
        cfg.task.events.impulse.duration_s = float(pulse_s)
    points = np.vstack([np.asarray(points, dtype=float).reshape(-1, 3), np.zeros((1, 3))])  # the last: no push
    np.random.seed(seed)
    env = make_env(cfg, num_envs=len(points), seed=seed)
    try:
        actor, _ = build_actor(load_policy_checkpoint(path), cfg, env.get_observations().to("cpu"))
        act = policy_fn(actor.to(env.device))
        s = PickedPushes(points)
        at = impulse_steps(env, s, len(points))
        if hold_arm and freeze_arm:
            raise ValueError("hold_arm and freeze_arm: choose one")
        if hold_arm:
            act = arm_held(act, arm_action_columns(env))
        if freeze_arm:
            act = arm_frozen_from(act, arm_action_columns(env), at)
        sim, recorded = env.sim, []

        def policy(obs):
            recorded.append((sim.qpos.cpu().numpy().copy(), sim.qvel.cpu().numpy().copy(),
                             sim.ctrl.cpu().numpy().copy()))  # the state the action is chosen in, t = k·dt
            return act(obs)

        result, _ = run_balance(env, policy, s)
        probe = GripProbe(env.robot)
        rows = []
        for i, p in enumerate(result):
            last = int(at[i]) + int(round(after_s / env.dt))
            if p.fell_at_s is not None:
                last = min(last, int(round(p.fell_at_s / env.dt)) - 1)
            states = []
            for k in range(int(at[i]), min(last, len(recorded) - 1) + 1):
                states.append({**probe.state(*(r[i] for r in recorded[k])), "arm_y": arm_com_lateral(probe)})
            if not states:  # it fell before the push: nothing to measure, and not survived
                rows.append({**{k: math.nan for k in KEYS}, "survived": bool(p.survived)})
                continue
            d = probe.d  # the push's lever: trunk centre of mass less the robot's, in the state before it
            probe.state(*(r[i] for r in recorded[int(at[i])]))
            lever = d.xipos[probe.root] - d.subtree_com[probe.root]
            x, y = heading_axes(states[0]["R"])
            impulse_w = p.impulse_Ns[0] * x + p.impulse_Ns[1] * y + np.array([0.0, 0.0, p.impulse_Ns[2]])
            rows.append({**push_response(states, impulse_w, lever), "survived": bool(p.survived)})
        quiet, rows = rows[-1], rows[:-1]
        return {"checkpoint": str(path), "robot": robot_label(cfg), "hold_arm": hold_arm, "freeze_arm": freeze_arm, "seed": seed,
                "pulse_s": float(cfg.task.events.impulse.duration_s), "pushes": len(rows),
                "no_push": {**{k: quiet[k] for k in ("arm_L", "body_L")}, "survived": quiet["survived"]},
                **{k: [r[k] for r in rows] for k in KEYS + ("survived",)}}
    finally:
        env.close()


def pooled(results: list[dict]) -> dict:
    """One policy's ``measure`` results under several env seeds as one: the pushes of every seed in turn
    (so two policies pooled over the same seeds pair up push by push), ``seed`` the list, ``no_push`` the
    mean of arm_L and body_L over the seeds and whether it walked on in all of them."""
    if len(results) == 1:
        return results[0]
    first = results[0]
    quiet = [r["no_push"] for r in results]
    return {**first, "seed": [r["seed"] for r in results], "pushes": sum(r["pushes"] for r in results),
            "no_push": {"arm_L": float(np.mean([q["arm_L"] for q in quiet])), "body_L": float(np.mean([q["body_L"] for q in quiet])),
                        "survived": all(q.get("survived", True) for q in quiet)},
            **{k: [v for r in results for v in r[k]] for k in KEYS + ("survived",)}}


def _to_json(result: dict) -> dict:
    """``result`` with NaN as null (standard JSON) and the measures rounded to 0.1 mN·m·s / 0.1 mdeg."""
    out = {k: [None if v != v else round(v, 4) for v in result[k]] if k in KEYS else result[k] for k in result}
    if "no_push" in result:
        out["no_push"] = {k: v if isinstance(v, bool) else None if v != v else round(v, 4)
                          for k, v in result["no_push"].items()}
    return out


def _from_json(result: dict) -> dict:
    out = {k: [math.nan if v is None else v for v in result[k]] if k in KEYS else result[k] for k in result}
    if "no_push" in result:
        out["no_push"] = {k: math.nan if v is None else v for k, v in result["no_push"].items()}
    return out


def _median(values) -> float:
    v = [x for x in values if x is not None and math.isfinite(x)]
    return float(np.median(v)) if v else math.nan


def table(results: list[dict], labels: list[str]) -> str:
    """Markdown: per checkpoint, survived pushes and the medians (all / survived / lost) of KEYS (results
    written before arm_com_cm existed show it as nan)."""
    head = ("| policy | robot | pushes | survived | arm_L all / survived / lost | body_L all / survived / lost "
            "| arm/body | arm_share all / survived / lost | arm_com_cm all / survived / lost | push_L "
            "| roll_deg survived / lost | no push: arm_L / body_L (fell: it did not walk on) |")
    rows = [head, "|" + "---|" * 12]
    for label, r in zip(labels, results):
        ok = np.array(r["survived"], dtype=bool)

        def three(key):
            v = np.array(r.get(key, [math.nan] * r["pushes"]), dtype=float)  # arm_com_cm: since session 24
            return " / ".join(f"{_median(part):.2f}" for part in (v, v[ok], v[~ok]))

        share = _median([a / b for a, b in zip(r["arm_L"], r["body_L"]) if b > 0])
        rv = np.array(r["roll_deg"], dtype=float)
        quiet = r.get("no_push") or {}
        robot = r["robot"] + ", arm held" * bool(r.get("hold_arm")) + ", arm frozen at the push" * bool(r.get("freeze_arm")) + (
            f", {r['pulse_s']:g} s pulse" if r.get("pulse_s") not in (None, 0.1) else "")
        rows.append(f"| {label} | {robot} | {r['pushes']} | {int(ok.sum())} ({ok.mean():.0%}) | {three('arm_L')} "
                    f"| {three('body_L')} | {share:.2f} | {three('arm_share')} | {three('arm_com_cm')} | {_median(r['push_L']):.2f} | {_median(rv[ok]):.0f} / {_median(rv[~ok]):.0f} "
                    f"| {quiet.get('arm_L', math.nan):.2f} / {quiet.get('body_L', math.nan):.2f}{' (fell)' * (quiet.get('survived') is False)} |")
    return "\n".join(rows)


def paired(a: dict, b: dict) -> tuple[int, int, float]:
    """(pushes only ``a`` survived, pushes only ``b`` did, McNemar's exact two-sided p) of two results
    over the same pushes (tailwarp.eval.metrics.paired_survival)."""
    if a["pushes"] != b["pushes"]:
        raise ValueError(f"--pair: {a['pushes']} against {b['pushes']} pushes; compare results over the same grid")
    return paired_survival(a["survived"], b["survived"])


def plot(results: list[dict], labels: list[str], path: Path) -> None:
    """Left: the pushes each policy survived. Middle: each policy's median peak roll momentum change,
    trunk and legs against the arm's joint motion, over the pushes survived and lost. Right: the arm's
    signed share at the peak, per push, for the policies with an arm (survived blue, lost red)."""
    from tailwarp.eval.figures import save_figure  # sets the Agg backend  # noqa: I001

    import matplotlib.pyplot as plt

    fig, (sx, ax, bx) = plt.subplots(1, 3, figsize=(18, 4.8), gridspec_kw={"width_ratios": [0.8, 1, 1]})
    x = np.arange(len(results))
    survived = [int(np.sum(r["survived"])) for r in results]
    sx.bar(x, survived, 0.6, color="C2", edgecolor="k", linewidth=0.5)
    for i, (k, r) in enumerate(zip(survived, results)):
        sx.text(i, k, f"{k}/{r['pushes']}", ha="center", va="bottom", fontsize=8)
    sx.set_ylim(0, max(r["pushes"] for r in results) * 1.12)
    sx.set_xticks(x, labels, rotation=20, ha="right")
    sx.set_ylabel("pushes survived")
    sx.grid(alpha=0.3, axis="y")
    for j, (part, key) in enumerate((("trunk and legs", "body_L"), ("arm's joint motion", "arm_L"))):
        for k, (which, hatch) in enumerate((("survived", ""), ("lost", "//"))):
            vals = []
            for r in results:
                v, ok = np.array(r[key], dtype=float), np.array(r["survived"], dtype=bool)
                vals.append(_median(v[ok] if which == "survived" else v[~ok]))
            ax.bar(x + (2 * j + k - 1.5) * 0.2, np.nan_to_num(vals), 0.2, color=f"C{j}", hatch=hatch,
                   edgecolor="k", linewidth=0.5, label=f"{part}, {which}")
    ax.set_xticks(x, labels, rotation=20, ha="right")
    ax.set_ylabel("median peak roll momentum change (N·m·s)")
    ax.set_ylim(0, ax.get_ylim()[1] * 1.3)  # room for the legend above the bars
    ax.legend(fontsize=8, ncol=2, loc="upper center")
    ax.grid(alpha=0.3, axis="y")
    arm = [(lab, r) for lab, r in zip(labels, results) if np.isfinite(np.array(r["arm_share"], dtype=float)).any()]
    for i, (lab, r) in enumerate(arm):
        v, ok = np.array(r["arm_share"], dtype=float), np.array(r["survived"], dtype=bool)
        jitter = np.random.default_rng(i).uniform(-0.15, 0.15, v.size)
        bx.scatter(i + jitter[ok], v[ok], s=9, color="C0", label="survived" if i == 0 else None)
        bx.scatter(i + jitter[~ok], v[~ok], s=9, color="C3", label="lost" if i == 0 else None)
        bx.plot([i - 0.25, i + 0.25], [_median(v)] * 2, color="k")
    bx.axhline(0.0, color="k", linewidth=0.5)
    bx.set_ylim(-1.0, 1.0)
    bx.set_xticks(range(len(arm)), [lab for lab, _ in arm], rotation=20, ha="right")
    bx.set_ylabel("arm's share of the roll momentum change\n(at the peak of the whole robot's)")
    bx.legend(fontsize=8)
    bx.grid(alpha=0.3, axis="y")
    fig.suptitle("Level pushes of 50-100 N·s (scripts/diagnose_balance_arm.py); black line: median")
    print(f"wrote {save_figure(fig, path)}")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("checkpoints", nargs="*", type=Path, help="run or zoo folders, or checkpoint files")
    ap.add_argument("--from-json", nargs="+", type=Path, help="print the table of earlier --out files instead")
    ap.add_argument("--labels", nargs="+", help="one per checkpoint (default: the folder names)")
    ap.add_argument("--level-deg", type=float, default=30.0, help="pushes within this of the horizontal (default 30)")
    ap.add_argument("--band", type=float, nargs=2, default=(50.0, 100.0), metavar=("LO", "HI"),
                    help="push sizes in N·s (default 50 100, the paper's training range)")
    ap.add_argument("--after-s", type=float, default=1.0, help="seconds after the push to follow (default 1.0)")
    hold = ap.add_mutually_exclusive_group()
    hold.add_argument("--hold-arm", action="store_true", help="hold the arm at its nominal pose (eval.hold_arm)")
    hold.add_argument("--freeze-arm", action="store_true",
                      help="from each push on, keep the arm's actions at those chosen just before it")
    ap.add_argument("--with-x-axis", action="store_true", help="add the grid's fore-aft pushes (no roll of their own)")
    ap.add_argument("--pulse-s", type=float, help="the push's pulse length in s (default: the policy's task, 0.1)")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0],
                    help="env seeds (start-state noise) to repeat every push under, pooled (default 0, mode=eval's)")
    ap.add_argument("--out", type=Path, help="write the per-push measures here (JSON)")
    ap.add_argument("--plot", type=Path, help="draw the momenta and the arm's share here (PNG)")
    ap.add_argument("--pair", nargs=2, action="append", metavar=("A", "B"), default=[],
                    help="with --from-json: compare two labels' survival push by push (repeatable)")
    args = ap.parse_args(argv)
    if args.from_json:
        labels, results = [], []
        for f in args.from_json:
            if not f.is_file():
                ap.error(f"--from-json: no such file: {f}")
            d = json.loads(f.read_text())
            labels += d["labels"]
            results += [_from_json(r) for r in d["results"]]
        print(table(results, labels))
        by_label = dict(zip(labels, results))
        for a, b in args.pair:
            missing = [x for x in (a, b) if x not in by_label]
            if missing:
                ap.error(f"--pair: no result labelled {', '.join(missing)} (labels: {', '.join(labels)})")
            only_a, only_b, pv = paired(by_label[a], by_label[b])
            shown = f"{pv:.3f}" if pv >= 0.001 else f"{pv:.1e}"
            print(f"{a} {sum(by_label[a]['survived'])} against {b} {sum(by_label[b]['survived'])} of "
                  f"{by_label[a]['pushes']}: only {a} {only_a}, only {b} {only_b}, McNemar exact p = {shown}")
        if args.plot:
            plot(results, labels, args.plot)
        return
    if not args.checkpoints:
        ap.error("give checkpoints or folders to measure, or --from-json")
    if args.pulse_s is not None and not args.pulse_s > 0:
        ap.error(f"--pulse-s must be > 0, got {args.pulse_s}")
    labels = args.labels or [p.name if p.is_dir() else f"{p.parent.name}/{p.name}" for p in args.checkpoints]
    if len(labels) != len(args.checkpoints):
        ap.error(f"--labels: {len(labels)} labels for {len(args.checkpoints)} checkpoints")
    missing = [str(p) for p in args.checkpoints if not p.exists()]
    if missing:
        ap.error(f"no such checkpoint or folder: {', '.join(missing)}")
    points = level_pushes(args.level_deg, tuple(args.band), x_axis=args.with_x_axis)
    if not len(points):
        ap.error(f"no grid point within {args.level_deg}° of the horizontal with |J| in {args.band}")
    held = (", the arm held at its nominal pose" if args.hold_arm else "") + (
        ", the arm frozen from the push on" if args.freeze_arm else "") + (
        f", pulses of {args.pulse_s:g} s" if args.pulse_s is not None else "")
    print(f"[balance-arm] {len(points)} {'' if args.with_x_axis else 'sideways '}pushes within {args.level_deg:g}° of the horizontal, "
          f"{args.band[0]:g}-{args.band[1]:g} N·s; following {args.after_s:g} s after each{held}; env seeds "
          f"{', '.join(map(str, args.seeds))}", flush=True)
    results = []
    for label, path in zip(labels, args.checkpoints):
        print(f"[balance-arm] {label}: {path}", flush=True)
        results.append(pooled([measure(path, points, args.after_s, args.hold_arm, args.pulse_s, seed=seed,
                                       freeze_arm=args.freeze_arm) for seed in args.seeds]))
    print(table(results, labels))
    if args.plot:
        plot(results, labels, args.plot)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps({"labels": labels, "level_deg": args.level_deg, "band": list(args.band),
                                        "after_s": args.after_s, "hold_arm": args.hold_arm,
                                        "freeze_arm": args.freeze_arm, "x_axis": args.with_x_axis,
                                        "results": [_to_json(r) for r in results]}, separators=(",", ":")))
        print(f"[balance-arm] wrote {args.out}")


if __name__ == "__main__":
    main()
