"""scripts/diagnose_turn_reward.py: the turn's reward against its push-out, episode by episode."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import torch
from envtools import load_script, make_small_env

REPO = Path(__file__).resolve().parents[1]
tr = load_script("diagnose_turn_reward")
ZOO = REPO / "runs" / "zoo" / "turn-none"


def test_spearman_ranks():
    x = [0.1, 0.5, 0.2, 0.9]
    assert tr.spearman(x, [1, 5, 2, 9]) == pytest.approx(1.0)
    assert tr.spearman(x, [-1, -50, -2, -900]) == pytest.approx(-1.0)
    assert math.isnan(tr.spearman(x, [3, 3, 3, 3])) and math.isnan(tr.spearman([1, 2], [2, 1]))


def test_step_reward_is_what_the_env_pays():
    """Rebuilt from the reward manager's per-term k·f, the reward equals env.step's (no termination fired)."""
    env = make_small_env("task=turn", "robot=none", "stage=2", "num_envs=4")
    try:
        m = env.rewards
        gen = torch.Generator().manual_seed(0)
        for _ in range(3):
            _, reward, dones, _ = env.step(0.3 * torch.randn(4, env.num_actions, generator=gen))
            rebuilt = tr.step_reward(m.last_values.numpy(), m.objective.numpy(), m.reward_factor,
                                     m.combine == "multiplicative")
            ok = ~dones.bool().numpy()
            assert ok.any()
            np.testing.assert_allclose(rebuilt[ok], reward.numpy()[ok], rtol=1e-5, atol=1e-6)
        # and the additive form is r_pos + factor · r_neg
        w = np.array([[2.0, 1.0, -3.0]])
        assert tr.step_reward(w, np.array([True, True, False]), 0.02, False)[0] == pytest.approx(3.0 - 0.06)
        assert tr.step_reward(w, np.array([True, True, False]), 0.02, True)[0] == pytest.approx(3.0 * math.exp(-0.06))
    finally:
        env.close()


@pytest.mark.skipif(not (ZOO / "policy.pt").is_file(), reason="no shipped turn-none policy")
def test_measure_a_shipped_policy():
    with pytest.raises(SystemExit, match=r"--set task\.nope=1: expected KEY=VALUE"):
        tr.measure(ZOO, 3.0, 1, 2.0, ("task.nope=1",))
    row = tr.measure(ZOO, 3.0, 2, 2.0)
    n = row["episodes"] - row["falls"]
    assert row["episodes"] == 2 and len(row["pushout_m"]) == len(row["reward"]) == n
    assert row["checkpoint"] == str(ZOO)
    assert set(row["terms"]) == {"lin_vel", "heading", "yaw_rate", "air_time"}  # the objective terms only
    for i in range(n):
        objective = sum(row["terms"][k][i] for k in row["terms"])
        assert 0 < row["reward"][i] <= objective + 1e-6  # r_pos · exp(0.02 r_neg) with r_neg <= 0
        assert row["reward"][i] < row["rollout_reward"][i]  # the window is part of the rollout
        assert 0.3 < row["pushout_m"][i] < 3.0
        assert 0.2 < row["turn_section_s"][i] < 2.0 and 1.0 < row["turn_yaw_rate"][i] < 8.0  # a real 135° turn
        assert 0 < row["path_turned_deg"][i] < 180 and 0 < row["speed_at_section_end_mps"][i] < 4.0  # the path follows
        assert 0.2 < row["decel_frac"][i] < 1.2 and 0.2 < row["mean_frac"][i] < 1.5 and 0 <= row["onset_s"][i] < 0.5
    # rescoring: the same turns (the policy does not see the reward), one more term, lin_vel's turn part moved to it
    with pytest.raises(SystemExit, match=r"or \+KEY=VALUE with KEY not one of them"):
        tr.measure(ZOO, 3.0, 1, 2.0, ("+task.rewards.objective.lin_vel.k=1",))
    wide = tr.measure(ZOO, 3.0, 2, 2.0, ("task.rewards.objective.lin_vel.k={run: 2.0, turn: 0.0}",
                                         "+task.rewards.objective.lin_vel_turn={fn: lin_vel_tracking, k: {run: 0.0, turn: 2.0},"
                                         " params: {scale: 0.1}}"))
    assert set(wide["terms"]) == {"lin_vel", "lin_vel_turn", "heading", "yaw_rate", "air_time"}
    np.testing.assert_allclose(wide["pushout_m"], row["pushout_m"])
    assert all(a < b for a, b in zip(wide["terms"]["lin_vel"], row["terms"]["lin_vel"]))  # its turn-section share gone


def test_landscape_of_the_yaw_terms():
    """The idealised constant-rate turn: with the saturating form the yaw terms pay no more for turning
    faster than ~3 rad/s; with the clipped one they pay more up to ~6 rad/s."""
    rates = [2.0, 3.0, 4.0, 5.0, 6.0]
    out = tr.landscape(rates)
    total = {form: [out[w]["heading"] + out[w]["yaw_rate"][form] for w in rates] for form in ("saturating", "clipped")}
    assert max(total["saturating"]) == total["saturating"][1] and total["saturating"][-1] < total["saturating"][1]
    assert all(b > a for a, b in zip(total["clipped"], total["clipped"][1:]))
    assert out[2.0]["yaw_rate"]["clipped"] == 0.0 and out[2.0]["yaw_rate"]["paper"] < 0  # below ln(4)/0.5 rad/s
    assert out[3.0]["turn_s"] == pytest.approx(math.radians(135) / 3.0)
    # the heading term over the 2 s window: at most 100 steps x k_phi 4.5
    assert all(0 < out[w]["heading"] < 450 for w in rates)


def test_bad_arguments_are_named(tmp_path):
    with pytest.raises(SystemExit, match="no such checkpoint"):
        tr.main([str(tmp_path / "missing.pt")])
    with pytest.raises(SystemExit, match="2 names for 1 checkpoints"):
        tr.main([str(tmp_path), "--labels", "a", "b"])


def test_path_at_reads_the_velocity_direction_not_the_body_yaw():
    """A base running 4 m/s along +x, then on a left circle of radius 2 m from t = 1 s: by t the path has
    turned (t − 1)·v/r rad whatever the body's yaw says; a right turn command reads the same arc as negative."""
    from types import SimpleNamespace

    v, r = 4.0, 2.0
    t = np.arange(0.0, 2.0, 0.005)
    s = np.clip(t - 1.0, 0.0, None) * v / r  # angle along the arc
    x = np.where(t < 1.0, v * (t - 1.0), r * np.sin(s))
    y = np.where(t < 1.0, 0.0, r * (1.0 - np.cos(s)))
    trace = SimpleNamespace(t=t, xy=np.stack([x, y], 1), t_cmd=1.0, yaw=np.zeros_like(t),
                            heading_before_rad=0.0, heading_after_rad=math.radians(135))
    turned, speed = tr.path_at(trace, 1.5)
    # the mean velocity over the 0.1 s before t_end points along the chord: (t_end − 0.05 − 1)·v/r rad
    assert turned == pytest.approx(math.degrees(0.45 * v / r), abs=0.5)
    assert speed == pytest.approx(v, rel=0.01)
    trace.heading_after_rad = -math.radians(135)
    assert tr.path_at(trace, 1.5)[0] == pytest.approx(-turned)
    assert tr.path_at(trace, 1.0)[0] == pytest.approx(0.0, abs=1e-9)  # nothing turned at the command


