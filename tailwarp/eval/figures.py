"""Figures as in the paper's Result section (matplotlib, Agg backend: no display needed).

* turn: trajectories, one panel per checkpoint, every speed in one panel, dots every 0.05 s, the ideal
  path beside them; positions are shifted so the command point is the origin.
* aerial: angle between body z and world z over 0–0.5 s, one panel per drop angle, one colour per
  checkpoint (line style per drop height).
* balance: survival over the (y, z) impulse plane (points with x = 0), one panel per checkpoint; blue
  survived, red fell; the training region (|J| between its bounds) outlined in black.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .records import SAMPLE_PERIOD_S, EvalRecord  # noqa: E402

_SPEED_CMAP = "viridis"
_ROBOT_COLORS = {"none": "tab:red", "widowx": "tab:blue", "viperx": "tab:green"}  # as the paper's Fig. 3
_FALLBACK = ["tab:orange", "tab:purple", "tab:brown", "tab:pink", "tab:gray", "tab:olive", "tab:cyan"]
_HEIGHT_STYLES = ["-", "--", "-.", ":"]


def _colors(records: list[EvalRecord]) -> list[str]:
    """Paper colours per robot; a second checkpoint of the same robot gets a fallback colour."""
    used, out, k = set(), [], 0
    for r in records:
        c = _ROBOT_COLORS.get(r.robot)
        if c is None or c in used:
            c = _FALLBACK[k % len(_FALLBACK)]
            k += 1
        used.add(c)
        out.append(c)
    return out


def _panels(n: int, width: float = 5.0, height: float = 4.5):
    fig, axes = plt.subplots(1, n, figsize=(width * n, height), squeeze=False)
    return fig, list(axes[0])


def turn_figure(records: list[EvalRecord], path: Path) -> Path:
    fig, axes = _panels(len(records), 5.0, 5.0)
    speeds = sorted({tr.speed_mps for r in records for tr in r.turn})
    cmap = plt.get_cmap(_SPEED_CMAP)
    col = {s: cmap(0.1 + 0.8 * i / max(1, len(speeds) - 1)) for i, s in enumerate(speeds)}
    for ax, rec in zip(axes, records):
        for tr in rec.first_turns():
            s = tr.sampled(SAMPLE_PERIOD_S)
            after = s["t"] >= 0
            x, y = _command_frame(tr, s["x"], s["y"])
            ix, iy = _command_frame(tr, s["ideal_x"], s["ideal_y"])
            ax.plot(ix[after], iy[after], ".", ms=3, color=col[tr.speed_mps], alpha=0.25)
            ax.plot(x[~after], y[~after], ".", ms=3, color="0.6")
            ax.plot(x[after], y[after], ".", ms=4, color=col[tr.speed_mps], label=f"{tr.speed_mps:g} m/s")
        ax.plot([], [], ".", color="0.4", alpha=0.3, label="ideal (faint)")
        ax.plot(0, 0, "k+", ms=10)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_title(f"{rec.label}: 135° turn")
        ax.set_xlabel("along the heading before the command (m)")
        ax.set_ylabel("to its left (m)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    fig.suptitle(f"Turn trajectories: a dot every {SAMPLE_PERIOD_S:g} s\n(grey: before the command; +: command point)",
                 fontsize=10)
    return save_figure(fig, path)


def _command_frame(tr, x, y):
    """World positions in the frame of the command: origin at the command point, x along the
    commanded heading before the turn (so every run, whatever its start yaw, turns from +x)."""
    p0 = tr.ideal_xy(np.array([tr.t_cmd]))[0]
    c, s = np.cos(tr.heading_before_rad), np.sin(tr.heading_before_rad)
    dx, dy = np.asarray(x) - p0[0], np.asarray(y) - p0[1]
    return c * dx + s * dy, -s * dx + c * dy


def aerial_figure(records: list[EvalRecord], path: Path, window_s: float = 0.5) -> Path:
    angles = sorted({tr.angle_deg for r in records for tr in r.aerial})
    heights = sorted({tr.height_m for r in records for tr in r.aerial})
    style = {h: _HEIGHT_STYLES[i % len(_HEIGHT_STYLES)] for i, h in enumerate(heights)}
    fig, axes = _panels(max(1, len(angles)), 4.5, 4.0)
    for ax, angle in zip(axes, angles):
        for rec, c in zip(records, _colors(records)):
            for tr in rec.aerial:
                if tr.angle_deg != angle:
                    continue
                keep = tr.t <= window_s + 1e-9
                first = tr.height_m == heights[0]
                ax.plot(tr.t[keep], np.degrees(tr.tilt_rad[keep]), style[tr.height_m], color=c,
                        lw=1.5 if first else 1.0, label=rec.label if first else None)
        ax.set_title(f"drop at {angle:g}°")
        ax.set_xlabel("t (s)")
        ax.set_xlim(0, window_s)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("angle between body z and world z (°)")
    for h in heights:
        axes[-1].plot([], [], style[h], color="k", lw=1, label=f"{h:g} m")
    axes[-1].legend(fontsize=8)
    fig.suptitle("Aerial reorientation")
    return save_figure(fig, path)


def balance_figure(records: list[EvalRecord], path: Path) -> Path:
    fig, axes = _panels(len(records), 4.8, 4.5)
    ang = np.linspace(0, 2 * np.pi, 361)
    for ax, rec in zip(axes, records):
        J = np.array([p.impulse_Ns for p in rec.balance], dtype=float).reshape(-1, 3)
        s = np.array([p.survived for p in rec.balance], dtype=bool)
        plane = np.abs(J[:, 0]) < 1e-9
        ax.scatter(J[plane & s, 1], J[plane & s, 2], c="tab:blue", s=18, label="survived")
        ax.scatter(J[plane & ~s, 1], J[plane & ~s, 2], c="tab:red", s=18, label="fell")
        for r in rec.training_region_Ns:
            ax.plot(r * np.cos(ang), r * np.sin(ang), "k-", lw=1.2)
        rate = s.mean() if s.size else float("nan")
        ax.set_title(f"{rec.label}: survival {100 * rate:.1f}%")
        ax.set_xlabel("impulse y (N·s)")
        ax.set_ylabel("impulse z (N·s)")
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    lo, hi = records[0].training_region_Ns
    fig.suptitle(f"Impulse survival (x = 0 plane); black: training region {lo:g}–{hi:g} N·s")
    return save_figure(fig, path)


FIGURES = {"turn": ("turn_trajectories.png", turn_figure), "aerial": ("aerial_rotation.png", aerial_figure),
           "balance": ("balance_survival.png", balance_figure)}


def write_figure(records: list[EvalRecord], out_dir: Path) -> Path:
    """Draw the task's figure for all ``records`` (one per checkpoint) into ``out_dir``."""
    task = records[0].task
    name, fn = FIGURES[task]
    return fn(records, Path(out_dir) / name)


def save_figure(fig, path: Path) -> Path:
    """Lay out, write (PNG, 120 dpi, folders made) and close ``fig``; return ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
