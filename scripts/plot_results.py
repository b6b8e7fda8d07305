"""One figure of the shipped results beside the paper's, from the metrics.json files in runs/zoo/compare/.

    python scripts/plot_results.py [--compare runs/zoo/compare] [--out docs/figures/results-vs-paper.png]

Bar panels, one bar per robot, ours beside the paper's where the paper gives a number:
- aerial: max rotation toward upright in 0–0.5 s (`compare/aerial`), and landings;
- balance, standing: survival over the impulse grid with mean and with sampled actions (`compare/balance`,
  `compare/balance_sample`: the `balance-<robot>-standing` policies, which stand still; no paper bar, the paper's
  robots walk);
- balance, walking: survival of the policies that walk through the pushes (`compare/balance_walking`, the default
  `balance-<robot>` ones since session 22) in one draw of start noise, their mean over three draws, that mean under
  the trunk-only fall rule (`compare/balance_walking_trunk_fall{,_seed1,_seed2}`: a thigh, shank or arm on the floor
  does not end a push; the paper gives no fall rule) and with the same impulses as 0.5 s pulses
  (`compare/balance_walking_pulse_0.5s{,_seed1,_seed2}`; the paper gives no pulse length, we train at 0.1 s), beside
  the paper's;
- turn: the median push-out with each turn's command time drawn over the gait (`compare/turn_64_spread`,
  64 turns per speed, `eval.turn.command_spread_s` 0.4: at a fixed time all of a policy's turns start
  at one phase of its gait, and the phase alone moves the push-out by up to 0.5 m at 4.5 m/s, session
  20), with the paper's at 4.5 m/s; falls in the 8 episodes of a 135° turn per commanded speed (`compare/turn_repeats`), and the
  push-out of every episode without a fall against the speed it ran before the command (a scatter),
  under the friction bound on any body's push-out, v²/(2·mu·g) (tailwarp.eval.metrics.
  pushout_friction_brackets, mu the floor's friction of conf/sim/default.yaml; scripts/pushout_bound.py).
The paper's numbers are tailwarp.eval.results.PAPER. A panel whose folder is missing is left out.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from omegaconf import OmegaConf

from tailwarp.eval.metrics import pushout_friction_brackets
from tailwarp.eval.results import PAPER

ROBOTS = ("none", "widowx", "widowx-locked", "viperx")  # widowx-locked: the arm robot trained with its arm locked (no paper figure)
SEEDS = ("", "_seed1", "_seed2")  # the suffixes of a comparison's three draws of start noise (eval seeds 0, 1, 2)
SIM_CONF = Path(__file__).resolve().parents[1] / "conf" / "sim" / "default.yaml"


def floor_friction() -> float:
    """The floor's friction every shipped policy was trained and evaluated with (conf/sim/default.yaml)."""
    return float(OmegaConf.load(SIM_CONF).floor_friction)


def load(compare: Path, name: str) -> dict[str, dict]:
    """``{robot: metrics}`` of one comparison folder (``compare/<name>/<robot>/metrics.json``)."""
    out = {}
    for robot in ROBOTS:
        p = compare / name / robot / "metrics.json"
        if p.is_file():
            out[robot] = json.loads(p.read_text())
    return out


def _paper(robot: str, series: str, figures: dict, scale: float = 1.0) -> list[tuple]:
    """The paper's bar for ``robot``, or none where the paper has no figure for it (widowx-locked)."""
    return [(robot, series, scale * figures[robot])] if robot in figures else []


def _per_speed(robot: str, metrics: dict, key: str) -> list[tuple]:
    """One bar per commanded speed of a turn evaluation with repeats: ``metrics["repeats"][speed][key]``."""
    return [(robot, f"{speed} m/s", rep[key]) for speed, rep in metrics.get("repeats", {}).items()]


