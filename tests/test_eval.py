"""Evaluation outputs: metrics.json keys, CSV columns, results.md and figures, from synthetic records
(no simulator), and mode=eval end to end on a freshly initialised policy (needs tailwarp.env)."""

import csv
import json
import math

import numpy as np
import pytest

from tailwarp.eval import metrics as M
from tailwarp.eval.figures import write_figure
from tailwarp.eval.records import AerialTrace, BalancePoint, EvalRecord, TurnTrace
from tailwarp.eval.results import metrics_dict, results_markdown, write_csvs, write_metrics_json, write_results_md

TURN = math.radians(135.0)


def _turn_record(robot="widowx", offset=0.0):
    traces = []
    for v in (3.0, 3.5, 4.0, 4.5):
        t = np.arange(0.0, 5.0 + 1e-9, 0.02)
        xy = M.ideal_turn_path(t, 2.0, (2.0 * v, 0.0), v, 0.0, TURN)
        xy[t > 2.5] += offset * np.array([math.sin(TURN), -math.cos(TURN)])
        yaw = np.clip((t - 2.0) * 4.0, 0.0, TURN)
        traces.append(TurnTrace(v, t, xy, yaw, 2.0, 0.0, TURN))
    return EvalRecord("turn", robot, f"/runs/{robot}/model_10.pt", robot, turn=traces)


def _aerial_record(robot="viperx", rotate_deg=40.0):
    traces = []
    for h in (1.5, 1.75, 2.0, 2.25):
        for a in (90.0, 105.0, 120.0):
            t = np.arange(0.0, 3.0, 0.01)
            tilt = np.radians(np.maximum(a - rotate_deg * np.clip(t / 0.3, 0, 1), 0.0))
            t_td = math.sqrt(2 * h / 9.81)
            feet = np.repeat((t >= t_td)[:, None], 4, axis=1)
            tilt = np.where(t >= t_td, 0.05, tilt)
            traces.append(AerialTrace(h, a, t, tilt, feet, np.zeros(t.size, bool)))
    return EvalRecord("aerial", robot, None, robot, aerial=traces)


def _balance_record(robot="none"):
    pts = []
    for y in (-100.0, -50.0, 0.0, 50.0, 100.0):
        for z in (-100.0, -50.0, 0.0, 50.0, 100.0):
            if math.hypot(y, z) <= 100.0 + 1e-9:
                # |y| = 100: fell at 1.0 s, before the push at 2.5 s; other losses fell after it; survivors never
                fell = 1.0 if abs(y) == 100.0 else (3.0 if abs(y) >= 75.0 else None)
                speed = None if fell == 1.0 else 0.9 + 0.001 * (y + z)  # walked until the push unless it fell first
                pts.append(BalancePoint((0.0, y, z), survived=abs(y) < 75.0, t_impulse_s=2.5, fell_at_s=fell,
                                        speed_before_mps=speed))
    pts.append(BalancePoint((100.0, 0.0, 0.0), survived=True))
    return EvalRecord("balance", robot, "/c.pt", robot, balance=pts)


def test_turn_metrics_json_keys_and_values(tmp_path):
    rec = _turn_record(offset=0.5)
    p = write_metrics_json(rec, tmp_path)
    m = json.loads(p.read_text())
    assert set(m) == {"task", "robot", "checkpoint", "speeds"}
    assert set(m["speeds"]) == {"3.0", "3.5", "4.0", "4.5"}
    for key, v in m["speeds"].items():
        assert set(v) == {"pushout_max_m", "t90_s", "heading_err_2s_deg", "speed_at_cmd_mps"}
        assert v["speed_at_cmd_mps"] == pytest.approx(float(key), rel=1e-6)  # it ran the commanded speed
        assert v["pushout_max_m"] == pytest.approx(0.5, abs=1e-9)
        assert v["t90_s"] == pytest.approx(0.9 * TURN / 4.0, abs=1e-6)
        assert v["heading_err_2s_deg"] == pytest.approx(0.0, abs=1e-6)


