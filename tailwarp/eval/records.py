"""Plain records of one evaluation run: what the protocols produce and results/figures consume.

Protocols record every control step (full rate); metrics are computed from the full-rate arrays and
the CSV files and figures use the trajectories resampled every ``SAMPLE_PERIOD_S`` (0.05 s, as the
paper's trajectory plots). Everything is numpy; no simulator objects.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import metrics as M

SAMPLE_PERIOD_S = 0.05
"""Period of the CSV rows and of the dots in the trajectory figures (s)."""


@dataclass
class TurnTrace:
    """One run at one commanded speed; times are seconds since the reset."""

    speed_mps: float
    t: np.ndarray  # [T]
    xy: np.ndarray  # [T, 2] base position in the world frame (m)
    yaw: np.ndarray  # [T] base yaw (rad)
    t_cmd: float  # time of the turn command (s)
    heading_before_rad: float
    heading_after_rad: float
    fell_at_s: float | None = None  # first physical failure, if any (the trace ends there)
    repeat: int = 0  # which episode of this speed (eval.turn.repeats; 0 = the one figures and CSVs show)

    def ideal_xy(self, t=None) -> np.ndarray:
        """The ideal path at times `t` ([T, 2]); NaN when the robot fell before the command."""
        t = self.t if t is None else t
        if self.t[-1] < self.t_cmd:
            return np.full((len(np.atleast_1d(t)), 2), np.nan)
        p_cmd = M.interp_at(self.t, self.xy, self.t_cmd)
        return M.ideal_turn_path(t, self.t_cmd, p_cmd, self.speed_mps, self.heading_before_rad,
                                 self.heading_after_rad)

    def metrics(self) -> dict:
        if self.t[-1] < self.t_cmd:  # fell before the command: nothing to measure
            return {"pushout_max_m": math.nan, "t90_s": math.nan, "heading_err_2s_deg": math.nan,
                    "speed_at_cmd_mps": math.nan}
        return {
            "pushout_max_m": M.pushout_max_m(self.t, self.xy, self.t_cmd, self.heading_after_rad),
            "t90_s": M.t90_s(self.t, self.yaw, self.t_cmd, self.heading_after_rad),
            "heading_err_2s_deg": M.heading_err_2s_deg(self.t, self.yaw, self.t_cmd, self.heading_after_rad),
            "speed_at_cmd_mps": M.speed_before_mps(self.t, self.xy, self.t_cmd),  # the 0.5 s before
        }

    def sampled(self, period_s: float = SAMPLE_PERIOD_S, before_s: float = 1.0) -> dict[str, np.ndarray]:
        """Rows every ``period_s`` from ``before_s`` before the command to the end; ``t`` is time since
        the command. Keys: ``t, x, y, yaw, ideal_x, ideal_y`` (the CSV columns)."""
        t0 = max(self.t[0], self.t_cmd - before_s)
        if self.t[-1] < t0:  # fell before the window: keep the whole (short) trace
            t0 = self.t[0]
        k0 = math.ceil((t0 - self.t_cmd) / period_s - 1e-9)
        k1 = math.floor((self.t[-1] - self.t_cmd) / period_s + 1e-9)
        ts = self.t_cmd + period_s * np.arange(k0, k1 + 1)
        ts = np.clip(ts, self.t[0], self.t[-1])
        xy = M.interp_at(self.t, self.xy, ts)
        yaw = M.wrap_angle(M.interp_at(self.t, np.unwrap(self.yaw), ts))
        ideal = self.ideal_xy(ts)
        return {"t": ts - self.t_cmd, "x": xy[:, 0], "y": xy[:, 1], "yaw": yaw,
                "ideal_x": ideal[:, 0], "ideal_y": ideal[:, 1]}


@dataclass
class AerialTrace:
    """One drop; times are seconds since the release (the reset)."""

    height_m: float
    angle_deg: float
    t: np.ndarray  # [T]
    tilt_rad: np.ndarray  # [T] angle between body z and world z
    foot_contact: np.ndarray  # [T, 4] bool
    nonfoot_contact: np.ndarray  # [T] bool
    fell_at_s: float | None = None

    def metrics(self) -> dict:
        return {
            "height_m": float(self.height_m),
            "angle_deg": float(self.angle_deg),
            "success": bool(self.fell_at_s is None
                            and M.landing_success(self.t, self.tilt_rad, self.foot_contact, self.nonfoot_contact)),
            "max_rotation_deg_0_5s": M.max_rotation_deg(self.t, self.tilt_rad, 0.0, 0.5),
        }


@dataclass
class BalancePoint:
    """One impulse; ``survived`` already decided by the protocol (no fall within the window)."""

    impulse_Ns: tuple[float, float, float]
    survived: bool
    t_impulse_s: float = 0.0
    fell_at_s: float | None = None
    # ground speed of the base over the 0.5 s before the push (m/s; tailwarp.eval.metrics.speed_before_mps):
    # does the robot walk the commanded speed when it is pushed? None if it fell first or was not recorded.
    speed_before_mps: float | None = None


@dataclass
class EvalRecord:
    """Everything measured for one checkpoint on one task."""

    task: str
    robot: str
    checkpoint: str | None
    label: str
    turn: list[TurnTrace] = field(default_factory=list)
    aerial: list[AerialTrace] = field(default_factory=list)
    balance: list[BalancePoint] = field(default_factory=list)
    training_region_Ns: tuple[float, float] = (50.0, 100.0)
    protocol: dict = field(default_factory=dict)  # the settings used (written into results.md)
    outcome: dict = field(default_factory=dict)  # worlds, fell_worlds, diverged_worlds (results.md)

    def first_turns(self) -> list[TurnTrace]:
        """The first episode of every turn speed (what `speeds` in metrics.json, the CSVs and figures show)."""
        return [tr for tr in self.turn if tr.repeat == 0]
