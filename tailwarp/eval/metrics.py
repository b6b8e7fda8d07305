"""Metrics of the paper's three experiments, as pure numpy functions of recorded trajectories.

Nothing here knows about the simulator: every function takes arrays (times in seconds, positions in
metres, angles in radians unless the name says ``_deg``) and returns plain Python/numpy values.
The exact definitions are documented in ``docs/evaluation.md``; the short form is in each docstring.

Conventions
-----------
* ``t`` is a strictly increasing 1-D array of sample times ``[T]`` (any origin).
* Headings/yaw are measured counter-clockwise from the world x axis; yaw samples may be wrapped to
  (-pi, pi]; functions unwrap them before use.
* A metric that cannot be computed (e.g. 90 % of the heading change is never reached) is ``nan``;
  ``results.py`` writes such values as JSON ``null``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

__all__ = [
    "wrap_angle",
    "interp_at",
    "ideal_turn_path",
    "distance_to_ray",
    "pushout_max_m",
    "t90_s",
    "heading_err_deg",
    "heading_err_2s_deg",
    "speed_before_mps",
    "tilt_from_body_z",
    "max_rotation_deg",
    "touchdown_index",
    "landing_success",
    "survived",
    "survival_rate",
    "in_training_region",
    "survival_rate_in_training_region",
    "survival_by_magnitude",
    "push_elevation_deg",
    "survival_by_direction",
]


# --------------------------------------------------------------------------------------------- utils
def wrap_angle(a):
    """Wrap angles (rad) to [-pi, pi)."""
    return (np.asarray(a, dtype=float) + np.pi) % (2.0 * np.pi) - np.pi


def _check_t(t) -> np.ndarray:
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"t must be a 1-D array of at least 2 samples, got shape {t.shape}")
    if np.any(np.diff(t) <= 0):
        raise ValueError("t must be strictly increasing")
    return t


def interp_at(t, values, t_query):
    """Linear interpolation of ``values [T, ...]`` at ``t_query`` (scalar or [Q]); no extrapolation.

    Raises ``ValueError`` if a query lies outside ``[t[0], t[-1]]``.
    """
    t = _check_t(t)
    v = np.asarray(values, dtype=float)
    q = np.atleast_1d(np.asarray(t_query, dtype=float))
    if np.any(q < t[0] - 1e-9) or np.any(q > t[-1] + 1e-9):
        raise ValueError(f"query time outside the recorded range [{t[0]:.4f}, {t[-1]:.4f}] s: {q}")
    flat = v.reshape(v.shape[0], -1)
    out = np.stack([np.interp(q, t, flat[:, j]) for j in range(flat.shape[1])], axis=-1)
    out = out.reshape((q.size,) + v.shape[1:])
    return out[0] if np.ndim(t_query) == 0 else out


# ---------------------------------------------------------------------------------------------- turn
def ideal_turn_path(t, t_cmd: float, p_cmd, speed: float, heading_before_rad: float,
                    heading_after_rad: float) -> np.ndarray:
    """Ideal trajectory of a turn: an instantaneous turn at the command, constant commanded speed.

    The ideal point at time ``t`` is ``p_cmd + speed * (t - t_cmd) * u``, where ``u`` is the unit
    vector of ``heading_before_rad`` for ``t < t_cmd`` and of ``heading_after_rad`` for ``t >= t_cmd``.
    It is a polyline with its corner at ``p_cmd`` (the actual position at the command), sampled
    time-matched to ``t``. Returns ``[T, 2]``.
    """
    t = np.asarray(t, dtype=float)
    p_cmd = np.asarray(p_cmd, dtype=float).reshape(2)
    dt = t - t_cmd
    heading = np.where(dt < 0.0, heading_before_rad, heading_after_rad)
    u = np.stack([np.cos(heading), np.sin(heading)], axis=-1)
    return p_cmd[None, :] + speed * dt[:, None] * u


def distance_to_ray(points, origin, heading_rad: float) -> np.ndarray:
    """Euclidean distance of each point ``[T, 2]`` to the half-line from ``origin`` along ``heading``.

    Points whose projection falls behind the origin are measured to the origin itself.
    """
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    o = np.asarray(origin, dtype=float).reshape(2)
    u = np.array([math.cos(heading_rad), math.sin(heading_rad)])
    d = p - o
    s = np.clip(d @ u, 0.0, None)
    return np.linalg.norm(d - s[:, None] * u[None, :], axis=-1)


def pushout_max_m(t, xy, t_cmd: float, heading_after_rad: float, t_end: float | None = None) -> float:
    """Largest distance of the actual path from the ideal path after the turn command (m).

    Definition (geometric, not time-matched): the ideal path after the command is the half-line that
    starts at the actual position at the command, ``p(t_cmd)`` (linearly interpolated), and points
    along the commanded heading ``heading_after_rad``. For every actual sample with
    ``t_cmd <= t <= t_end`` (default: to the last sample) we take its distance to that half-line
    (:func:`distance_to_ray`: perpendicular distance, or the distance to the corner for points behind
    it) and return the maximum. A robot that runs wide, overshoots along the old heading or drifts
    sideways is penalised; a robot that follows the new heading exactly but slower is not (speed lag
    is not push-out).
    """
    t = _check_t(t)
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    if xy.shape[0] != t.size:
        raise ValueError(f"xy has {xy.shape[0]} samples, t has {t.size}")
    t_end = t[-1] if t_end is None else min(float(t_end), t[-1])
    p_cmd = interp_at(t, xy, t_cmd)
    mask = (t >= t_cmd) & (t <= t_end + 1e-9)
    pts = np.concatenate([p_cmd[None, :], xy[mask]], axis=0)
    return float(distance_to_ray(pts, p_cmd, heading_after_rad).max())


def pushout_friction_brackets(speed_mps: float, mu: float, turn_deg: float = 135.0, g: float = 9.81) -> tuple[float, float]:
    """(below, above) bounds on the push-out (m) of a point mass running at ``speed_mps`` when a turn of
    ``turn_deg`` is commanded, on a floor of friction ``mu`` (horizontal acceleration at most mu·g):
    below, the velocity across the new heading, v·sin(turn), must be brought to 0, which takes
    (v·sin(turn))² / (2·mu·g) of distance across it; above, braking straight to a stop takes
    v² / (2·mu·g), and a mass at rest is pushed out no further. scripts/pushout_bound.py finds the
    smallest push-out between them (at 135° it is within 0.02 m of the upper one)."""
    a = mu * g
    return (speed_mps * math.sin(math.radians(turn_deg))) ** 2 / (2 * a), speed_mps ** 2 / (2 * a)


def _heading_progress(t, yaw, t_cmd: float, heading_target_rad: float):
    """Fraction of the heading change done: ``(yaw(t) - yaw(t_cmd)) / (target - yaw(t_cmd))``."""
    t = _check_t(t)
    yaw_u = np.unwrap(np.asarray(yaw, dtype=float))
    yaw_cmd = float(interp_at(t, yaw_u, t_cmd))
    # Express the target on the same branch as the yaw at the command; keep the commanded change's sign.
    change = float(wrap_angle(heading_target_rad - yaw_cmd))
    if abs(abs(change) - math.pi) < 1e-9 and heading_target_rad - yaw_cmd > 0:
        change = math.pi
    if abs(change) < 1e-9:
        raise ValueError("the commanded heading change is zero; t90 is undefined")
    return t, (yaw_u - yaw_cmd) / change


def t90_s(t, yaw, t_cmd: float, heading_target_rad: float) -> float:
    """Time from the command until the yaw first covers 90 % of the heading change (s).

    The heading change is measured from the yaw at the command, ``yaw(t_cmd)``, to the commanded
    heading ``heading_target_rad`` (the shortest way round). Yaw is unwrapped; the crossing time is
    linearly interpolated between samples. ``nan`` if 90 % is never reached in the recording.
    """
    t, prog = _heading_progress(t, yaw, t_cmd, heading_target_rad)
    after = t >= t_cmd
    ta, pa = t[after], prog[after]
    # prepend the exact command instant (progress 0) so a crossing in the first interval is found
    t0 = float(t_cmd)
    if ta.size == 0 or ta[0] > t0:
        ta = np.concatenate([[t0], ta])
        pa = np.concatenate([[0.0], pa])
    hit = np.nonzero(pa >= 0.9)[0]
    if hit.size == 0:
        return float("nan")
    k = int(hit[0])
    if k == 0:
        return 0.0
    f = (0.9 - pa[k - 1]) / (pa[k] - pa[k - 1])
    return float(ta[k - 1] + f * (ta[k] - ta[k - 1]) - t0)


def heading_err_deg(t, yaw, t_query: float, heading_target_rad: float) -> float:
    """Absolute heading error ``|wrap(yaw(t_query) - target)|`` in degrees (yaw interpolated unwrapped)."""
    t = _check_t(t)
    yaw_u = np.unwrap(np.asarray(yaw, dtype=float))
    y = float(interp_at(t, yaw_u, t_query))
    return float(abs(np.degrees(wrap_angle(y - heading_target_rad))))


def heading_err_2s_deg(t, yaw, t_cmd: float, heading_target_rad: float) -> float:
    """Absolute heading error 2 s after the command (deg); ``nan`` if the recording ends earlier."""
    t = _check_t(t)
    if t_cmd + 2.0 > t[-1] + 1e-9:
        return float("nan")
    return heading_err_deg(t, yaw, t_cmd + 2.0, heading_target_rad)


def speed_before_mps(t, xy, t_cmd: float, window_s: float = 0.5) -> float:
    """Mean ground speed over the ``window_s`` before the command (m/s): the straight-line
    displacement from ``t_cmd − window_s`` to ``t_cmd`` over ``window_s`` (positions interpolated).
    ``nan`` if the recording does not cover the window. Push-out grows with the speed at the command
    (roughly with its square), so compare policies at the speed they ran, not only the one commanded."""
    t = _check_t(t)
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    t0 = t_cmd - window_s
    if window_s <= 0 or t0 < t[0] - 1e-9 or t_cmd > t[-1] + 1e-9:
        return float("nan")
    return float(np.linalg.norm(interp_at(t, xy, t_cmd) - interp_at(t, xy, t0)) / window_s)


# -------------------------------------------------------------------------------------------- aerial
def tilt_from_body_z(body_z_w) -> np.ndarray:
    """Angle (rad) between the body z axis and world z, from body z in world coordinates ``[T, 3]``."""
    z = np.asarray(body_z_w, dtype=float).reshape(-1, 3)
    cos = z[:, 2] / np.linalg.norm(z, axis=-1)
    return np.arccos(np.clip(cos, -1.0, 1.0))


def max_rotation_deg(t, tilt_rad, t_start: float = 0.0, window_s: float = 0.5) -> float:
    """How far body z turned toward world z in ``[t_start, t_start + window_s]`` (deg).

    ``tilt(t_start) - min(tilt over the window)``, with ``tilt`` the angle between body z and world
    z (interpolated at ``t_start``). It is 0 for a body that only tilts further away.
    """
    t = _check_t(t)
    tilt = np.asarray(tilt_rad, dtype=float)
    tilt0 = float(interp_at(t, tilt, t_start))
    t_stop = min(t_start + window_s, t[-1])
    inside = (t >= t_start) & (t <= t_stop + 1e-9)
    window = np.concatenate([[tilt0], tilt[inside], [float(interp_at(t, tilt, t_stop))]])
    return float(np.degrees(tilt0 - window.min()))


def touchdown_index(foot_contact, nonfoot_contact) -> int | None:
    """Index of the first sample with any contact with the floor (feet or any other geom); ``None`` if none."""
    fc = np.asarray(foot_contact, dtype=bool)
    fc = fc.reshape(fc.shape[0], -1).any(axis=-1)
    any_contact = fc | np.asarray(nonfoot_contact, dtype=bool).reshape(-1)
    idx = np.nonzero(any_contact)[0]
    return int(idx[0]) if idx.size else None


def landing_success(t, tilt_rad, foot_contact, nonfoot_contact, settle_s: float = 2.0,
                    max_tilt_deg: float = 30.0) -> bool:
    """Safe landing: only the feet touch the floor from touch-down until ``settle_s`` later, and then
    the body is upright (tilt < ``max_tilt_deg``).

    Touch-down is the first sample with any floor contact (:func:`touchdown_index`). Fails if there is
    no touch-down, if any non-foot geom touches the floor in ``[t_td, t_td + settle_s]``, if the
    recording ends before ``t_td + settle_s``, or if the tilt there is not below ``max_tilt_deg``.
    """
    t = _check_t(t)
    nonfoot = np.asarray(nonfoot_contact, dtype=bool).reshape(-1)
    k = touchdown_index(foot_contact, nonfoot)
    if k is None:
        return False
    t_eval = t[k] + settle_s
    if t_eval > t[-1] + 1e-9:
        return False
    window = (t >= t[k]) & (t <= t_eval + 1e-9)
    if nonfoot[window].any():
        return False
    tilt_eval = float(interp_at(t, np.asarray(tilt_rad, dtype=float), t_eval))
    return bool(np.degrees(tilt_eval) < max_tilt_deg)


# ------------------------------------------------------------------------------------------- balance
def survived(t, fell, t_impulse: float, window_s: float = 3.0, t_start: float | None = None) -> bool:
    """No fall within ``window_s`` after the impulse.

    ``fell [T]`` marks samples where a physical failure (a termination that is not a time-out)
    happened. The world survived if no sample in ``[t_start, t_impulse + window_s]`` fell, where
    ``t_start`` defaults to ``t_impulse`` (pass the start of the recording to also count falls before
    the impulse). Raises ``ValueError`` if the recording ends before ``t_impulse + window_s``.
    """
    t = _check_t(t)
    fell = np.asarray(fell, dtype=bool).reshape(-1)
    t_end = t_impulse + window_s
    if t_end > t[-1] + 1e-9:
        raise ValueError(f"the recording ends at {t[-1]:.3f} s, before impulse + window = {t_end:.3f} s")
    t0 = t_impulse if t_start is None else t_start
    return not bool(fell[(t >= t0 - 1e-9) & (t <= t_end + 1e-9)].any())


def survival_rate(survived_flags: Sequence[bool]) -> float:
    """Fraction of grid points survived; ``nan`` for an empty grid."""
    s = np.asarray(survived_flags, dtype=bool).reshape(-1)
    return float(s.mean()) if s.size else float("nan")


def in_training_region(impulses_Ns, region_Ns: tuple[float, float] = (50.0, 100.0)) -> np.ndarray:
    """Whether each impulse ``[P, 3]`` lies in the training region: ``lo <= |J| <= hi`` (N·s)."""
    j = np.asarray(impulses_Ns, dtype=float).reshape(-1, 3)
    mag = np.linalg.norm(j, axis=-1)
    lo, hi = region_Ns
    return (mag >= lo - 1e-9) & (mag <= hi + 1e-9)


def survival_by_magnitude(impulses_Ns, survived_flags, band_Ns: float = 25.0) -> dict[str, float]:
    """Survival rate per band of impulse magnitude: ``{"0-25": r, "25-50": r, ...}`` (N·s; a band holds
    ``lo <= |J| < hi``, the last one also its upper edge). Bands without grid points are left out."""
    s = np.asarray(survived_flags, dtype=bool).reshape(-1)
    mag = np.linalg.norm(np.asarray(impulses_Ns, dtype=float).reshape(-1, 3), axis=-1)
    if mag.shape[0] != s.shape[0]:
        raise ValueError(f"{mag.shape[0]} impulses but {s.shape[0]} survival flags")
    if band_Ns <= 0:
        raise ValueError(f"band_Ns must be positive, got {band_Ns}")
    if not mag.size:
        return {}
    n_bands = max(1, int(np.ceil(mag.max() / band_Ns - 1e-9)))
    band = np.minimum(np.floor(mag / band_Ns + 1e-9).astype(int), n_bands - 1)
    return {f"{k * band_Ns:g}-{(k + 1) * band_Ns:g}": float(s[band == k].mean())
            for k in range(n_bands) if (band == k).any()}


def push_elevation_deg(impulses_Ns) -> np.ndarray:
    """Each impulse's elevation above the horizontal plane (degrees; +90 straight up, -90 straight down)."""
    j = np.asarray(impulses_Ns, dtype=float).reshape(-1, 3)
    return np.degrees(np.arctan2(j[:, 2], np.hypot(j[:, 0], j[:, 1])))


