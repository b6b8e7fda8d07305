"""Known-answer tests of tailwarp.eval.metrics on synthetic trajectories (pure numpy, fast)."""

import math

import numpy as np
import pytest

from tailwarp.eval import metrics as M

TURN = math.radians(135.0)


def _ideal_run(speed=4.0, t_cmd=1.0, t_end=4.0, dt=0.01, p_cmd=(3.0, -1.0)):
    t = np.arange(0.0, t_end + 1e-9, dt)
    xy = M.ideal_turn_path(t, t_cmd, p_cmd, speed, 0.0, TURN)
    return t, xy


# ---------------------------------------------------------------------------------------- ideal path
def test_ideal_path_turns_at_command_and_keeps_speed():
    t, xy = _ideal_run(speed=4.0, t_cmd=1.0)
    k = int(round(1.0 / 0.01))
    np.testing.assert_allclose(xy[k], [3.0, -1.0], atol=1e-12)  # corner at the command position
    # before the command: along +x at 4 m/s; after: along 135 deg at 4 m/s
    np.testing.assert_allclose(xy[0], [3.0 - 4.0, -1.0], atol=1e-12)
    np.testing.assert_allclose(xy[-1], [3.0 + 12.0 * math.cos(TURN), -1.0 + 12.0 * math.sin(TURN)], atol=1e-9)
    speeds = np.linalg.norm(np.diff(xy, axis=0), axis=1) / 0.01
    np.testing.assert_allclose(speeds[k:], 4.0, atol=1e-9)


# ------------------------------------------------------------------------------------------ push-out
def test_pushout_zero_for_exact_ideal_path():
    t, xy = _ideal_run()
    assert M.pushout_max_m(t, xy, 1.0, TURN) == pytest.approx(0.0, abs=1e-9)


def test_pushout_zero_for_slow_path_on_the_ideal_line():
    # follows the new heading exactly, at half the speed: speed lag is not push-out
    t, _ = _ideal_run()
    xy = M.ideal_turn_path(t, 1.0, (3.0, -1.0), 2.0, 0.0, TURN)
    assert M.pushout_max_m(t, xy, 1.0, TURN) == pytest.approx(0.0, abs=1e-9)


def test_pushout_known_parallel_offset():
    # after the command the path runs parallel to the ideal, 0.8 m to its outside (right-hand side)
    t, xy = _ideal_run()
    normal_right = np.array([math.sin(TURN), -math.cos(TURN)])
    after = t >= 1.0 + 0.5
    xy = xy.copy()
    xy[after] += 0.8 * normal_right
    assert M.pushout_max_m(t, xy, 1.0, TURN) == pytest.approx(0.8, abs=1e-9)


def test_pushout_known_overshoot_along_old_heading():
    # keeps straight for 0.5 s at 4 m/s after the command, then stops: the farthest point is 2 m past
    # the corner, behind the new ray, so its distance is to the corner itself
    t = np.arange(0.0, 3.0, 0.01)
    x = np.minimum(t, 1.5) * 4.0
    xy = np.stack([x, np.zeros_like(x)], axis=1)
    assert M.pushout_max_m(t, xy, 1.0, TURN) == pytest.approx(2.0, abs=1e-9)


def test_pushout_ignores_samples_before_the_command_and_after_t_end():
    t, xy = _ideal_run()
    xy = xy.copy()
    xy[t < 0.9, 1] += 5.0  # wild before the command
    xy[t > 3.0] += 7.0  # wild after t_end
    assert M.pushout_max_m(t, xy, 1.0, TURN, t_end=3.0) == pytest.approx(0.0, abs=1e-9)


def test_distance_to_ray_perpendicular_and_behind():
    d = M.distance_to_ray([[1.0, 2.0], [-3.0, 4.0]], [0.0, 0.0], 0.0)
    np.testing.assert_allclose(d, [2.0, 5.0])


# -------------------------------------------------------------------------------------- t90, heading
def _yaw_ramp(rate_rad_s, t_cmd=1.0, target=TURN, t_end=5.0, dt=0.01):
    t = np.arange(0.0, t_end + 1e-9, dt)
    yaw = np.clip((t - t_cmd) * rate_rad_s, 0.0, target)
    return t, yaw


def test_t90_linear_ramp():
    # constant yaw rate 3 rad/s: 90 % of 135 deg takes 0.9 * 2.356 / 3 s
    t, yaw = _yaw_ramp(3.0)
    assert M.t90_s(t, yaw, 1.0, TURN) == pytest.approx(0.9 * TURN / 3.0, abs=1e-6)


