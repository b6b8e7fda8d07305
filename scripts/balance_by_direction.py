"""Balance survival by push direction, from `mode=eval task=balance` outputs, and what a vertical push does.

    python scripts/balance_by_direction.py EVAL_DIR [EVAL_DIR ...] [--level-deg 30] [--all] [--pulse-s S] [--out table.md]

EVAL_DIR is a `mode=eval task=balance` output (`<label>/metrics.json` per checkpoint, or a single
checkpoint's folder holding `metrics.json`). For every checkpoint: its survival over the grid and,
inside the training region 50–100 N·s (`--all`: the whole grid), per direction of the push: `level`
(within ±`--level-deg` of the horizontal), `up` and `down` (tailwarp.eval.metrics.survival_by_direction).

Then, per robot and pulse of the checkpoints, what a push straight up does to the robot as a free
body: its velocity change v = (J − m·g·τ)/m over the pulse τ, and how high that throws the trunk,
v·τ/2 during the pulse plus v²/2g after it (mass from the robot's model). τ is each evaluation's
`impulse_pulse_s` (metrics.json, written when it was not the task's own), else conf/task/balance.yaml's
`events.impulse.duration_s`; `--pulse-s` overrides both. Why: the grid's survival mixes level pushes a walking
robot can ride out with vertical ones that throw it a metre or more (session 22); a comparison of robots
should say which it is made of. The heavier robot takes a smaller velocity change from the same push.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf

from tailwarp.eval.metrics import survival_by_direction

REPO = Path(__file__).resolve().parents[1]
GRAVITY = 9.81
SECTORS = ("level", "up", "down")


def metrics_files(eval_dir: Path) -> list[Path]:
    """The metrics.json of every checkpoint in a balance evaluation folder (sorted by label)."""
    if (eval_dir / "metrics.json").is_file():
        return [eval_dir / "metrics.json"]
    found = sorted(eval_dir.glob("*/metrics.json"))
    if not found:
        raise FileNotFoundError(f"{eval_dir}: no metrics.json in it or in its subfolders (a mode=eval task=balance output?)")
    return found


def grid_of(metrics_path: Path) -> tuple[str, np.ndarray, np.ndarray, float | None]:
    """(robot, impulses [P, 3] in N·s, survived [P], pulse in s or None for the task's) of one balance metrics.json."""
    m = json.loads(metrics_path.read_text())
    if m.get("task") != "balance" or not m.get("grid"):
        raise ValueError(f"{metrics_path}: not a balance evaluation with a grid (task {m.get('task')!r})")
    J = np.array([g["impulse_Ns"] for g in m["grid"]], dtype=float)
    s = np.array([g["survived"] for g in m["grid"]], dtype=bool)
    return str(m["robot"]), J, s, m.get("impulse_pulse_s")


def straight_up(mass_kg: float, impulse_Ns: float, pulse_s: float) -> tuple[float, float]:
    """(velocity change in m/s, rise of the trunk in m) of a free body of ``mass_kg`` pushed straight up by a
    constant force over ``pulse_s``: it gains v·τ/2 of height during the pulse and v²/2g after it."""
    dv = max(0.0, (impulse_Ns - mass_kg * GRAVITY * pulse_s) / mass_kg)
    return dv, dv * pulse_s / 2.0 + dv * dv / (2.0 * GRAVITY)


def robot_mass_kg(robot: str) -> float:
    """Total mass of the robot's model (conf/robot/<robot>.yaml, as built for simulation)."""
    from tailwarp.robots.assembly import build_robot

    path = REPO / "conf" / "robot" / f"{robot}.yaml"
    if not path.is_file():
        raise FileNotFoundError(f"no robot config {path} for robot {robot!r}")
    model = build_robot(OmegaConf.load(path), OmegaConf.load(REPO / "conf" / "sim" / "default.yaml"))
    return float(np.sum(model.mjm.body_mass))


def pct(x: float) -> str:
    return f"{100 * x:.1f} %"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("eval_dirs", nargs="+", type=Path)
    ap.add_argument("--level-deg", type=float, default=30.0, help="a push within this elevation of the horizontal is level")
    ap.add_argument("--all", action="store_true", help="every grid point, not only the training region 50-100 N·s")
    ap.add_argument("--pulse-s", type=float, default=None, help="the pulse length of the pushes (default: the balance task's)")
    ap.add_argument("--out", type=Path, default=None, help="also write the tables to this markdown file")
    args = ap.parse_args(argv)
    region = None if args.all else (50.0, 100.0)
    where = "the whole grid" if args.all else "50–100 N·s"
    lines = [f"Survival by push direction ({where}; level: within ±{args.level_deg:g}° of the horizontal)", "",
             "| evaluation | checkpoint | robot | survival (grid) | " + " | ".join(SECTORS) + " |",
             "|---|---|---|---|" + "---|" * len(SECTORS)]
    if args.pulse_s is not None and args.pulse_s <= 0:
        raise ValueError(f"--pulse-s must be positive, got {args.pulse_s}")
    own = float(OmegaConf.load(REPO / "conf" / "task" / "balance.yaml").events.impulse.duration_s)
    robots = []
    for d in args.eval_dirs:
        for f in metrics_files(d):
            robot, J, s, pulse = grid_of(f)
            by = survival_by_direction(J, s, level_deg=args.level_deg, region_Ns=region)
            cells = [f"{pct(by[k]['rate'])} ({by[k]['points']})" if k in by else "–" for k in SECTORS]
            lines.append(f"| {d} | {f.parent.name} | {robot} | {pct(float(s.mean()))} | " + " | ".join(cells) + " |")
            robots.append((robot, args.pulse_s if args.pulse_s is not None else (pulse if pulse is not None else own)))
    lines += ["", "A push straight up, the robot as a free body: velocity change; rise of the trunk", "",
              "| robot | mass | pulse | 50 N·s | 75 N·s | 100 N·s |", "|---|---|---|---|---|---|"]
    masses = {}
    for robot, pulse in dict.fromkeys(robots):
        m = masses.setdefault(robot, robot_mass_kg(robot))
        cells = [f"{dv:.1f} m/s; {h:.2f} m" for dv, h in (straight_up(m, j, pulse) for j in (50.0, 75.0, 100.0))]
        lines.append(f"| {robot} | {m:.2f} kg | {pulse:g} s | " + " | ".join(cells) + " |")
    text = "\n".join(lines) + "\n"
    print(text, end="")
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