def survival_by_direction(impulses_Ns, survived_flags, level_deg: float = 30.0,
                          region_Ns: tuple[float, float] | None = (50.0, 100.0)) -> dict[str, dict[str, float]]:
    """Survival per push direction: ``{"level" | "up" | "down": {"rate": r, "points": n}}``.

    ``level``: elevation within ±``level_deg`` of the horizontal; ``up`` / ``down``: steeper, upward or
    downward. Only impulses in ``region_Ns`` (``lo <= |J| <= hi``; ``None``: all but the zero one) count. A
    direction without grid points is left out. Why: an upward push of 50–100 N·s throws the robot
    metres high and the legs must stop a downward one of several m/s, so the grid's survival mixes
    pushes a walking robot rides out with ones it all but never survives (scripts/balance_by_direction.py).
    """
    s = np.asarray(survived_flags, dtype=bool).reshape(-1)
    j = np.asarray(impulses_Ns, dtype=float).reshape(-1, 3)
    if j.shape[0] != s.shape[0]:
        raise ValueError(f"{j.shape[0]} impulses but {s.shape[0]} survival flags")
    if not 0.0 < level_deg < 90.0:
        raise ValueError(f"level_deg must lie in (0, 90), got {level_deg}")
    keep = in_training_region(j, region_Ns) if region_Ns is not None else np.ones(s.shape[0], dtype=bool)
    keep &= np.linalg.norm(j, axis=-1) > 1e-9  # no push, no direction
    e = push_elevation_deg(j)
    sectors = {"level": np.abs(e) <= level_deg, "up": e > level_deg, "down": e < -level_deg}
    return {name: {"rate": float(s[m & keep].mean()), "points": int((m & keep).sum())}
            for name, m in sectors.items() if (m & keep).any()}