def test_t90_measured_from_yaw_at_command_and_through_the_wrap():
    # start at yaw 100 deg, target 235 deg = -125 deg (wrapped): the change is +135 deg across +-180
    t = np.arange(0.0, 4.0, 0.01)
    y0 = math.radians(100.0)
    yaw_u = y0 + np.clip((t - 1.0) * 2.0, 0.0, TURN)
    assert M.t90_s(t, M.wrap_angle(yaw_u), 1.0, float(M.wrap_angle(y0 + TURN))) == pytest.approx(
        0.9 * TURN / 2.0, abs=1e-6)


def test_t90_nan_when_never_reached():
    t, yaw = _yaw_ramp(3.0, target=math.radians(100.0))  # stalls at 100 of 135 deg (74 %)
    assert math.isnan(M.t90_s(t, yaw, 1.0, TURN))


def test_heading_err_2s():
    t, yaw = _yaw_ramp(3.0, target=math.radians(125.0))  # settles 10 deg short
    assert M.heading_err_2s_deg(t, yaw, 1.0, TURN) == pytest.approx(10.0, abs=1e-6)
    t, yaw = _yaw_ramp(3.0)
    assert M.heading_err_2s_deg(t, yaw, 1.0, TURN) == pytest.approx(0.0, abs=1e-6)
    assert math.isnan(M.heading_err_2s_deg(t, yaw, 4.0, TURN))  # recording ends 1 s after


# -------------------------------------------------------------------------------------------- aerial
def test_tilt_from_body_z():
    a = np.radians([0.0, 90.0, 120.0])
    body_z = np.stack([np.zeros(3), -np.sin(a), np.cos(a)], axis=1)  # roll about x by a
    np.testing.assert_allclose(M.tilt_from_body_z(body_z), a, atol=1e-12)


def test_max_rotation_known_curve():
    # tilt from 120 deg rotates toward upright by 50 deg, then tips back by 10 deg in the window
    t = np.arange(0.0, 1.0, 0.005)
    tilt_deg = 120.0 - 50.0 * np.sin(np.clip(t / 0.3, 0, 1) * math.pi / 2) + 10.0 * np.clip(t - 0.3, 0, None) / 0.2
    assert M.max_rotation_deg(t, np.radians(tilt_deg)) == pytest.approx(50.0, abs=1e-6)


def test_max_rotation_only_counts_the_first_half_second():
    t = np.arange(0.0, 1.0, 0.01)
    tilt_deg = 90.0 - 100.0 * t  # 10 deg per 0.1 s, all the way
    assert M.max_rotation_deg(t, np.radians(tilt_deg)) == pytest.approx(50.0, abs=1e-6)


def test_max_rotation_zero_when_tilting_away():
    t = np.arange(0.0, 1.0, 0.01)
    assert M.max_rotation_deg(t, np.radians(90.0 + 20.0 * t)) == pytest.approx(0.0, abs=1e-12)


def _landing(t_td=0.6, nonfoot_at=None, final_tilt_deg=5.0, t_end=3.0, dt=0.01):
    t = np.arange(0.0, t_end, dt)
    feet = np.zeros((t.size, 4), bool)
    feet[t >= t_td] = True
    nonfoot = np.zeros(t.size, bool)
    if nonfoot_at is not None:
        nonfoot[np.argmin(abs(t - nonfoot_at))] = True
    tilt = np.radians(np.where(t < t_td, 100.0, final_tilt_deg))
    return t, tilt, feet, nonfoot


def test_landing_success_cases():
    assert M.landing_success(*_landing())
    assert not M.landing_success(*_landing(final_tilt_deg=35.0))  # lands but not upright
    assert not M.landing_success(*_landing(nonfoot_at=1.5))  # a knee/trunk touches after landing
    assert M.landing_success(*_landing(nonfoot_at=2.8))  # ... later than 2 s after touch-down: allowed
    assert not M.landing_success(*_landing(t_td=1.2))  # recording ends 1.8 s after touch-down
    t, tilt, feet, nonfoot = _landing()
    assert not M.landing_success(t, tilt, np.zeros_like(feet), nonfoot)  # never touches down
    nonfoot2 = nonfoot.copy()
    nonfoot2[np.argmin(abs(t - 0.6))] = True  # first contact is the trunk, not a foot
    assert not M.landing_success(t, tilt, feet, nonfoot2)
    assert M.touchdown_index(feet, nonfoot) == int(np.argmin(abs(t - 0.6)))