def test_turn_repeats_are_summarised_and_the_first_episode_stays_the_table(tmp_path):
    """eval.turn.repeats: `speeds` (and CSVs, figure) keep episode 0; `repeats` counts falls and takes
    the median push-out of the episodes that did not fall."""
    import dataclasses

    base = _turn_record(offset=0.5)
    extra = []
    for tr in base.turn:  # episode 1: pushed out 1.5 m; episode 2: fell 0.1 s after the command
        t1 = dataclasses.replace(tr, repeat=1, xy=tr.xy + (tr.t > 2.5)[:, None] * np.array([math.sin(TURN), -math.cos(TURN)]))
        k = int(np.searchsorted(tr.t, 2.1))
        t2 = dataclasses.replace(tr, repeat=2, t=tr.t[:k + 1], xy=tr.xy[:k + 1], yaw=tr.yaw[:k + 1], fell_at_s=float(tr.t[k]))
        extra += [t1, t2]
    rec = dataclasses.replace(base, turn=base.turn + extra)
    m = json.loads(write_metrics_json(rec, tmp_path).read_text())
    assert set(m) == {"task", "robot", "checkpoint", "speeds", "repeats"}
    assert m["speeds"]["4.5"]["pushout_max_m"] == pytest.approx(0.5, abs=1e-9)  # episode 0 only
    r = m["repeats"]["4.5"]
    assert (r["episodes"], r["fell"], r["fell_before_command"], r["completed"]) == (3, 1, 0, 2)
    assert r["pushout_max_m_median_completed"] == pytest.approx(1.0, abs=1e-9)  # median of 0.5 and 1.5
    assert len(r["pushout_max_m_each"]) == 3
    assert r["fell_each"] == [False, False, True]
    assert r["speed_at_cmd_mps_each"] == pytest.approx([4.5] * 3, rel=1e-6)
    # all three ran the same run-up (the synthetic record's speed) before the command
    assert r["speed_at_cmd_mps_median"] == pytest.approx(m["speeds"]["4.5"]["speed_at_cmd_mps"])
    assert r["speed_at_cmd_mps_median"] == pytest.approx(4.5, rel=1e-6)
    assert len(write_csvs(rec, tmp_path)) == 4  # one per speed, as without repeats
    md = write_results_md([rec], tmp_path).read_text()
    assert "Over 3 episodes per speed" in md and "1/3 / 1.00" in md


def test_turn_csv_columns_and_sampling(tmp_path):
    rec = _turn_record()
    paths = write_csvs(rec, tmp_path)
    assert sorted(p.name for p in paths) == ["turn_3.0.csv", "turn_3.5.csv", "turn_4.0.csv", "turn_4.5.csv"]
    with open(tmp_path / "turn_4.5.csv") as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0]) == ["t", "x", "y", "yaw", "ideal_x", "ideal_y"]
    t = np.array([float(r["t"]) for r in rows])
    np.testing.assert_allclose(np.diff(t), 0.05, atol=1e-6)  # every 0.05 s
    assert t[0] == pytest.approx(-1.0) and t[-1] == pytest.approx(3.0)  # 1 s before to the end
    # the path follows the ideal exactly here
    for r in rows:
        assert float(r["x"]) == pytest.approx(float(r["ideal_x"]), abs=1e-4)


def test_aerial_metrics(tmp_path):
    m = json.loads(write_metrics_json(_aerial_record(rotate_deg=40.0), tmp_path).read_text())
    assert set(m) == {"task", "robot", "checkpoint", "grid", "success_rate", "max_rotation_deg_0_5s"}
    assert len(m["grid"]) == 12
    assert set(m["grid"][0]) == {"height_m", "angle_deg", "success", "max_rotation_deg_0_5s"}
    assert m["success_rate"] == 1.0
    # every drop lands after 0.5 s, so the rotation in the first 0.5 s is the 40 deg of the ramp
    assert m["max_rotation_deg_0_5s"] == pytest.approx(40.0, abs=1e-6)
    write_csvs(_aerial_record(), tmp_path)
    assert (tmp_path / "aerial_tilt.csv").read_text().startswith("height_m,angle_deg,t,tilt_deg")


