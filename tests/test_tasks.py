"""The paper's tasks: curricula, impulses, start states, commands, short trainings (issue 5)."""

from __future__ import annotations

import math

import mujoco
import mujoco_warp as mjw
import numpy as np
import pytest
import torch
from omegaconf import OmegaConf

from envtools import CONF_DIR, compose_cfg, make_small_env
from tailwarp.curriculum import build_curriculum, logistic


def curriculum(name):
    return build_curriculum(OmegaConf.load(f"{CONF_DIR}/curriculum/{name}.yaml"))


@pytest.mark.parametrize("it, vx", [(0, 1.0 + 1.5 / (1 + math.exp(4.0))), (500, 1.75), (2000, 1.0 + 1.5 / (1 + math.exp(-12.0)))])
def test_iteration_sigmoid_schedule(it, vx):
    c = curriculum("iteration_sigmoid")
    for _ in range(it):
        c.on_iteration_end(mean_reward=0.0)
    assert c.iteration == it
    assert c.values()["vx_mps"] == pytest.approx(vx)


def test_reward_step_threshold_logic_and_schedules():
    c = curriculum("reward_step")
    assert c.values() == {"vx_mps": pytest.approx(1.77 + 2.73 / (1 + math.e)), "turn_window_steps": 1}
    for r in (4.75, 4.0, 4.7500001, 5.0, 1.0):  # strictly above 4.75 counts
        c.on_iteration_end(r)
    assert c.reward_step == 2 and c.iteration == 5
    c.reward_step = 100
    assert c.values() == {"vx_mps": pytest.approx(1.77 + 2.73 / 2), "turn_window_steps": 101}
    c.reward_step = 1000
    assert c.values()["turn_window_steps"] == 301  # 1 + min(300, reward_step)
    assert c.values()["vx_mps"] == pytest.approx(4.5, abs=1e-3)
    state = c.state_dict()
    d = curriculum("reward_step")
    d.load_state_dict(state)
    assert d.state_dict() == state
    with pytest.raises(ValueError, match="iteration_sigmoid"):
        curriculum("iteration_sigmoid").load_state_dict(state)
    assert logistic(0, 1, 1, 1, 0) == 1.5


def test_reward_step_gate_holds_the_curriculum_while_a_reward_term_is_low():
    cfg = OmegaConf.load(f"{CONF_DIR}/curriculum/reward_step.yaml")
    assert compose_cfg("task=turn", "stage=2").curriculum.gate is None  # the paper: reward alone
    c = build_curriculum(OmegaConf.merge(cfg, {"gate": {"term": "lin_vel", "min_step_mean": 0.8}}))
    st = lambda v: {"reward_term_step_mean": {"lin_vel": v, "yaw_rate": 3.0}}  # noqa: E731
    for r, stats in ((5.0, st(0.9)), (5.0, st(0.1)), (4.0, st(0.9)), (5.0, st(0.8)), (5.0, None)):
        c.on_iteration_end(r, stats)
    assert c.reward_step == 2 and c.iteration == 5  # high reward and lin_vel >= 0.8: iterations 1 and 4
    bad = build_curriculum(OmegaConf.merge(cfg, {"gate": {"term": "lin_vell", "min_step_mean": 0.8}}))
    with pytest.raises(ValueError, match=r"gate.term='lin_vell' is not a reward term.*'lin_vel'"):
        bad.on_iteration_end(5.0, st(0.9))
    with pytest.raises(ValueError, match="gate needs `term` and `min_step_mean`"):
        build_curriculum(OmegaConf.merge(cfg, {"gate": {"term": "lin_vel"}}))