# ------------------------------------------------------------------------------------------- balance
def test_survived_window():
    t = np.arange(0.0, 6.0, 0.02)
    fell = np.zeros(t.size, bool)
    assert M.survived(t, fell, t_impulse=2.0)
    fell[np.argmin(abs(t - 4.9))] = True
    assert not M.survived(t, fell, t_impulse=2.0)  # falls 2.9 s after the impulse
    assert M.survived(t, fell, t_impulse=1.95) is False  # window ends at 4.95 s
    assert M.survived(t, fell, t_impulse=1.8) is True  # window ends at 4.8 s, before the fall
    assert M.survived(t, fell, t_impulse=1.0)  # falls 3.9 s after: outside the 3 s window
    fell[:] = False
    fell[10] = True  # falls at 0.2 s, before the impulse at 2 s
    assert M.survived(t, fell, t_impulse=2.0)
    assert not M.survived(t, fell, t_impulse=2.0, t_start=0.0)
    with pytest.raises(ValueError, match="before impulse"):
        M.survived(t, fell, t_impulse=4.0)


def test_survival_rates_and_training_region():
    J = np.array([[0, 30, 0], [0, 0, 50], [0, 60, 80], [0, 70, 0], [100, 0, 0], [0, 0, -40]], float)
    s = np.array([True, True, False, True, False, True])
    np.testing.assert_array_equal(M.in_training_region(J), [False, True, True, True, True, False])
    assert M.survival_rate(s) == pytest.approx(4 / 6)
    assert M.survival_rate_in_training_region(J, s) == pytest.approx(2 / 4)
    assert M.survival_rate_in_training_region(J, s, (60.0, 70.0)) == pytest.approx(1.0)
    assert math.isnan(M.survival_rate_in_training_region(J, s, (200.0, 300.0)))
    # |J| = 30, 50, 100, 70, 100, 40 → bands 25-50: {30, 40}; 50-75: {50, 70}; 75-100: {100, 100} (top edge)
    assert M.survival_by_magnitude(J, s) == {"25-50": 1.0, "50-75": 1.0, "75-100": 0.0}
    assert M.survival_by_magnitude(J, s, band_Ns=50.0) == {"0-50": 1.0, "50-100": pytest.approx(1 / 4 * 2)}
    assert M.survival_by_magnitude(np.zeros((0, 3)), []) == {}
    with pytest.raises(ValueError, match="survival flags"):
        M.survival_by_magnitude(J, s[:2])


def test_interp_refuses_extrapolation():
    with pytest.raises(ValueError, match="outside"):
        M.interp_at([0.0, 1.0], [0.0, 1.0], 1.5)


def test_turn_trace_that_fell_before_the_command_has_no_ideal_path():
    import math

    from tailwarp.eval.records import TurnTrace

    t = np.arange(0, 0.35, 0.02)
    tr = TurnTrace(speed_mps=4.5, t=t, xy=np.zeros((len(t), 2)), yaw=np.zeros(len(t)), t_cmd=3.0,
                   heading_before_rad=0.0, heading_after_rad=math.radians(135), fell_at_s=0.34)
    assert all(math.isnan(v) for v in tr.metrics().values())
    rows = tr.sampled()
    assert np.isnan(rows["ideal_x"]).all() and len(rows["t"]) == len(rows["x"]) > 0


def test_speed_before_the_command():
    t = np.linspace(0.0, 2.0, 201)
    xy = np.stack([3.0 * t, np.zeros_like(t)], axis=1)  # 3 m/s along x
    xy[t > 1.0] = xy[t > 1.0] * 0  # what happens after the command does not count
    assert M.speed_before_mps(t, xy, 1.0) == pytest.approx(3.0, rel=1e-6)
    assert M.speed_before_mps(t, xy, 1.0, window_s=0.25) == pytest.approx(3.0, rel=1e-6)
    slow = np.stack([np.where(t < 0.75, 3.0 * t, 2.25 + 1.0 * (t - 0.75)), np.zeros_like(t)], axis=1)
    assert M.speed_before_mps(t, slow, 1.0) == pytest.approx((0.75 + 0.25) / 0.5)  # 0.25 s at 3, 0.25 s at 1 m/s
    assert math.isnan(M.speed_before_mps(t, xy, 0.3))   # the window starts before the recording
    assert math.isnan(M.speed_before_mps(t, xy, 2.5))   # the recording ends before the command