def test_balance_metrics(tmp_path):
    rec = _balance_record()
    m = json.loads(write_metrics_json(rec, tmp_path).read_text())
    assert set(m) == {"task", "robot", "checkpoint", "grid", "survival_rate", "survival_rate_in_training_region",
                      "survival_by_magnitude", "fell_before_impulse_rate", "speed_before_impulse_mps_median"}
    walked = [p.speed_before_mps for p in rec.balance if p.speed_before_mps is not None]
    assert m["speed_before_impulse_mps_median"] == pytest.approx(np.median(walked))  # falls first and unrecorded left out
    assert f"| {np.median(walked):.2f} |" in results_markdown([rec])
    assert set(m["grid"][0]) == {"impulse_Ns", "survived"}
    before = [abs(p.impulse_Ns[1]) == 100.0 for p in rec.balance]  # the points the record fell before the push
    assert m["fell_before_impulse_rate"] == pytest.approx(np.mean(before)) and 0 < m["fell_before_impulse_rate"] < 1
    s = np.array([g["survived"] for g in m["grid"]])
    J = np.array([g["impulse_Ns"] for g in m["grid"]])
    assert m["survival_rate"] == pytest.approx(s.mean())
    inside = (np.linalg.norm(J, axis=1) >= 50) & (np.linalg.norm(J, axis=1) <= 100)
    assert m["survival_rate_in_training_region"] == pytest.approx(s[inside].mean())
    assert m["survival_rate_in_training_region"] < m["survival_rate"]  # the origin (survived) is outside
    low = np.linalg.norm(J, axis=1) < 25
    assert m["survival_by_magnitude"]["0-25"] == pytest.approx(s[low].mean())
    assert "Survival by impulse magnitude" in results_markdown([rec])


def test_nan_written_as_null(tmp_path):
    rec = _turn_record()
    rec.turn[0].yaw = np.zeros_like(rec.turn[0].yaw)  # never turns: t90 undefined
    m = json.loads(write_metrics_json(rec, tmp_path).read_text())
    assert m["speeds"]["3.0"]["t90_s"] is None
    assert metrics_dict(rec)["speeds"]["3.0"]["heading_err_2s_deg"] == pytest.approx(135.0)


@pytest.mark.parametrize("make,name", [(_turn_record, "turn_trajectories.png"),
                                       (_aerial_record, "aerial_rotation.png"),
                                       (_balance_record, "balance_survival.png")])
def test_figures_several_checkpoints_on_one_figure(tmp_path, make, name):
    import matplotlib.image as mpimg

    recs = [make(robot=r) for r in ("none", "widowx", "viperx")]
    p = write_figure(recs, tmp_path)
    assert p.name == name and p.stat().st_size > 10_000
    img = mpimg.imread(p)
    assert img.ndim == 3 and img.shape[0] > 200
    md = write_results_md(recs, tmp_path).read_text()
    for r in recs:
        assert f"| {r.label} | {r.robot} |" in md


def test_results_md_has_paper_numbers(tmp_path):
    md = write_results_md([_turn_record("none"), _turn_record("widowx", offset=1.0)], tmp_path).read_text()
    assert "| 1.74 |" in md and "| 1.20 |" in md and "| 1.00 |" in md
    md = write_results_md([_aerial_record("none"), _aerial_record("viperx")], tmp_path).read_text()
    assert "| 15 |" in md and "| 65 |" in md
    md = write_results_md([_balance_record("none"), _balance_record("widowx")], tmp_path).read_text()
    assert "71.5%" in md and "81.5%" in md


# ------------------------------------------------------------------------------- mode=eval, end to end
SMALL = {"turn": {"speeds_mps": [3.0, 4.5], "command_time_s": 0.4, "after_s": 2.0},
         "aerial": {"heights_m": [1.5], "angles_deg": [90.0, 120.0], "horizon_s": 2.8},
         "balance": {"grid_step_Ns": 100.0, "impulse_time_s": 0.2, "window_s": 3.0}}
KEYS = {"turn": {"task", "robot", "checkpoint", "speeds"},
        "aerial": {"task", "robot", "checkpoint", "grid", "success_rate", "max_rotation_deg_0_5s"},
        "balance": {"task", "robot", "checkpoint", "grid", "survival_rate", "survival_rate_in_training_region",
                    "survival_by_magnitude", "fell_before_impulse_rate", "speed_before_impulse_mps_median"}}
FILES = {"turn": ["turn_3.0.csv", "turn_4.5.csv", "turn_trajectories.png"],
         "aerial": ["aerial_tilt.csv", "aerial_rotation.png"],
         "balance": ["balance_grid.csv", "balance_survival.png"]}


def fresh_checkpoint(cfg, path):
    """A freshly initialised policy saved as the runner would (layout and robot in infos)."""
    import copy

    from omegaconf import OmegaConf
    from rsl_rl.runners import OnPolicyRunner

    from tailwarp.env import make_env

    env = make_env(cfg, num_envs=1, device="cpu")
    try:
        runner = OnPolicyRunner(env, copy.deepcopy(OmegaConf.to_container(cfg.agent, resolve=True)), log_dir=None,
                                device="cpu")
        path.parent.mkdir(parents=True, exist_ok=True)
        runner.save(str(path), infos={"observation_layout": env.observation_layout(), "robot": cfg.robot.name,
                                      "task": cfg.task.name})
    finally:
        env.close()
    return path


