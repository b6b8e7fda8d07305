"""Files of an evaluation: ``metrics.json``, CSV trajectories and ``results.md`` (ours beside the paper's).

The keys and columns are fixed and documented in ``docs/evaluation.md``. Non-finite numbers
(a metric that could not be computed) are written as JSON ``null`` and as empty CSV cells.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np

from . import metrics as M
from .records import EvalRecord

# The paper's numbers (Result section). Robots: "none" = Mini Cheetah alone; "with arm" figures are
# for WidowX in the turn and balance experiments (the arm used there) and per arm for aerial.
PAPER = {
    "turn": {"pushout_max_m_4.5": {"none": 1.74, "widowx": 1.2, "viperx": 1.2}},
    "aerial": {
        "max_rotation_deg_0_5s": {"none": 15.0, "widowx": 50.0, "viperx": 65.0},
        "success_rate": {"none": 0.0, "widowx": 0.0, "viperx": 1.0},
    },
    "balance": {"survival_rate": {"none": 0.715, "widowx": 0.815, "viperx": 0.815}},
}

TURN_CSV_COLUMNS = ("t", "x", "y", "yaw", "ideal_x", "ideal_y")


def speed_key(speed: float) -> str:
    """``3.0 -> "3.0"``, ``4.25 -> "4.25"``: the key of a speed in ``metrics.json`` and file names."""
    s = f"{float(speed):.2f}".rstrip("0")
    return s + "0" if s.endswith(".") else s


def _clean(x):
    """JSON-safe copy: numpy scalars to Python, non-finite floats to ``None``."""
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if isinstance(x, np.ndarray):
        return _clean(x.tolist())
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(float(x)) else None
    return x


def _nanmax(values) -> float:
    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    return float(v.max()) if v.size else math.nan


def _nanmedian(values) -> float:
    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    return float(np.median(v)) if v.size else math.nan


def turn_repeats_summary(traces) -> dict:
    """Per speed over its `eval.turn.repeats` episodes: `episodes`, `fell` (any physical failure),
    `fell_before_command`, `completed` (no fall until the end of the recording), the medians of
    `pushout_max_m` / `t90_s` over the completed episodes, the median speed in the 0.5 s before the
    command over those that reached it, and every episode's push-out, speed at the command and fall."""
    out = {}
    for v in sorted({tr.speed_mps for tr in traces}):
        runs = [(tr, tr.metrics()) for tr in traces if tr.speed_mps == v]
        done = [m for tr, m in runs if tr.fell_at_s is None]
        out[speed_key(v)] = {
            "episodes": len(runs),
            "fell": sum(tr.fell_at_s is not None for tr, _ in runs),
            "fell_before_command": sum(tr.fell_at_s is not None and tr.fell_at_s < tr.t_cmd for tr, _ in runs),
            "completed": len(done),
            "pushout_max_m_median_completed": _nanmedian(m["pushout_max_m"] for m in done),
            "t90_s_median_completed": _nanmedian(m["t90_s"] for m in done),
            # over the episodes that reached the command (a fall after it does not change the run-up)
            "speed_at_cmd_mps_median": _nanmedian(m["speed_at_cmd_mps"] for _, m in runs),
            "pushout_max_m_each": [m["pushout_max_m"] for _, m in runs],
            "speed_at_cmd_mps_each": [m["speed_at_cmd_mps"] for _, m in runs],
            "fell_each": [tr.fell_at_s is not None for tr, _ in runs],
        }
    return out