def panels(compare: Path) -> list[dict]:
    """What each panel draws: a title, a y label, and bars ``(group, series, value)``."""
    out = []
    aerial = load(compare, "aerial")
    if aerial:
        bars = []
        for r, m in aerial.items():
            bars += [(r, "ours", m["max_rotation_deg_0_5s"])] + _paper(r, "paper", PAPER["aerial"]["max_rotation_deg_0_5s"])
        out.append({"title": "aerial: rotation toward upright in 0–0.5 s", "ylabel": "degrees", "bars": bars})
        bars = []
        for r, m in aerial.items():
            bars += [(r, "ours", 12 * m["success_rate"])] + _paper(r, "paper", PAPER["aerial"]["success_rate"], 12)
        out.append({"title": "aerial: landings on the feet (of 12 drops)", "ylabel": "drops", "bars": bars})
    mean, sample = load(compare, "balance"), load(compare, "balance_sample")
    if mean or sample:  # the standing policies (balance-<robot>-standing): the paper's protocol walks, so no paper bar
        bars = []
        for r in [r for r in ROBOTS if r in mean or r in sample]:
            if r in mean:
                bars.append((r, "mean actions", 100 * mean[r]["survival_rate"]))
            if r in sample:
                bars.append((r, "sampled actions", 100 * sample[r]["survival_rate"]))
        out.append({"title": "balance, standing policies: survival, impulse grid", "ylabel": "%", "bars": bars})
    walking = load(compare, "balance_walking")
    # the walking grid under more draws of start noise (eval seed 1, 2; session 29): their mean beside seed 0's bar;
    # that mean under the trunk-only fall rule (session 38) and with the same impulses as 0.5 s pulses (session 31)
    means = {"0.1 s, 3 draws": [load(compare, f"balance_walking{s}") for s in SEEDS],
             "0.1 s, trunk-only fall, 3 draws": [load(compare, f"balance_walking_trunk_fall{s}") for s in SEEDS],
             "0.5 s, 3 draws": [load(compare, f"balance_walking_pulse_0.5s{s}") for s in SEEDS]}
    if walking:
        bars = []
        for r in [r for r in ROBOTS if r in walking]:
            bars.append((r, "0.1 s pulses (trained), 1 draw", 100 * walking[r]["survival_rate"]))
            for series, draws in means.items():
                if all(r in d for d in draws):
                    bars.append((r, series, 100 * sum(d[r]["survival_rate"] for d in draws) / 3))
            bars += _paper(r, "paper", PAPER["balance"]["survival_rate"], 100)
        out.append({"title": "balance, walking policies: survival, impulse grid", "ylabel": "%", "bars": bars})
    spread = load(compare, "turn_64_spread")
    if spread:
        bars = []
        for r, m in spread.items():
            bars += _per_speed(r, m, "pushout_max_m_median_completed") + _paper(r, "paper, 4.5 m/s", PAPER["turn"]["pushout_max_m_4.5"])
        out.append({"title": "turn 135°, command over the gait: median push-out", "ylabel": "push-out (m)", "bars": bars})
    turn = load(compare, "turn_repeats")
    if turn:
        bars = [b for r, m in turn.items() for b in _per_speed(r, m, "fell")]
        out.append({"title": "turn 135° (stage 2): falls in 8 episodes", "ylabel": "falls", "bars": bars})
        # The policies do not run the commanded speed, and push-out grows with the speed run: compare
        # push-out at the speed each episode actually ran (metrics' *_each lists; older ones lack them).
        points = []
        for r, m in turn.items():
            for rep in m.get("repeats", {}).values():
                each = zip(rep.get("speed_at_cmd_mps_each", []), rep.get("pushout_max_m_each", []), rep.get("fell_each", []))
                points += [(r, v, d) for v, d, fell in each if not fell and v is not None and d is not None]
        if points:
            out.append({"title": "turn 135°, command at 3.0 s: push-out vs speed run (no fall)",
                        "ylabel": "push-out (m)", "xlabel": "speed in the 0.5 s before the command (m/s)",
                        "points": points, "paper": PAPER["turn"]["pushout_max_m_4.5"], "mu": floor_friction()})
    return out


def _scatter(ax, p) -> None:
    """Push-out against the speed run; the paper's two points at 4.5 m/s as open markers; the friction bound."""
    for k, r in enumerate(dict.fromkeys(g for g, _, _ in p["points"])):
        xs, ys = zip(*[(v, d) for g, v, d in p["points"] if g == r])
        ax.scatter(xs, ys, s=18, color=f"C{k}", label=f"ours, {r}")
        if r in p["paper"]:
            ax.scatter([4.5], [p["paper"][r]], s=60, facecolors="none", edgecolors=f"C{k}", label=f"paper, {r}")
    # no body, arm or not, is pushed out less than a point mass braking at mu·g (within 0.02 m at 135°)
    lo, hi = min(v for _, v, _ in p["points"]), max([v for _, v, _ in p["points"]] + [4.5])
    vs = [lo + (hi - lo) * i / 50 for i in range(51)]
    ax.plot(vs, [pushout_friction_brackets(v, p["mu"])[1] for v in vs], "k--", lw=1,
            label=f"friction bound, mu = {p['mu']:g}")
    ax.set_xlabel(p["xlabel"])
    ax.legend(fontsize=7, loc="upper left")


def plot(compare: Path, out: Path) -> list[dict]:
    import matplotlib.pyplot as plt
    import numpy as np

    from tailwarp.eval.figures import save_figure  # sets the Agg backend

    ps = panels(compare)
    if not ps:
        raise FileNotFoundError(f"{compare}: none of aerial, balance, turn_repeats has metrics.json files")
    cols = min(4, len(ps))
    rows = (len(ps) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.6 * cols, 3.8 * rows), squeeze=False)
    for ax in list(axes.flat)[len(ps):]:
        ax.axis("off")
    for ax, p in zip(axes.flat, ps):
        ax.set_title(p["title"], fontsize=10)
        ax.set_ylabel(p["ylabel"])
        ax.grid(axis="y", alpha=0.3)
        if "points" in p:
            _scatter(ax, p)
            continue
        groups = list(dict.fromkeys(g for g, _, _ in p["bars"]))
        series = list(dict.fromkeys(s for _, s, _ in p["bars"]))
        width = 0.8 / len(series)
        for k, s in enumerate(series):
            vals = {g: v for g, ss, v in p["bars"] if ss == s}
            x = np.arange(len(groups)) + (k - (len(series) - 1) / 2) * width
            paper = s.startswith("paper")
            heights = [vals.get(g, np.nan) for g in groups]
            ax.bar(x, heights, width, label=s, hatch="//" if paper else None,
                   color="lightgray" if paper else None, edgecolor="black", linewidth=0.5)
            for xi, v in zip(x, heights):  # a bar of height 0 is invisible: say it is 0, not missing
                if v == 0:
                    ax.text(xi, 0, "0", ha="center", va="bottom", fontsize=7)
        top = np.nanmax([v for _, _, v in p["bars"]] + [1.0])
        ax.set_ylim(0, (1.18 + 0.11 * ((len(series) + 1) // 2)) * top)  # room for the legend's rows above the bars
        ax.set_xticks(np.arange(len(groups)), groups)
        ax.legend(fontsize=7, loc="upper left", ncol=2)
    save_figure(fig, out)
    return ps


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--compare", type=Path, default=Path("runs/zoo/compare"))
    ap.add_argument("--out", type=Path, default=Path("docs/figures/results-vs-paper.png"))
    args = ap.parse_args()
    ps = plot(args.compare, args.out)
    print(f"wrote {args.out}: {', '.join(p['title'] for p in ps)}")


if __name__ == "__main__":
    main()