@pytest.mark.parametrize("floor, promoted", [(-1e9, 1), (1e9, 0)])
def test_env_feeds_the_reward_term_means_to_the_gate(floor, promoted):
    """One 3-step iteration of the turn stage-2 env with the threshold out of the way: the gate alone
    decides, on the lin_vel mean the env computed, and that mean is the iteration's mean k·f."""
    env = make_small_env("task=turn", "stage=2", "robot=none", "agent.num_steps_per_env=3", "curriculum.threshold=-1e9",
                         f"curriculum.gate={{term:lin_vel,min_step_mean:{floor}}}")
    seen, real = [], env.curriculum.on_iteration_end
    env.curriculum.on_iteration_end = lambda r, stats=None: (seen.append(stats), real(r, stats))
    try:
        env.reset_all()
        k = env.rewards.names.index("lin_vel")
        total = 0.0
        for _ in range(3):
            env.step(torch.zeros(env.num_envs, env.num_actions))
            total += float(env.rewards.last_values[:, k].sum())
        assert env.curriculum.reward_step == promoted
        assert seen[0]["reward_term_step_mean"]["lin_vel"] == pytest.approx(total / (3 * env.num_envs), rel=1e-5)
    finally:
        env.close()


@pytest.mark.parametrize("mode", ["fixed", "up_to"])
def test_curriculum_vx_fixed_gives_every_world_the_value_up_to_draws_below_it(mode):
    from tailwarp.tasks.commands import Commands

    cfg = OmegaConf.merge(compose_cfg("task=turn", "stage=2").task.commands, {"curriculum_vx": mode})
    c = Commands(512, "cpu", cfg, 0.02, torch.Generator().manual_seed(0))
    c.vx_override = 3.0
    c.resample(torch.ones(512, dtype=torch.bool), torch.zeros(512))
    if mode == "fixed":
        assert torch.all(c.vx == 3.0)
    else:
        assert float(c.vx.min()) >= 1.0 and float(c.vx.max()) <= 3.0 and float(c.vx.std()) > 0.4  # U[1, 3]: std 0.58
    with pytest.raises(ValueError, match="curriculum_vx must be one of"):
        Commands(4, "cpu", OmegaConf.merge(cfg, {"curriculum_vx": "upto"}), 0.02, torch.Generator())


def test_paper_curriculum_chosen_by_task_and_stage():
    assert compose_cfg("task=turn", "stage=1").curriculum.name == "iteration_sigmoid"
    assert compose_cfg("task=turn", "stage=2").curriculum.name == "reward_step"
    assert compose_cfg("task=aerial").curriculum.name == "none"
    assert compose_cfg("task=balance").curriculum.name == "impulse_scale"  # ours; the paper: none
    assert compose_cfg("task=balance", "curriculum=none").curriculum.name == "none"


def test_impulse_scale_grows_with_survival_shrinks_without_and_stays_in_range():
    c = build_curriculum(OmegaConf.merge(curriculum("impulse_scale").cfg, {"settle_iterations": 0}))
    cfg = c.cfg
    assert c.signal == "push_survival" and c.values() == {"impulse_scale": pytest.approx(cfg.start)}
    st = lambda v: {"push_survival": v, "episode_survival": 1.0 - (v or 0.0)}  # noqa: E731
    c.on_iteration_end(0.0, st(cfg.promote_at))  # at the threshold: promoted
    c.on_iteration_end(0.0, st(None))            # no push in the iteration: unchanged
    c.on_iteration_end(0.0, None)
    assert c.scale == pytest.approx(cfg.start + cfg.step) and c.iteration == 3
    c.on_iteration_end(0.0, st((cfg.promote_at + cfg.demote_below) / 2))  # between: unchanged
    c.on_iteration_end(0.0, st(0.0))                                      # demoted
    assert c.scale == pytest.approx(cfg.start)
    c.on_iteration_end(0.0, st(0.0))
    assert c.scale == pytest.approx(cfg.start)  # never below start
    for _ in range(200):
        c.on_iteration_end(0.0, st(1.0))
    assert c.scale == pytest.approx(cfg.max)    # never above max
    d = curriculum("impulse_scale")
    d.load_state_dict(c.state_dict())
    assert d.state_dict() == c.state_dict()
    e = build_curriculum(OmegaConf.merge(cfg, {"signal": "episode_survival"}))
    e.on_iteration_end(0.0, st(0.0))  # episode survival 1.0
    assert e.scale == pytest.approx(cfg.start + cfg.step)
    with pytest.raises(ValueError, match="start <= max"):
        build_curriculum(OmegaConf.merge(cfg, {"start": 2.0}))
    with pytest.raises(ValueError, match="signal='pushes'"):
        build_curriculum(OmegaConf.merge(cfg, {"signal": "pushes"}))