def metrics_dict(rec: EvalRecord) -> dict:
    """The content of ``metrics.json`` for one checkpoint (exactly the documented keys)."""
    out = {"task": rec.task, "robot": rec.robot, "checkpoint": rec.checkpoint}
    if rec.task == "turn":
        out["speeds"] = {speed_key(tr.speed_mps): tr.metrics() for tr in rec.first_turns()}
        if any(tr.repeat > 0 for tr in rec.turn):
            out["repeats"] = turn_repeats_summary(rec.turn)
    elif rec.task == "aerial":
        grid = [tr.metrics() for tr in rec.aerial]
        out["grid"] = grid
        out["success_rate"] = float(np.mean([g["success"] for g in grid])) if grid else math.nan
        out["max_rotation_deg_0_5s"] = _nanmax(g["max_rotation_deg_0_5s"] for g in grid)
    elif rec.task == "balance":
        J = np.array([p.impulse_Ns for p in rec.balance], dtype=float).reshape(-1, 3)
        s = np.array([p.survived for p in rec.balance], dtype=bool)
        out["grid"] = [{"impulse_Ns": [float(v) for v in p.impulse_Ns], "survived": bool(p.survived)}
                       for p in rec.balance]
        out["survival_rate"] = M.survival_rate(s)
        out["survival_rate_in_training_region"] = M.survival_rate_in_training_region(J, s, rec.training_region_Ns)
        out["survival_by_magnitude"] = M.survival_by_magnitude(J, s)
        # a fall before the push is a walking failure, not a push the robot lost (both count as not survived)
        before = [p.fell_at_s is not None and p.fell_at_s < p.t_impulse_s for p in rec.balance]
        out["fell_before_impulse_rate"] = float(np.mean(before)) if before else math.nan
        # the speed the robot walked before its push (the protocol commands speed_mps): a policy that stands
        # still survives pushes it was never asked to take while walking
        speeds = [p.speed_before_mps for p in rec.balance if p.speed_before_mps is not None and math.isfinite(p.speed_before_mps)]
        out["speed_before_impulse_mps_median"] = float(np.median(speeds)) if speeds else math.nan
        if (rec.protocol or {}).get("impulse_pulse_s") is not None:  # only when not the task's own pulse
            out["impulse_pulse_s"] = float(rec.protocol["impulse_pulse_s"])
    else:
        raise ValueError(f"unknown task {rec.task!r}; expected turn, aerial or balance")
    if (rec.protocol or {}).get("fall_rules") is not None:  # only when not the task's own rules (evaluate.py)
        out["fall_rules"] = dict(rec.protocol["fall_rules"])
    return _clean(out)


def write_metrics_json(rec: EvalRecord, out_dir: Path) -> Path:
    path = Path(out_dir) / "metrics.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(metrics_dict(rec), indent=2, allow_nan=False) + "\n")
    return path


def _fmt_cell(v) -> str:
    if isinstance(v, (bool, np.bool_)):
        return str(int(v))
    v = float(v)
    return "" if not math.isfinite(v) else f"{v:.6g}"


def _write_csv(path: Path, columns, rows) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(columns)
        for r in rows:
            w.writerow([_fmt_cell(v) for v in r])
    return path


def write_csvs(rec: EvalRecord, out_dir: Path) -> list[Path]:
    """Turn: ``turn_<speed>.csv`` (t, x, y, yaw, ideal_x, ideal_y; every 0.05 s, t = time since the
    command). Aerial: ``aerial_tilt.csv`` (height_m, angle_deg, t, tilt_deg; full rate, 0–2 s).
    Balance: ``balance_grid.csv`` (impulse_x_Ns, impulse_y_Ns, impulse_z_Ns, survived)."""
    out_dir = Path(out_dir)
    paths = []
    if rec.task == "turn":
        for tr in rec.first_turns():
            s = tr.sampled()
            rows = zip(*(s[c] for c in TURN_CSV_COLUMNS))
            paths.append(_write_csv(out_dir / f"turn_{speed_key(tr.speed_mps)}.csv", TURN_CSV_COLUMNS, rows))
    elif rec.task == "aerial":
        rows = []
        for tr in rec.aerial:
            keep = tr.t <= 2.0 + 1e-9
            rows += [(tr.height_m, tr.angle_deg, t, d) for t, d in zip(tr.t[keep], np.degrees(tr.tilt_rad[keep]))]
        paths.append(_write_csv(out_dir / "aerial_tilt.csv", ("height_m", "angle_deg", "t", "tilt_deg"), rows))
    elif rec.task == "balance":
        rows = [(*p.impulse_Ns, p.survived) for p in rec.balance]
        paths.append(_write_csv(out_dir / "balance_grid.csv",
                                ("impulse_x_Ns", "impulse_y_Ns", "impulse_z_Ns", "survived"), rows))
    return paths


# ---------------------------------------------------------------------------------------- results.md
def _num(v, fmt="{:.2f}", pct=False) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    return f"{100 * v:.1f}%" if pct else fmt.format(v)