@pytest.mark.parametrize("task", ["turn", "aerial", "balance"])
def test_mode_eval_fresh_policy_writes_every_file(tmp_path, compose_cfg, task):
    from tailwarp.eval import run_eval

    cfg = compose_cfg(f"task={task}", "robot=none", "device=cpu", "mode=eval", f"out={tmp_path / 'eval'}")
    cfg.checkpoint = str(fresh_checkpoint(cfg, tmp_path / "run" / "model_0.pt"))
    out = run_eval(cfg, SMALL)
    assert out == tmp_path / "eval"
    m = json.loads((out / "metrics.json").read_text())
    assert set(m) == KEYS[task]
    assert m["task"] == task and m["robot"] == "none" and m["checkpoint"].endswith("model_0.pt")
    for name in FILES[task]:
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
    md = (out / "results.md").read_text()
    assert f"task `{task}`" in md and "| none | none |" in md
    if task == "turn":
        assert set(m["speeds"]) == {"3.0", "4.5"}
        assert "repeats" not in m  # eval.turn.repeats = 1
        assert all(set(v) == {"pushout_max_m", "t90_s", "heading_err_2s_deg", "speed_at_cmd_mps"}
                   for v in m["speeds"].values())
        with open(out / "turn_4.5.csv") as f:
            assert next(csv.reader(f)) == ["t", "x", "y", "yaw", "ideal_x", "ideal_y"]
    elif task == "aerial":
        assert [(g["height_m"], g["angle_deg"]) for g in m["grid"]] == [(1.5, 90.0), (1.5, 120.0)]
        assert all(set(g) == {"height_m", "angle_deg", "success", "max_rotation_deg_0_5s"} for g in m["grid"])
        # constraint-as-termination rules are off in evaluation; physical failures stay
        assert '"smoothness"' in md and '"torque"' in md
    else:
        assert len(m["grid"]) == 7  # (y, z) in {-100, 0, 100}^2 within |J| <= 100, plus x = +-100
        assert all(set(g) == {"impulse_Ns", "survived"} for g in m["grid"])
        assert 0.0 <= m["survival_rate"] <= 1.0
        assert "impulse_pulse_s" not in md  # the task's own pulse: the records stay as they were
        assert "fall_rules" not in md and "fall_rules" not in m  # the task's own fall rules: likewise


def test_a_balance_evaluation_with_another_pulse_length_says_so(tmp_path, compose_cfg):
    """The paper gives no pulse length; an evaluation run with another one than the task's records it."""
    from tailwarp.eval import run_eval

    cfg = compose_cfg("task=balance", "robot=none", "device=cpu", "mode=eval", f"out={tmp_path / 'eval'}",
                      "task.events.impulse.duration_s=0.3")
    cfg.checkpoint = str(fresh_checkpoint(cfg, tmp_path / "run" / "model_0.pt"))
    out = run_eval(cfg, {"balance": {**SMALL["balance"], "window_s": 0.5}})
    assert '"impulse_pulse_s": 0.3' in (out / "results.md").read_text()
    assert json.loads((out / "metrics.json").read_text())["impulse_pulse_s"] == pytest.approx(0.3)


def test_a_balance_evaluation_with_the_trunk_fall_rule_says_so_and_survives_every_push_the_strict_rule_does(
        tmp_path, compose_cfg):
    """With `task.terminations.body_contact.fn=trunk_ground_contact` a thigh, shank or arm on the floor is no
    longer a fall: the records name the rules, and (deterministic actions, the same start noise) every grid
    point survived under the task's rule is survived under the narrower one."""
    from tailwarp.eval import run_eval

    settings = {"balance": {**SMALL["balance"], "window_s": 1.0}}
    strict = compose_cfg("task=balance", "robot=none", "device=cpu", "mode=eval", f"out={tmp_path / 'strict'}")
    ckpt = str(fresh_checkpoint(strict, tmp_path / "run" / "model_0.pt"))
    strict.checkpoint = ckpt
    narrow = compose_cfg("task=balance", "robot=none", "device=cpu", "mode=eval", f"out={tmp_path / 'trunk'}",
                         "task.terminations.body_contact.fn=trunk_ground_contact")
    narrow.checkpoint = ckpt
    a = json.loads((run_eval(strict, settings) / "metrics.json").read_text())
    b = json.loads((run_eval(narrow, settings) / "metrics.json").read_text())
    assert "fall_rules" not in a
    assert b["fall_rules"] == {"body_contact": "trunk_ground_contact()", "tilt": "tilt_beyond(max_deg=75.0)"}
    assert "not the task's own fall rules" in (tmp_path / "trunk" / "results.md").read_text()
    assert [g["impulse_Ns"] for g in a["grid"]] == [g["impulse_Ns"] for g in b["grid"]]
    assert all(gb["survived"] for ga, gb in zip(a["grid"], b["grid"]) if ga["survived"])