def test_impulse_scale_gate_holds_promotions_while_the_robot_does_not_walk():
    """Session 20's balance policies stood still under growing pushes: with a lin_vel gate the pushes grow
    only in iterations where the robot also tracked its speed command; demotions are not gated."""
    assert compose_cfg("task=balance").curriculum.gate is None  # as before: survival alone
    c = build_curriculum(OmegaConf.merge(curriculum("impulse_scale").cfg,
                                         {"settle_iterations": 0, "gate": {"term": "lin_vel", "min_step_mean": 0.8}}))
    cfg = c.cfg
    st = lambda surv, v: {"push_survival": surv, "reward_term_step_mean": {"lin_vel": v, "heading": 4.0}}  # noqa: E731
    c.on_iteration_end(0.0, st(1.0, 0.34))  # survives, stands: held
    c.on_iteration_end(0.0, {"push_survival": 1.0})  # no term means: held
    assert c.scale == pytest.approx(cfg.start)
    c.on_iteration_end(0.0, st(1.0, 0.8))   # survives and walks: promoted
    c.on_iteration_end(0.0, st(1.0, 1.5))
    assert c.scale == pytest.approx(cfg.start + 2 * cfg.step)
    c.on_iteration_end(0.0, st(0.0, 0.1))   # falls: demoted, gate or not
    assert c.scale == pytest.approx(cfg.start + cfg.step) and c.iteration == 5
    bad = build_curriculum(OmegaConf.merge(cfg, {"gate": {"term": "lin_vell", "min_step_mean": 0.8}}))
    with pytest.raises(ValueError, match=r"impulse_scale: gate.term='lin_vell' is not a reward term.*'lin_vel'"):
        bad.on_iteration_end(0.0, st(1.0, 0.9))
    with pytest.raises(ValueError, match="impulse_scale: gate needs `term` and `min_step_mean`"):
        build_curriculum(OmegaConf.merge(curriculum("impulse_scale").cfg, {"gate": {"min_step_mean": 0.8}}))


@pytest.mark.parametrize("name, settle", [("impulse_scale", 20), ("drop_scale", 8)])
def test_survival_curricula_settle_after_every_start_and_resume(name, settle):
    c = curriculum(name)
    assert c.settle == settle  # the shipped defaults (conf/curriculum/*.yaml)
    sig = {c.signal: 1.0}
    for _ in range(settle):
        c.on_iteration_end(0.0, sig)  # the signal lags the episodes here: not acted on
    assert c.scale == pytest.approx(c.cfg.start) and c.iteration == settle
    c.on_iteration_end(0.0, sig)
    assert c.scale == pytest.approx(c.cfg.start + c.cfg.step)
    resumed = curriculum(name)  # a resume builds a new curriculum and loads the saved state
    resumed.load_state_dict(c.state_dict())
    resumed.on_iteration_end(0.0, sig)
    assert resumed.scale == pytest.approx(c.scale) and resumed.iteration == c.iteration + 1  # it settles again
    old = build_curriculum(OmegaConf.merge(c.cfg, {"settle_iterations": None}))  # a run recorded before the key
    old.on_iteration_end(0.0, sig)
    assert old.scale == pytest.approx(c.cfg.start + c.cfg.step)
    with pytest.raises(ValueError, match="settle_iterations=-1"):
        build_curriculum(OmegaConf.merge(c.cfg, {"settle_iterations": -1}))