def test_friction_use_reads_the_deceleration_and_its_onset_from_the_path():
    """A base at 4 m/s along +x brakes straight at 6 m/s² from `delay` s after the command (t = 1 s) to a
    stop. Behind the 135° line every point counts its distance to the corner, so the push-out is
    4·delay + 4²/12 m; the straight-stop deceleration that ends as far out is then 6 m/s² only without a
    delay, the onset is the delay (within the 0.1 s smoothing), and the mean acceleration up to the stop
    is 6 m/s² over the braking, less over the delay."""
    from types import SimpleNamespace

    v, a, mu, g = 4.0, 6.0, 0.8, 9.81
    t = np.arange(0.0, 3.0, 0.002)
    for delay in (0.0, 0.2):
        tb = np.clip(t - 1.0 - delay, 0.0, v / a)  # time spent braking
        x = np.where(t < 1.0 + delay, v * (t - 1.0), v * delay + v * tb - 0.5 * a * tb ** 2)
        trace = SimpleNamespace(t=t, xy=np.stack([x, np.zeros_like(t)], 1), t_cmd=1.0, yaw=np.zeros_like(t),
                                heading_before_rad=0.0, heading_after_rad=math.radians(135))
        got = tr.friction_use(trace, mu, g)
        push = v * delay + v ** 2 / (2 * a)
        assert got["decel_frac"] == pytest.approx(v ** 2 / (2 * push) / (mu * g), rel=0.01)
        assert got["onset_s"] == pytest.approx(delay, abs=0.06)
        braking = (v / a) / (v / a + delay)  # the share of the time to the stop spent braking
        assert got["mean_frac"] == pytest.approx(braking * a / (mu * g), rel=0.1)


def test_from_json_pools_earlier_rows_without_measuring(tmp_path, capsys):
    """--from-json prints the tables for rows earlier --out files hold, pooled over files, listing only
    the objective terms every row has; a missing file and a wrong label count are named."""
    def row(label, push, extra_term):
        n = len(push)
        terms = {"heading": [1.0] * n, **({"path_heading": [2.0] * n} if extra_term else {})}
        return {"checkpoint": "gone/model_1.pt", "label": label, "speed_mps": 4.5, "episodes": n, "falls": 0,
                "pushout_m": push, "reward": [10.0 - p for p in push], "rollout_reward": [50.0] * n, "rollout_s": 6.0,
                "turn_section_s": [0.8] * n, "turn_yaw_rate": [2.5 + 0.1 * i for i in range(n)],
                "path_turned_deg": [90.0] * n, "speed_at_section_end_mps": [1.0] * n, "decel_frac": [0.7] * n,
                "onset_s": [0.1] * n, "mean_frac": [0.8 - 0.1 * p for p in push], "terms": terms}
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    a.write_text(json.dumps([row("first", [1.6, 1.7, 1.8], False)]))
    b.write_text(json.dumps([row("second", [1.9, 2.0, 2.1], True)]))
    tr.main(["--from-json", str(a), str(b), "--labels", "x", "y"])
    out = capsys.readouterr().out
    assert "| x | 0/3 | 1.70 |" in out and "| y | 0/3 | 2.00 |" in out
    assert "path_heading" not in out  # the second row has it, the first does not
    assert "Mean |a| / mu·g to the push-out against push-out: Spearman -1.00 over the checkpoints" not in out  # 2 < 3
    assert "-1.00 over the episodes" in out  # mean_frac falls as push-out grows, over all 6 episodes
    with pytest.raises(SystemExit, match="no such file"):
        tr.main(["--from-json", str(tmp_path / "nope.json")])
    with pytest.raises(SystemExit, match="measures nothing"):
        tr.main(["--from-json", str(a), "--set", "task.x=1"])
    with pytest.raises(SystemExit, match="3 names for 2 checkpoints"):
        tr.main(["--from-json", str(a), str(b), "--labels", "p", "q", "r"])