def test_fall_rules_name_every_failure_rule_but_the_time_out():
    from tailwarp.eval.evaluate import fall_rules, task_fall_rules

    assert task_fall_rules("balance") == {"body_contact": "nonfoot_ground_contact()", "tilt": "tilt_beyond(max_deg=75.0)"}
    assert "smoothness" not in task_fall_rules("aerial")  # constraint rules are off in evaluation
    assert fall_rules({"t": {"fn": "episode_time_out", "time_out": True}, "off": None,
                       "low": {"fn": "base_below", "params": {"min_height_m": 0.1}}}) == {"low": "base_below(min_height_m=0.1)"}


def test_the_recorded_pulse_is_the_one_applied():
    from tailwarp.eval.evaluate import applied_pulse_s

    assert applied_pulse_s(0.11, 0.02) == pytest.approx(0.12)  # whole control steps, as the event applies it
    assert applied_pulse_s(0.001, 0.02) == pytest.approx(0.02)  # at least one step
    assert applied_pulse_s(None, 0.02) is None


def test_mode_eval_several_checkpoints_one_figure(tmp_path, compose_cfg):
    from tailwarp.eval import run_eval

    from omegaconf import OmegaConf

    train_cfg = compose_cfg("task=aerial", "robot=none", "device=cpu")
    a = fresh_checkpoint(train_cfg, tmp_path / "runA" / "model_0.pt")
    b = fresh_checkpoint(train_cfg, tmp_path / "runB" / "model_0.pt")
    (tmp_path / "runA" / "config.yaml").write_text(OmegaConf.to_yaml(train_cfg))  # as the runner writes it
    # the command line names another robot: each checkpoint's own robot is used (runA: its run's
    # config.yaml; runB: infos["robot"] -> conf/robot/none.yaml)
    cfg = compose_cfg("task=aerial", "robot=widowx", "device=cpu", "mode=eval", f"out={tmp_path / 'cmp'}")
    cfg.checkpoint = [str(a), str(b)]
    out = run_eval(cfg, {"aerial": {"heights_m": [1.5], "angles_deg": [105.0], "horizon_s": 1.0}})
    subs = sorted(p.name for p in out.iterdir() if p.is_dir())
    assert subs == ["none_runA_model_0", "none_runB_model_0"]
    for s in subs:
        m = json.loads((out / s / "metrics.json").read_text())
        assert set(m) == KEYS["aerial"] and m["robot"] == "none"
    assert (out / "aerial_rotation.png").is_file()
    md = (out / "results.md").read_text()
    assert "none:runA/model_0" in md and "none:runB/model_0" in md


def test_eval_settings_nested_flat_and_unknown():
    from tailwarp.eval.protocols import EvalSettings

    s = EvalSettings.from_mapping({"grid_step_Ns": 25, "turn": {"speeds_mps": [4.5]}, "x_axis": False})
    assert s.balance.grid_step_Ns == 25.0 and s.turn.speeds_mps == (4.5,) and s.balance.x_axis is False
    J = s.balance.impulses()
    assert len(J) == 49 and np.all(np.linalg.norm(J, axis=1) <= 100 + 1e-9) and np.all(J[:, 0] == 0)
    assert EvalSettings().num_scenarios("aerial") == 12 and EvalSettings().num_scenarios("turn") == 4
    with pytest.raises(KeyError, match="grid_stp"):
        EvalSettings.from_mapping({"grid_stp": 1})
    with pytest.raises(KeyError, match="eval.turn.horizon_s"):
        EvalSettings.from_mapping({"turn": {"horizon_s": 1}})


def test_mode_eval_turn_repeats_runs_one_world_per_episode(tmp_path, compose_cfg):
    from tailwarp.eval import run_eval

    cfg = compose_cfg("task=turn", "robot=none", "device=cpu", "mode=eval", f"out={tmp_path / 'eval'}")
    cfg.checkpoint = str(fresh_checkpoint(cfg, tmp_path / "run" / "model_0.pt"))
    out = run_eval(cfg, {"turn": {"speeds_mps": [3.0, 4.5], "repeats": 3, "command_time_s": 0.4, "after_s": 1.0}})
    m = json.loads((out / "metrics.json").read_text())
    assert set(m["speeds"]) == set(m["repeats"]) == {"3.0", "4.5"}
    assert all(r["episodes"] == 3 and r["fell"] + r["completed"] == 3 for r in m["repeats"].values())