def test_iteration_stats_count_pushes_and_falls():
    """One 5-step iteration in which every world is pushed once (first pulse after 2 steps, the next
    only 2 steps after the 5-step pulse): push_survival = 1 − falls / 4."""
    env = make_small_env("task=balance", "robot=none", "task.events.impulse.interval_s=[0.04,0.04]",
                         "agent.num_steps_per_env=5")
    seen = []
    env.curriculum.on_iteration_end = lambda r, stats=None: seen.append(stats)
    try:
        env.reset_all()
        env.events.take_started_count()
        zero = torch.zeros(4, env.num_actions)
        falls = 0
        for k in range(5):
            if k == 4:
                assert int(env.events.started) == 4  # one pulse started in each world so far
            _, _, dones, extras = env.step(zero)
            falls += int((dones & ~extras["time_outs"]).sum())
        assert len(seen) == 1 and set(seen[0]) == {"push_survival", "episode_survival", "reward_term_step_mean"}
        # per-term means of k·f over the iteration's world-steps, one per reward term
        assert set(seen[0]["reward_term_step_mean"]) == set(env.rewards.names)
        assert seen[0]["push_survival"] == pytest.approx(1.0 - falls / 4)
        assert extras["log"]["Episode/push_survival"] == pytest.approx(1.0 - falls / 4)
        assert env.events.take_started_count() == 0  # the iteration's read emptied the counter
    finally:
        env.close()


def test_impulse_scale_curriculum_scales_the_sampled_pushes_only():
    env = make_small_env("task=balance", "robot=none")
    try:
        lo, hi = env.cfg.task.events.impulse.magnitude_Ns
        env.curriculum.scale = 0.25
        env._apply_curriculum()
        env.reset_all()
        mag = env.events.impulse_h.norm(dim=1)
        assert ((mag >= 0.25 * lo - 1e-4) & (mag <= 0.25 * hi + 1e-4)).all(), mag
        env.events.schedule_impulse(torch.tensor([[0.0, 80.0, 0.0]] * 4), torch.full((4,), 1))
        assert env.events.impulse_h[:, 1].eq(80.0).all()  # evaluation pushes are not scaled
        # resuming from a checkpoint of another curriculum: reported, and this one starts fresh
        env.curriculum.scale = 0.5
        env.load_curriculum_state({"name": "none", "iteration": 7})
        assert env.curriculum.scale == pytest.approx(0.5) and env.events.magnitude_scale == pytest.approx(0.5)
        env.load_curriculum_state({"name": "impulse_scale", "iteration": 7, "impulse_scale": 0.3})
        assert env.events.magnitude_scale == pytest.approx(0.3)
    finally:
        env.close()


def test_drop_scale_grows_with_landings_and_refuses_bad_settings():
    c = build_curriculum(OmegaConf.merge(curriculum("drop_scale").cfg, {"settle_iterations": 0}))
    cfg = c.cfg
    assert c.signal == "episode_survival" and c.values() == {"drop_scale": pytest.approx(cfg.start)}
    c.on_iteration_end(0.0, {"episode_survival": cfg.promote_at, "push_survival": None})
    c.on_iteration_end(0.0, {"episode_survival": None, "push_survival": None})  # no episode ended: unchanged
    assert c.scale == pytest.approx(cfg.start + cfg.step)
    c.on_iteration_end(0.0, {"episode_survival": 0.0, "push_survival": None})
    assert c.scale == pytest.approx(cfg.start)
    d = curriculum("drop_scale")
    d.load_state_dict({"name": "drop_scale", "iteration": 3, "drop_scale": 0.4})
    assert d.values() == {"drop_scale": pytest.approx(0.4)}
    with pytest.raises(ValueError, match="is for 'impulse_scale'"):
        d.load_state_dict({"name": "impulse_scale", "iteration": 3, "impulse_scale": 0.4})
    with pytest.raises(ValueError, match="max=1.5 would make drops harder"):
        build_curriculum(OmegaConf.merge(cfg, {"max": 1.5}))
    with pytest.raises(ValueError, match="easy_height_m=0.0"):
        build_curriculum(OmegaConf.merge(cfg, {"easy_height_m": 0.0}))