def survival_rate_in_training_region(impulses_Ns, survived_flags,
                                     region_Ns: tuple[float, float] = (50.0, 100.0)) -> float:
    """Survival rate over the grid points inside the training region only; ``nan`` if there are none."""
    s = np.asarray(survived_flags, dtype=bool).reshape(-1)
    m = in_training_region(impulses_Ns, region_Ns)
    if m.shape[0] != s.shape[0]:
        raise ValueError(f"{m.shape[0]} impulses but {s.shape[0]} survival flags")
    return float(s[m].mean()) if m.any() else float("nan")


def paired_survival(a_flags: Sequence[bool], b_flags: Sequence[bool]) -> tuple[int, int, float]:
    """Two policies' survival over the same scenarios: (scenarios only ``a`` survived, those only ``b``
    did, McNemar's exact two-sided p, a binomial test on those two counts; 1.0 when none differ)."""
    a, b = np.asarray(a_flags, dtype=bool).reshape(-1), np.asarray(b_flags, dtype=bool).reshape(-1)
    if a.shape != b.shape:
        raise ValueError(f"{a.size} against {b.size} scenarios; compare results over the same grid")
    only_a, only_b = int((a & ~b).sum()), int((b & ~a).sum())
    return only_a, only_b, sign_test_p(only_a, only_a + only_b)


def sign_test_p(k: int, n: int) -> float:
    """Exact two-sided sign test: the probability, under p = 1/2, of a split of ``n`` pairs at least as
    uneven as ``k`` against ``n - k`` (1.0 for ``n = 0``)."""
    if not 0 <= k <= n:
        raise ValueError(f"need 0 <= k <= n, got k={k}, n={n}")
    low = min(k, n - k)
    return min(1.0, 2.0 * sum(math.comb(n, i) for i in range(low + 1)) / 2**n) if n else 1.0