def test_eval_actions_sample_is_seeded_and_differs_from_the_mean(tmp_path, compose_cfg):
    """eval.actions=sample draws from the policy's Gaussian: the same seed repeats, the mean differs."""
    from tailwarp.eval import run_eval
    from tailwarp.eval.protocols import EvalSettings

    cfg = compose_cfg("task=aerial", "robot=none", "device=cpu", "mode=eval")
    cfg.checkpoint = str(fresh_checkpoint(cfg, tmp_path / "run" / "model_0.pt"))

    def rotation(actions, name):
        cfg.out = str(tmp_path / name)
        out = run_eval(cfg, {"actions": actions})
        m = json.loads((out / "metrics.json").read_text())
        assert f'"actions": "{actions}"' in (out / "results.md").read_text()
        return [g["max_rotation_deg_0_5s"] for g in m["grid"]]

    a, b, mean = rotation("sample", "a"), rotation("sample", "b"), rotation("mean", "m")
    assert a == b and a != mean
    with pytest.raises(ValueError, match="eval.actions='noisy'"):
        EvalSettings.from_mapping({"actions": "noisy"})


def test_hold_arm_zeroes_the_arm_actions_only():
    import torch
    from types import SimpleNamespace

    from tailwarp.eval.policy import arm_action_columns, arm_held
    from tailwarp.eval.protocols import EvalSettings

    widowx = SimpleNamespace(action_ids=torch.arange(18), arm_ids=torch.arange(12, 18))
    bare = SimpleNamespace(action_ids=torch.arange(12), arm_ids=torch.arange(0))
    locked = SimpleNamespace(action_ids=torch.arange(12), arm_ids=torch.arange(12, 18))  # robot.arm_locked
    assert arm_action_columns(widowx).tolist() == list(range(12, 18))
    assert arm_action_columns(bare).numel() == 0 and arm_action_columns(locked).numel() == 0
    policy = lambda obs: torch.ones(3, 18)  # noqa: E731
    a = arm_held(policy, arm_action_columns(widowx))(None)
    assert a[:, :12].eq(1).all() and a[:, 12:].eq(0).all()
    assert policy(None).eq(1).all()  # the wrapped policy's own output is not changed in place
    assert arm_held(policy, arm_action_columns(bare)) is policy
    assert EvalSettings.from_mapping({"hold_arm": True}).hold_arm is True
    assert EvalSettings.from_mapping({"hold_arm": "false"}).hold_arm is False and EvalSettings().hold_arm is False
    with pytest.raises(ValueError, match="eval.hold_arm='maybe'"):
        EvalSettings.from_mapping({"hold_arm": "maybe"})


@pytest.mark.parametrize("what_if, banner", [("hold_arm", "The arm held at its nominal pose"),
                                              ("freeze_arm", "The arm frozen at the task's event")])
def test_mode_eval_arm_what_ifs_are_recorded_and_change_the_drop(tmp_path, compose_cfg, what_if, banner):
    """eval.hold_arm / eval.freeze_arm on a robot with an arm: results.md says so, and the drop differs from
    the arm in use."""
    from tailwarp.eval import run_eval

    cfg = compose_cfg("task=aerial", "robot=widowx", "device=cpu", "mode=eval")
    cfg.checkpoint = str(fresh_checkpoint(cfg, tmp_path / "run" / "model_0.pt"))
    runs = {}
    for on in (False, True):
        cfg.out = str(tmp_path / f"{what_if}_{on}")
        out = run_eval(cfg, {what_if: on, "aerial": {"heights_m": [1.5], "angles_deg": [90.0]}})
        md = (out / "results.md").read_text()
        assert (banner in md) is on and (f'"{what_if}": true' in md) is on
        runs[on] = (out / "aerial_tilt.csv").read_text()
    assert runs[True] != runs[False]  # the arm's actions changed the drop