def test_drop_scale_eases_the_training_drops_only():
    env = make_small_env("task=aerial", "robot=none", "curriculum=drop_scale", num_envs=64)
    try:
        start = env.cfg.task.start
        (h_lo, h_hi), (a_lo, a_hi) = start.height_m, start.angle_deg
        easy = float(env.cfg.curriculum.easy_height_m)
        for s in (0.05, 0.5, 1.0):
            env.curriculum.scale = s
            env._apply_curriculum()
            qpos, _, _ = env.start.sample(64)
            h = qpos[:, 2]
            assert ((h >= easy + s * (h_lo - easy) - 1e-5) & (h <= easy + s * (h_hi - easy) + 1e-5)).all(), (s, h)
            # tilt of body z from world z = the drop angle (the yaw is about world z)
            tilt = torch.rad2deg(torch.arccos((1 - 2 * (qpos[:, 4] ** 2 + qpos[:, 5] ** 2)).clamp(-1, 1)))
            assert ((tilt >= s * a_lo - 1e-3) & (tilt <= s * a_hi + 1e-3)).all(), (s, tilt)
        env.curriculum.scale = 0.05
        env._apply_curriculum()
        qpos, _, _ = env.start.sample(2, height_m=torch.tensor([2.0, 2.0]), angle_deg=torch.tensor([105.0, 105.0]))
        assert torch.allclose(qpos[:, 2], torch.tensor(2.0))  # an evaluation drop is not eased
        tilt = torch.rad2deg(torch.arccos((1 - 2 * (qpos[:, 4] ** 2 + qpos[:, 5] ** 2)).clamp(-1, 1)))
        assert torch.allclose(tilt, torch.tensor(105.0), atol=1e-3)
    finally:
        env.close()


def test_drop_scale_per_drop_min_keeps_easier_drops_in_training():
    """curriculum.per_drop_min=m: each drop's scale is U(min(m, s), s), so at s = 1 training still sees easier drops."""
    env = make_small_env("task=aerial", "robot=none", "curriculum=drop_scale", "curriculum.per_drop_min=0.3", num_envs=64)
    try:
        start = env.cfg.task.start
        (h_lo, h_hi), (a_lo, a_hi) = start.height_m, start.angle_deg
        easy = float(env.cfg.curriculum.easy_height_m)
        env.curriculum.scale = 1.0
        env._apply_curriculum()
        qpos, _, _ = env.start.sample(512)
        h = qpos[:, 2]
        tilt = torch.rad2deg(torch.arccos((1 - 2 * (qpos[:, 4] ** 2 + qpos[:, 5] ** 2)).clamp(-1, 1)))
        assert ((h >= easy + 0.3 * (h_lo - easy) - 1e-5) & (h <= h_hi + 1e-5)).all()
        assert ((tilt >= 0.3 * a_lo - 1e-3) & (tilt <= a_hi + 1e-3)).all()
        assert (tilt < 0.6 * a_lo).any() and (tilt > a_lo).any()  # easy and paper-hard drops side by side
        env.curriculum.scale = 0.2  # below per_drop_min: every drop at s
        env._apply_curriculum()
        qpos, _, _ = env.start.sample(256)
        tilt = torch.rad2deg(torch.arccos((1 - 2 * (qpos[:, 4] ** 2 + qpos[:, 5] ** 2)).clamp(-1, 1)))
        assert ((tilt >= 0.2 * a_lo - 1e-3) & (tilt <= 0.2 * a_hi + 1e-3)).all()
    finally:
        env.close()
    cfg = curriculum("drop_scale").cfg
    with pytest.raises(ValueError, match="per_drop_min=1.5"):
        build_curriculum(OmegaConf.merge(cfg, {"per_drop_min": 1.5}))


def test_drop_scale_on_a_task_that_does_not_drop_is_refused():
    with pytest.raises(ValueError, match="drop_scale needs task.start.kind: drop"):
        make_small_env("task=balance", "robot=none", "curriculum=drop_scale")


def test_curriculum_drives_the_commands():
    env = make_small_env("task=turn", "stage=2", "robot=none")
    try:
        env.curriculum.reward_step = 300
        env._apply_curriculum()
        env.reset_all()
        assert env.commands.turn_window_steps == 301
        assert torch.allclose(env.commands.vx, torch.full((4,), env.curriculum.values()["vx_mps"]))
        first = round(1.5 / env.dt)
        assert ((env.commands.turn_step >= first) & (env.commands.turn_step <= first + 300)).all()
        assert (env.commands.turn_angle.abs() <= math.radians(135) + 1e-6).all()
    finally:
        env.close()