def results_markdown(records: list[EvalRecord]) -> str:
    """``results.md``: one table per task, one row per checkpoint, our number beside the paper's."""
    if not records:
        raise ValueError("no records")
    task = records[0].task
    lines = [f"# Evaluation: task `{task}`", ""]
    if records[0].protocol.get("hold_arm"):
        lines += ["**The arm held at its nominal pose** (`eval.hold_arm`: its actions set to 0, the legs the policy's): "
                  "a what-if separating the arm's motion from its mass; the paper's numbers are for the arm in use.", ""]
    if records[0].protocol.get("freeze_arm"):
        lines += ["**The arm frozen at the task's event** (`eval.freeze_arm`: from the turn command, the push or the drop "
                  "on, its actions stay at those chosen just before it; the legs the policy's): a what-if "
                  "taking away the arm's answer, at a pose of the policy's own motion; the paper's numbers are for "
                  "the arm in use.", ""]
    md = [metrics_dict(r) for r in records]
    if task == "turn":
        speeds = sorted({k for m in md for k in m["speeds"]}, key=float)
        angle = records[0].protocol.get("turn_angle_deg", 135.0)
        lines += [f"Push-out: largest distance of the path from the ideal one after the {angle:g}° command "
                  "(see docs/evaluation.md). Paper: 1.74 m without the arm, 1.2 m with it, at 4.5 m/s.", ""]
        head = "| checkpoint | robot | " + " | ".join(f"push-out {s} m/s (m)" for s in speeds)
        head += (" | paper at 4.5 m/s (m) | t90 at 4.5 (s) | heading error 2 s at 4.5 (°) | speed at the command, "
                 + " / ".join(speeds) + " (m/s) | fell (speed: time) |")
        lines += [head, "|" + "---|" * (head.count("|") - 1)]
        for r, m in zip(records, md):
            cells = [_num(m["speeds"].get(s, {}).get("pushout_max_m")) for s in speeds]
            at45 = m["speeds"].get("4.5", {})
            paper = PAPER["turn"]["pushout_max_m_4.5"].get(r.robot)
            falls = ", ".join(f"{speed_key(tr.speed_mps)}: {tr.fell_at_s:.2f} s" for tr in r.first_turns()
                              if tr.fell_at_s is not None) or "none"
            ran = " / ".join(_num(m["speeds"].get(s, {}).get("speed_at_cmd_mps")) for s in speeds)
            lines.append(f"| {r.label} | {r.robot} | " + " | ".join(cells)
                         + f" | {_num(paper)} | {_num(at45.get('t90_s'))} | {_num(at45.get('heading_err_2s_deg'), '{:.1f}')}"
                         + f" | {ran} | {falls} |")
        if any("repeats" in m for m in md):
            n = max(e["episodes"] for m in md for e in m.get("repeats", {}).values())
            lines += ["", f"Over {n} episodes per speed (each world with its own start-state noise; the table above "
                      "is the first of them): falls, the median push-out of the episodes that did not fall, and "
                      "the median speed the robot ran in the 0.5 s before the command (push-out grows with it).", ""]
            head = ("| checkpoint | robot | "
                    + " | ".join(f"{s} m/s: falls / median push-out (m) / speed at the command (m/s)" for s in speeds) + " |")
            lines += [head, "|" + "---|" * (head.count("|") - 1)]
            for r, m in zip(records, md):
                reps = m.get("repeats", {})
                cells = [f"{reps[s]['fell']}/{reps[s]['episodes']} / {_num(reps[s]['pushout_max_m_median_completed'])}"
                         f" / {_num(reps[s].get('speed_at_cmd_mps_median'))}"
                         if s in reps else "–" for s in speeds]
                lines.append(f"| {r.label} | {r.robot} | " + " | ".join(cells) + " |")
    elif task == "aerial":
        hs = sorted({tr.height_m for r in records for tr in r.aerial})
        an = sorted({tr.angle_deg for r in records for tr in r.aerial})
        lines += [f"Drops from {{{', '.join(f'{h:g}' for h in hs)}}} m × {{{', '.join(f'{a:g}' for a in an)}}}°. "
                  "Max rotation: how far body z "
                  "turned toward world z in the first 0.5 s (max over the grid). Paper: 15°, 50°, 65° for "
                  "none, WidowX, ViperX; ViperX lands in every cell, the others in none.", ""]
        lines += ["| checkpoint | robot | max rotation 0–0.5 s (°) | paper (°) | success rate | paper |",
                  "|---|---|---|---|---|---|"]
        for r, m in zip(records, md):
            lines.append(
                f"| {r.label} | {r.robot} | {_num(m['max_rotation_deg_0_5s'], '{:.1f}')} | "
                f"{_num(PAPER['aerial']['max_rotation_deg_0_5s'].get(r.robot), '{:.0f}')} | "
                f"{_num(m['success_rate'], pct=True)} | {_num(PAPER['aerial']['success_rate'].get(r.robot), pct=True)} |")
        lines += ["", "Per cell (success, max rotation °):", ""]
        cells = sorted({(g["height_m"], g["angle_deg"]) for m in md for g in m["grid"]})
        lines += ["| checkpoint | " + " | ".join(f"{h:g} m, {a:g}°" for h, a in cells) + " |",
                  "|---|" + "---|" * len(cells)]
        for r, m in zip(records, md):
            by = {(g["height_m"], g["angle_deg"]): g for g in m["grid"]}
            lines.append(f"| {r.label} | " + " | ".join(
                ("✓ " if by[c]["success"] else "✗ ") + _num(by[c]["max_rotation_deg_0_5s"], "{:.0f}")
                if c in by else "–" for c in cells) + " |")
    elif task == "balance":
        lo, hi = records[0].training_region_Ns
        speed = (records[0].protocol or {}).get("speed_mps", 1.0)
        rules = (records[0].protocol or {}).get("fall_rules")
        fall = ("no fall within 3 s" if rules is None else
                "none of " + ", ".join(rules.values()) + " within 3 s (not the task's own fall rules)")
        lines += [f"Commanded to walk at {speed:g} m/s, one impulse on the trunk; survived = {fall}. "
                  f"Training region: {lo:g} ≤ |J| ≤ {hi:g} N·s. Paper: 71.5 % without the arm, 81.5 % with it. "
                  "Walked: the base's median ground speed over the 0.5 s before the push.", ""]
        lines += ["| checkpoint | robot | points | survival rate | paper | in training region | fell before the push | walked (m/s) |",
                  "|---|---|---|---|---|---|---|---|"]
        for r, m in zip(records, md):
            lines.append(f"| {r.label} | {r.robot} | {len(m['grid'])} | {_num(m['survival_rate'], pct=True)} | "
                         f"{_num(PAPER['balance']['survival_rate'].get(r.robot), pct=True)} | "
                         f"{_num(m['survival_rate_in_training_region'], pct=True)} | "
                         f"{_num(m['fell_before_impulse_rate'], pct=True)} | "
                         f"{_num(m.get('speed_before_impulse_mps_median'), '{:.2f}')} |")
        bands = list(md[0].get("survival_by_magnitude", {}))
        if bands:
            lines += ["", "Survival by impulse magnitude |J| (N·s):", "",
                      "| checkpoint | " + " | ".join(bands) + " |", "|---|" + "---|" * len(bands)]
            for r, m in zip(records, md):
                by = m.get("survival_by_magnitude", {})
                lines.append(f"| {r.label} | " + " | ".join(_num(by.get(b), pct=True) for b in bands) + " |")
    lines += ["", "Checkpoints:", ""]
    for r in records:
        o = r.outcome
        extra = (f" — {o.get('fell_worlds', 0)} of {o.get('worlds', 0)} worlds fell, "
                 f"{o.get('diverged_worlds', 0)} diverged (counted as falls)") if o else ""
        lines.append(f"- `{r.label}`: `{r.checkpoint}`{extra}")
    proto = records[0].protocol
    if proto:
        lines += ["", "Protocol settings:", "", "```", json.dumps(_clean(proto), indent=1), "```"]
    return "\n".join(lines) + "\n"


def write_results_md(records: list[EvalRecord], out_dir: Path) -> Path:
    path = Path(out_dir) / "results.md"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(results_markdown(records))
    return path