def test_freeze_arm_setting_and_its_steps_per_task():
    from types import SimpleNamespace

    from tailwarp.eval.protocols import EvalSettings, command_steps, freeze_steps, impulse_steps

    assert EvalSettings.from_mapping({"freeze_arm": "true"}).freeze_arm is True and EvalSettings().freeze_arm is False
    with pytest.raises(ValueError, match="eval.freeze_arm='yes'"):
        EvalSettings.from_mapping({"freeze_arm": "yes"})
    with pytest.raises(ValueError, match="choose one"):
        EvalSettings.from_mapping({"freeze_arm": True, "hold_arm": True})
    env = SimpleNamespace(dt=0.02)
    s = EvalSettings.from_mapping({"turn": {"speeds_mps": [3.0, 4.5], "repeats": 3, "command_spread_s": 0.4}})
    turn = freeze_steps(env, "turn", s)
    # the step before each world's command; worlds (speed, repeat), a repeat's time the same at every speed
    assert np.array_equal(turn, command_steps(env, s.turn, [0, 1, 2, 0, 1, 2]) - 1)
    assert np.array_equal(turn[:3], turn[3:]) and len(set(turn[:3].tolist())) == 3
    bal = freeze_steps(env, "balance", s)  # the push's own step: its action is chosen before the push
    assert np.array_equal(bal, impulse_steps(env, s.balance, len(s.balance.impulses())))
    aerial = freeze_steps(env, "aerial", s)
    assert len(aerial) == len(s.aerial.heights_m) * len(s.aerial.angles_deg) and not aerial.any()


def test_labels_tell_checkpoints_of_one_robot_apart():
    from pathlib import Path

    from tailwarp.eval.evaluate import _labels

    a = Path("/w/runs_a/turn/widowx/stage2/R/model_2022.pt")
    b = Path("/w/runs_b/turn/widowx/stage2/R/model_2022.pt")
    c = Path("/w/runs_a/turn/widowx/stage2/R/model_1900.pt")
    n = Path("/w/runs/zoo/turn-none/policy.pt")
    assert _labels(["none", "widowx"], [n, a]) == ["none", "widowx"]
    assert _labels(["widowx", "widowx", "none"], [a, c, n]) == ["widowx:R/model_2022", "widowx:R/model_1900", "none"]
    # same run folder name and checkpoint in two run roots: the path's tail up to where they differ
    assert _labels(["widowx", "widowx"], [a, b]) == ["widowx:runs_a/turn/widowx/stage2/R/model_2022",
                                                     "widowx:runs_b/turn/widowx/stage2/R/model_2022"]
    # the same file twice: numbered, every one of them
    assert _labels(["widowx"] * 3, [a, a, c]) == ["widowx:R/model_2022#1", "widowx:R/model_2022#2", "widowx:R/model_1900"]


def test_turn_command_spread_draws_each_worlds_command_time_the_same_for_every_run():
    """eval.turn.command_spread_s: each world's command at command_time_s + U(0, spread), rounded to a
    control step, from spread_seed; 0 keeps them all at command_time_s; a negative spread is refused."""
    from types import SimpleNamespace

    from tailwarp.eval.protocols import TurnSettings, command_steps

    env = SimpleNamespace(dt=0.02)
    assert command_steps(env, TurnSettings(), range(5)).tolist() == [150] * 5
    spread = TurnSettings(command_spread_s=0.4)
    a = command_steps(env, spread, range(64))
    assert a.min() >= 150 and a.max() <= 170 and len(set(a.tolist())) > 10  # spread over a stride, not one phase
    assert a.tolist() == command_steps(env, spread, range(64)).tolist()  # seeded
    assert a.tolist() != command_steps(env, TurnSettings(command_spread_s=0.4, spread_seed=1), range(64)).tolist()
    two_speeds = command_steps(env, spread, [k for _ in range(2) for k in range(32)])  # worlds = (speed, repeat)
    assert two_speeds[:32].tolist() == two_speeds[32:].tolist() == a[:32].tolist()  # repeat k: one time at every speed
    with pytest.raises(ValueError, match="command_spread_s must be >= 0"):
        command_steps(env, TurnSettings(command_spread_s=-0.1), range(2))


def test_mode_eval_turn_with_a_command_spread_runs_and_records_the_spread(tmp_path, compose_cfg):
    from tailwarp.eval import run_eval

    cfg = compose_cfg("task=turn", "robot=none", "device=cpu", "mode=eval", f"out={tmp_path / 'eval'}")
    cfg.checkpoint = str(fresh_checkpoint(cfg, tmp_path / "run" / "model_0.pt"))
    out = run_eval(cfg, {"turn": {"speeds_mps": [3.0], "repeats": 4, "command_time_s": 0.4, "after_s": 1.0,
                                 "command_spread_s": 0.3}})
    m = json.loads((out / "metrics.json").read_text())
    assert m["repeats"]["3.0"]["episodes"] == 4
    assert '"command_spread_s": 0.3' in (out / "results.md").read_text()