def test_stage1_heading_command_is_given_at_the_start():
    env = make_small_env("task=turn", "stage=1", "robot=none")
    try:
        assert env.commands.turned.all()  # heading command already issued at t = 0
        assert torch.allclose(env.commands.heading - env.commands.heading0, env.commands.turn_angle)
        assert env.sections.masks()[:, 0].eq(1).all()  # only the run section's coefficients
    finally:
        env.close()


def test_impulse_changes_the_momentum_of_a_free_body_by_the_sampled_impulse():
    """Robot `none` released in the air: Δ(linear momentum) − M g t equals the pulse integral within 2%."""
    env = make_small_env("task=balance", "robot=none", "task.start.clearance_m=1.5", "task.events.impulse.duration_s=0.06")
    try:
        mjm = env.robot.mjm
        mass = float(mjm.body_subtreemass[0])
        impulse_h = torch.tensor([[60.0, 0.0, 0.0], [0.0, -80.0, 0.0], [0.0, 0.0, 100.0], [40.0, 40.0, -40.0]])
        env.reset_all()
        env.events.schedule_impulse(impulse_h, torch.full((4,), 1))
        yaw = env.state.base_yaw.clone()

        def momentum():
            d = mujoco.MjData(mjm)
            out = []
            for w in range(4):
                d.qpos[:] = env.sim.qpos[w].numpy()
                d.qvel[:] = env.sim.qvel[w].numpy()
                mujoco.mj_forward(mjm, d)
                mujoco.mj_subtreeVel(mjm, d)
                out.append(mass * d.subtree_linvel[0].copy())
            return np.array(out)

        zero = torch.zeros(4, env.num_actions)
        env.step(zero)  # step 1 → the pulse starts at the next step (episode step 1)
        p0, t0 = momentum(), env.sim.time.numpy().copy()
        for _ in range(env.events.pulse_steps):
            env.step(zero)
        p1, t1 = momentum(), env.sim.time.numpy().copy()
        gravity = mass * np.asarray(mjm.opt.gravity)[None, :] * (t1 - t0)[:, None]
        measured = p1 - p0 - gravity
        c, s = np.cos(yaw.numpy()), np.sin(yaw.numpy())
        ih = impulse_h.numpy()
        expected = np.stack((c * ih[:, 0] - s * ih[:, 1], s * ih[:, 0] + c * ih[:, 1], ih[:, 2]), axis=1)
        err = np.linalg.norm(measured - expected, axis=1) / np.linalg.norm(expected, axis=1)
        print("impulse relative errors:", err)
        assert (err < 0.02).all()
    finally:
        env.close()


def test_aerial_start_states_cover_the_configured_heights_and_angles():
    cfg = compose_cfg("task=aerial", "robot=none")
    from tailwarp.env import make_env

    env = make_env(cfg, num_envs=4)
    try:
        qpos, _, _ = env.start.sample(4000)
        h = qpos[:, 2]
        assert h.min() >= 1.5 and h.max() <= 2.25
        assert h.min() < 1.52 and h.max() > 2.23  # the whole range is reached
        from tailwarp.math3d import quat_to_matrix

        tilt = torch.rad2deg(torch.acos(quat_to_matrix(qpos[:, 3:7])[:, 2, 2].clamp(-1, 1)))
        assert tilt.min() >= 90 - 1e-3 and tilt.max() <= 120 + 1e-3
        assert tilt.min() < 91 and tilt.max() > 119
        # pitched about the body's y axis (the default): the body y axis stays horizontal
        assert quat_to_matrix(qpos[:, 3:7])[:, 2, 1].abs().max() < 1e-5
        env.start.axis = torch.tensor([1.0, 0.0, 0.0])  # task.start.axis=x: a roll keeps body x horizontal
        rolled, _, _ = env.start.sample(100)
        assert quat_to_matrix(rolled[:, 3:7])[:, 2, 0].abs().max() < 1e-5
        fixed, _, _ = env.start.sample(2, height_m=torch.tensor([1.75, 2.0]), angle_deg=torch.tensor([105.0, 90.0]))
        assert fixed[:, 2].tolist() == pytest.approx([1.75, 2.0])
        assert env.observation_layout()["policy"][-1][0] == "joint_pos_history"  # no command observed
    finally:
        env.close()


def test_aerial_sections_follow_trunk_height():
    env = make_small_env("task=aerial", "robot=none")
    try:
        env.sim.qpos[:, 2] = torch.tensor([1.0, 0.41, 0.39, 0.2])
        env.state.update()
        assert env.sections.names == ["air", "ground"]
        assert env.sections.masks()[:, 1].tolist() == [0.0, 0.0, 1.0, 1.0]
    finally:
        env.close()


@pytest.mark.parametrize("where, survives", [("null", False), ("[air]", True)])
def test_aerial_leg_torque_rule_on_the_ground_ends_every_touch_down(where, survives):
    """Dropped upright from 0.35 m (feet ~6 cm above the floor), legs at their nominal targets: the
    touch-down alone drives the legs' ||tau||^2 above the torque rule's 180, so with the rule on the
    ground too (sections null) no drop survives it; with the rule in the air only (the default) it does."""
    env = make_small_env("task=aerial", "robot=none", f"task.terminations.torque.sections={where}",
                         "task.start.joint_noise_rad=0.0")
    try:
        assert env.cfg.task.terminations.torque.sections == (None if where == "null" else ["air"])
        env.reset_all(start={"height_m": torch.full((4,), 0.35), "angle_deg": torch.zeros(4)})
        k = env.terminations.names.index("torque")
        fired, peak = torch.zeros(4, dtype=torch.bool), torch.zeros(4)
        for _ in range(20):
            _, _, _, extras = env.step(torch.zeros(4, env.num_actions))
            fired |= extras["termination"]["torque"]
            peak = torch.maximum(peak, env.state.torque[:, env.leg_ids].pow(2).sum(dim=1))
        assert float(peak.min()) > 180.0  # the landing itself exceeds the limit
        assert bool(fired.any()) != survives and k >= 0
    finally:
        env.close()


@pytest.mark.parametrize("task, stage", [("turn", 1), ("turn", 2), ("aerial", 1), ("balance", 1)])
def test_short_training_of_each_task_logs_every_term(task, stage, tmp_path):
    from rsl_rl.runners import OnPolicyRunner
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    cfg = compose_cfg(f"task={task}", f"stage={stage}", "robot=widowx")
    env = make_small_env(f"task={task}", f"stage={stage}", "robot=widowx")
    env.max_episode_length = env.num_steps_per_env - 1  # episodes end in every iteration: every per-episode mean is logged
    try:
        train = OmegaConf.to_container(cfg.agent, resolve=True)
        train["num_steps_per_env"] = env.num_steps_per_env
        train["actor"]["hidden_dims"] = train["critic"]["hidden_dims"] = [32]
        OnPolicyRunner(env, train, log_dir=str(tmp_path), device="cpu").learn(2)
        events = EventAccumulator(str(tmp_path))
        events.Reload()
        tags = set(events.Tags()["scalars"])
        for name in env.rewards.names:
            assert f"Episode_Reward/{name}" in tags
        for name in env.terminations.names:
            assert f"Episode_Termination/{name}" in tags
        expected_terms = {"turn": "heading", "aerial": "orientation", "balance": "lin_vel"}[task]
        assert expected_terms in env.rewards.names
    finally:
        env.close()


def _turn_sections(turn_ends_deg, n=3):
    from types import SimpleNamespace

    from tailwarp.tasks.sections import Sections

    env = SimpleNamespace(
        num_envs=n, device=torch.device("cpu"),
        commands=SimpleNamespace(turned=torch.zeros(n, dtype=torch.bool), heading=torch.zeros(n)),
        state=SimpleNamespace(base_yaw=torch.zeros(n)),
    )
    cfg = OmegaConf.create({"kind": "turn_command", "turn_ends_deg": turn_ends_deg})
    return Sections(cfg, env), env