def test_balance_impulse_spread_draws_each_grid_points_time_the_same_for_every_run():
    """eval.balance.impulse_spread_s: each grid point's push at impulse_time_s + U(0, spread), rounded to a
    control step, from impulse_spread_seed; 0 keeps them all at impulse_time_s; negative is refused."""
    from types import SimpleNamespace

    from tailwarp.eval.protocols import BalanceSettings, EvalSettings, impulse_steps

    env = SimpleNamespace(dt=0.02)
    assert impulse_steps(env, BalanceSettings(), 5).tolist() == [125] * 5
    spread = BalanceSettings(impulse_spread_s=0.4)
    a = impulse_steps(env, spread, 300)
    assert a.min() >= 125 and a.max() <= 145 and len(set(a.tolist())) > 15
    assert a.tolist() == impulse_steps(env, spread, 300).tolist()  # seeded: the same for every checkpoint
    assert a.tolist() != impulse_steps(env, BalanceSettings(impulse_spread_s=0.4, impulse_spread_seed=1), 300).tolist()
    with pytest.raises(ValueError, match="impulse_spread_s must be >= 0"):
        impulse_steps(env, BalanceSettings(impulse_spread_s=-0.1), 2)
    # a flat override names its protocol unambiguously (the turn has its own spread_seed)
    assert EvalSettings.from_mapping({"impulse_spread_s": 0.3}).balance.impulse_spread_s == 0.3


def test_mode_eval_balance_with_an_impulse_spread_pushes_each_world_at_its_own_time(tmp_path, compose_cfg):
    import torch

    from tailwarp.env import make_env
    from tailwarp.eval import run_eval
    from tailwarp.eval.protocols import BalanceSettings, eval_task_config, impulse_steps, run_balance

    cfg = compose_cfg("task=balance", "robot=none", "device=cpu", "mode=eval", f"out={tmp_path / 'eval'}")
    s = BalanceSettings(grid_step_Ns=50.0, impulse_time_s=0.6, window_s=0.5, impulse_spread_s=0.3)
    env = make_env(eval_task_config(cfg)[0], num_envs=len(s.impulses()))
    try:
        points, _ = run_balance(env, lambda obs: torch.zeros(env.num_envs, env.num_actions), s)
        want = impulse_steps(env, s, len(points)) * env.dt
        assert [p.t_impulse_s for p in points] == pytest.approx(want.tolist()) and len(set(want.tolist())) > 1
        # zero actions hold the nominal pose: the robot stands, so it "walked" ~0 m/s before its push
        walked = [p.speed_before_mps for p in points if p.fell_at_s is None or p.fell_at_s > p.t_impulse_s]
        assert walked and all(v is not None and 0.0 <= v < 0.2 for v in walked)
    finally:
        env.close()
    cfg.checkpoint = str(fresh_checkpoint(cfg, tmp_path / "run" / "model_0.pt"))
    out = run_eval(cfg, {"balance": {"grid_step_Ns": 50.0, "impulse_time_s": 0.3, "window_s": 0.5, "impulse_spread_s": 0.3}})
    m = json.loads((out / "metrics.json").read_text())
    assert len(m["grid"]) == len(s.impulses())
    assert '"impulse_spread_s": 0.3' in (out / "results.md").read_text()


def test_arm_frozen_from_keeps_each_worlds_arm_actions_from_its_step_on():
    import torch

    from tailwarp.eval.policy import arm_frozen_from

    calls = {"k": 0}

    def policy(obs):  # 3 worlds, 4 actions (the last two the arm's), each value the step count
        calls["k"] += 1
        return torch.full((3, 4), float(calls["k"]))

    act = arm_frozen_from(policy, torch.tensor([2, 3]), np.array([1, 3, 10]))
    out = [act(None) for _ in range(6)]
    assert [float(a[0, 2]) for a in out] == [1, 2, 2, 2, 2, 2]  # world 0 pushed at step 1: held from step 2
    assert [float(a[1, 3]) for a in out] == [1, 2, 3, 4, 4, 4]
    assert [float(a[2, 2]) for a in out] == [1, 2, 3, 4, 5, 6]  # not pushed yet
    assert [float(a[0, 1]) for a in out] == [1, 2, 3, 4, 5, 6]  # the legs stay the policy's
    assert arm_frozen_from(policy, torch.tensor([], dtype=torch.long), np.array([0, 0, 0])) is policy