def test_turn_section_ends_once_the_heading_is_reached_and_stays_ended():
    sections, env = _turn_sections(10.0)
    env.commands.turned[:] = True
    env.commands.heading[:] = math.radians(135.0)
    env.state.base_yaw[:] = torch.tensor([0.0, math.radians(130.0), math.radians(-170.0)])  # -170° is 55° off
    assert sections.masks()[:, 1].tolist() == [1.0, 0.0, 1.0]
    assert sections.masks()[:, 1].tolist() == [1.0, 0.0, 1.0]  # the same step again: the same masks
    env.state.base_yaw[:] = math.radians(100.0)  # world 1 wobbles 35° off again: still `run`
    assert sections.masks()[:, 1].tolist() == [1.0, 0.0, 1.0]
    sections.reset(torch.tensor([False, True, False]))  # world 1's episode ends; its next turn
    env.state.base_yaw[1] = 0.0                             # command opens a fresh turn section
    assert sections.masks()[:, 1].tolist() == [1.0, 1.0, 1.0]


def test_turn_section_without_an_end_lasts_while_turned():
    sections, env = _turn_sections(None)
    env.commands.turned[:] = torch.tensor([True, True, False])
    env.commands.heading[:] = 1.0
    env.state.base_yaw[:] = 1.0  # heading reached: the open section does not care
    assert sections.masks()[:, 1].tolist() == [1.0, 1.0, 0.0]


@pytest.mark.parametrize("bad", [0.0, -5.0, 180.0])
def test_turn_ends_deg_out_of_range_is_refused(bad):
    with pytest.raises(ValueError, match="turn_ends_deg"):
        _turn_sections(bad)


def test_spread_episode_starts_moves_clocks_and_delays_the_schedules_as_much():
    env = make_small_env("task=turn", "stage=2", "robot=none", "num_envs=16")
    try:
        pending_before = env.commands.turn_step.clone()
        env.spread_episode_starts()
        steps = env.episode_length_buf.clone()
        assert ((steps >= 0) & (steps < env.max_episode_length)).all() and steps.unique().numel() > 8
        assert torch.equal(env.commands.turn_step - pending_before, steps)  # the run-up is kept
        # the time-outs now come spread over many steps, not all in one
        ends = torch.full((16,), -1)
        for k in range(int(env.max_episode_length - steps.min()) + 1):
            _, _, _, extras = env.step(torch.zeros(16, env.num_actions))
            ends = torch.where((ends < 0) & extras["time_outs"], torch.full_like(ends, k), ends)
        timed_out = ends[ends >= 0]
        assert timed_out.numel() > 0 and timed_out.unique().numel() > 1
    finally:
        env.close()


def test_spread_episode_starts_delays_the_pushes():
    env = make_small_env("task=balance", "robot=none", "num_envs=8")
    try:
        before = env.events.next_step.clone()
        env.spread_episode_starts()
        assert torch.equal(env.events.next_step - before, env.episode_length_buf)
    finally:
        env.close()


def test_commands_keep_where_the_turn_was_issued():
    """Commands.update records the base position of the step the turn fires as `turn_origin`, and keeps it."""
    from tailwarp.tasks.commands import Commands

    cfg = compose_cfg("task=turn", "stage=2").task.commands
    c = Commands(2, "cpu", cfg, 0.02, torch.Generator().manual_seed(0))
    c.resample(torch.ones(2, dtype=torch.bool), torch.zeros(2))
    c.turn_step[:] = torch.tensor([3, 5])
    xy = lambda k: torch.tensor([[float(k), 0.0], [float(k), 1.0]])  # noqa: E731
    for k in range(8):
        c.update(torch.full((2,), k), xy(k))
    assert c.turned.all()
    assert torch.equal(c.turn_origin, torch.tensor([[3.0, 0.0], [5.0, 1.0]]))
