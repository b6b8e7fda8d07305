"""The VecEnv contract and the simulation layer on the CPU (issue 3)."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from tensordict import TensorDict

from envtools import compose_cfg, make_small_env
from tailwarp.sim import SimulationError


@pytest.fixture(scope="module")
def env():
    e = make_small_env("robot=widowx", "task=turn")
    yield e
    e.close()


def rollout(env, steps: int, seed: int = 0, scale: float = 0.3):
    g = torch.Generator().manual_seed(seed)
    out = []
    for _ in range(steps):
        a = scale * torch.randn(env.num_envs, env.num_actions, generator=g)
        obs, rew, done, extras = env.step(a)
        out.append((env.sim.qpos.clone(), env.sim.qvel.clone(), rew.clone(), done.clone()))
    return out


def test_vecenv_contract(env):
    obs = env.get_observations()
    assert isinstance(obs, TensorDict)
    assert set(obs.keys()) == {"policy", "critic"}
    layout = env.observation_layout()
    dim = sum(d for _, d in layout["policy"])
    # 18 joints: p, ṗ (36) + w, v (6) + φ_x, φ_z (6) + 2 × history (36) + command (3)
    assert dim == 18 + 18 + 3 + 3 + 6 + 36 + 3
    assert obs["policy"].shape == (4, dim) and obs["policy"].dtype == torch.float32
    assert obs["policy"].device == env.device == torch.device("cpu")
    assert env.num_actions == 18 and len(layout["actions"]) == 18
    obs, rew, done, extras = env.step(torch.zeros(4, env.num_actions))
    assert rew.shape == (4,) and rew.dtype == torch.float32
    assert done.shape == (4,) and done.dtype == torch.bool
    assert extras["time_outs"].shape == (4,)
    assert isinstance(extras["log"], dict)
    assert env.episode_length_buf.shape == (4,) and env.max_episode_length == 300  # 6 s at 50 Hz (stage 1)


def _one_iteration_of_logs(env, time_out_in: int | None = None) -> dict:
    """Step to the next iteration boundary, then one whole iteration (optionally timing every world
    out `time_out_in` steps into it); return its log."""
    while env._iter_steps:
        env.step(torch.zeros(4, env.num_actions))
    env.reset_all()
    if time_out_in is not None:
        env.episode_length_buf[:] = env.max_episode_length - time_out_in
    logs = [env.step(torch.zeros(4, env.num_actions))[3]["log"] for _ in range(env.num_steps_per_env)]
    full = [l for l in logs if l]
    assert len(full) == 1  # one entry per PPO iteration: rsl_rl's mean over steps is then exact
    return full[0]


def test_iteration_logs_every_term_once_per_iteration(env):
    log = _one_iteration_of_logs(env, time_out_in=3)  # every world times out in this iteration
    assert float(log["Episode/ended"]) >= 4 and abs(float(log["Episode_Termination/time_out"]) - 1.0) < 1e-6
    keys = set(log)
    for name in env.rewards.names:
        assert f"Episode_Reward/{name}" in keys
    for name in env.terminations.names:
        assert f"Episode_Termination/{name}" in keys
    assert {"Curriculum/vx_mps", "Sim/bad_worlds", "Train/mean_step_reward"} <= keys


def test_an_iteration_where_no_episode_ended_logs_no_episode_means(env):
    """Not zeros: an iteration without an ended episode has no episode length, reward or cause to log."""
    log = _one_iteration_of_logs(env)  # 24 standing steps of a 6 s episode
    assert float(log["Episode/ended"]) == 0.0
    assert not [k for k in log if k.startswith(("Episode_Reward/", "Episode_Termination/", "Episode/length_s"))]
    assert {"Train/mean_step_reward", "Curriculum/vx_mps"} <= set(log)


def test_rsl_rl_runner_trains_two_iterations(env, tmp_path):
    from rsl_rl.runners import OnPolicyRunner
    from omegaconf import OmegaConf

    cfg = OmegaConf.to_container(compose_cfg().agent, resolve=True)
    cfg["num_steps_per_env"] = env.num_steps_per_env
    cfg["actor"]["hidden_dims"] = cfg["critic"]["hidden_dims"] = [32, 32]
    runner = OnPolicyRunner(env, cfg, log_dir=str(tmp_path), device="cpu")
    runner.learn(2)
    assert runner.current_learning_iteration == 1
    assert (tmp_path / "model_1.pt").exists()


def test_reset_of_one_world_leaves_others_bit_identical():
    a = make_small_env("robot=none", "task=turn", "seed=3")
    b = make_small_env("robot=none", "task=turn", "seed=3")
    try:
        rollout(a, 5, seed=1), rollout(b, 5, seed=1)
        mask = torch.tensor([False, True, False, False])
        b._reset(mask)
        ra, rb = rollout(a, 10, seed=2), rollout(b, 10, seed=2)
        for (qa, va, _, _), (qb, vb, _, _) in zip(ra, rb):
            keep = ~mask
            assert torch.equal(qa[keep], qb[keep]) and torch.equal(va[keep], vb[keep])
        assert not torch.equal(ra[-1][0][1], rb[-1][0][1])  # the reset world did change
    finally:
        a.close(), b.close()


def test_time_outs_only_at_the_time_limit():
    env = make_small_env("robot=none", "task=turn", "task.stages.1.episode_length_s=0.1")  # 5 control steps
    try:
        env.episode_length_buf[:] = torch.tensor([0, 1, 2, 3])
        seen = []
        for _ in range(4):
            _, _, done, extras = env.step(torch.zeros(4, env.num_actions))
            seen.append(extras["time_outs"].clone())
            assert torch.equal(done, extras["time_outs"])  # standing still: no failures
        # world k reaches 5 steps after 5 − k steps
        assert [s.tolist() for s in seen] == [
            [False, False, False, False],
            [False, False, False, True],
            [False, False, True, False],
            [False, True, False, False],
        ]
    finally:
        env.close()


def test_same_seed_same_rollout_other_seed_differs():
    envs = [make_small_env("robot=none", "task=turn", f"seed={s}") for s in (7, 7, 8)]
    try:
        r = [rollout(e, 6, seed=0) for e in envs]
        assert all(torch.equal(x[0], y[0]) and torch.equal(x[2], y[2]) for x, y in zip(r[0], r[1]))
        assert not torch.equal(r[0][-1][0], r[2][-1][0])
    finally:
        for e in envs:
            e.close()


def test_nan_in_one_world_resets_only_that_world_and_is_logged(env):
    for _ in range(2):
        env.step(torch.zeros(4, env.num_actions))
    before = env.total_bad_worlds
    env.sim.qvel[2, 7] = float("nan")
    _, rew, done, extras = env.step(torch.zeros(4, env.num_actions))
    assert extras["bad_worlds"].tolist() == [False, False, True, False]
    assert done[2] and not extras["time_outs"][2]
    assert rew[2].item() == 0.0 and torch.isfinite(rew).all()
    assert torch.isfinite(env.sim.qpos).all() and torch.isfinite(env.sim.qvel).all()
    assert env.episode_length_buf[2].item() == 0
    log = extras["log"]
    while not log:  # finish the iteration: the bad world is counted in its log
        log = env.step(torch.zeros(4, env.num_actions))[3]["log"]
    assert log["Sim/bad_worlds"].item() == 1.0 and env.total_bad_worlds == before + 1


def test_too_many_bad_worlds_is_a_clear_error(env):
    env.sim.qpos[:, 2] = float("inf")
    with pytest.raises(SimulationError, match="4 of 4 worlds"):
        for _ in range(env.num_steps_per_env):  # checked at the end of the PPO iteration
            env.step(torch.zeros(4, env.num_actions))
    env.reset_all()


def test_nan_from_an_observation_term_is_a_clear_error_at_the_iteration_end(env):
    """The env's own check (rsl_rl's check_for_nan without its host reads at every step): a term that
    returns NaN in a world the simulation did not flag raises, naming the group, once per iteration."""
    group = env.observations.groups["policy"]
    name, fn = group[0]

    def nan_in_world_1(e, _fn=fn):
        out = _fn(e).clone()
        out[1, 0] = float("nan")
        return out
    group[0] = (name, nan_in_world_1)
    try:
        with pytest.raises(SimulationError, match=r"\['policy'\].*" + name):
            for _ in range(env.num_steps_per_env):
                env.step(torch.zeros(4, env.num_actions))
    finally:
        group[0] = (name, fn)
    env.reset_all()
    _one_iteration_of_logs(env)  # and the next iteration runs clean


def test_pd_law_and_torque_clipping(env):
    """τ = clip(Kp (q_des − q) − Kd q̇, ±τ_max), computed by MuJoCo's position actuators.

    q_des itself is held inside each joint's range (the actuators' ctrlrange), so the law is checked
    with the clamped target."""
    robot, sim = env.robot, env.sim
    env.reset_all()
    qpos_adr, dof_adr = torch.tensor(robot.qpos_adr), torch.tensor(robot.dof_adr)
    q = sim.qpos[:, qpos_adr].clone()
    qd = torch.zeros_like(q)
    qd[:, 0] = 2.0
    sim.qvel[:, dof_adr] = qd
    target = q + torch.linspace(-0.05, 0.05, q.shape[1])
    target[1, :] = q[1, :] + 10.0  # far away: every joint saturates
    sim.ctrl.copy_(target)
    sim.forward()
    kp, kd, lim = (torch.tensor(x, dtype=torch.float32) for x in (robot.kp, robot.kd, robot.torque_limit))
    lo, hi = (torch.tensor(robot.mjm.actuator_ctrlrange[:, i], dtype=torch.float32) for i in (0, 1))
    raw = kp * (torch.minimum(torch.maximum(target, lo), hi) - q) - kd * qd
    expected = torch.maximum(torch.minimum(raw, lim), -lim)
    assert torch.allclose(sim.actuator_force, expected, atol=1e-4)
    saturated = raw.abs() > lim
    assert saturated[1].sum() >= 12  # world 1 asks for far more than the motors can give
    assert torch.allclose(sim.actuator_force[1][saturated[1]], lim[saturated[1]])  # clipped at the limits
    np.testing.assert_allclose(robot.kp[:12], 17.0), np.testing.assert_allclose(robot.kd[:12], 0.4)
    env.reset_all()


def test_locked_arm_variant_drives_only_the_legs():
    env = make_small_env("robot=widowx", "task=balance", "robot.arm_locked=true")
    try:
        assert env.num_actions == 12 and env.observation_layout()["actions"][-1] == "HL_knee"
        env.step(torch.ones(4, 12))
        assert torch.equal(env.q_des[:, env.arm_ids], env.nominal_joint_pos[env.arm_ids].expand(4, -1))
        assert env.robot.arm_mass_kg > 2.0  # same mass as the moving arm
    finally:
        env.close()


@pytest.mark.parametrize("task", ["aerial", "balance"])
def test_env_compile_gives_the_eager_numbers(task):
    """`env_compile=true` fuses the torch side; states, rewards, dones and observations stay the same.

    aerial: constraint terminations and air/ground sections; balance: impulses and resets mid-rollout."""
    envs = [make_small_env("robot=widowx", f"task={task}", "seed=3", "num_envs=8", f"env_compile={c}")
            for c in ("false", "true")]
    try:
        assert "compute" in vars(envs[1].rewards) and "compute" not in vars(envs[0].rewards)  # swapped in
        eager, fused = (rollout(e, 30, seed=1, scale=1.0) for e in envs)
        for (q1, v1, r1, d1), (q2, v2, r2, d2) in zip(eager, fused):
            torch.testing.assert_close(q2, q1, atol=1e-5, rtol=1e-5)
            torch.testing.assert_close(r2, r1, atol=1e-4, rtol=1e-5)
            assert torch.equal(d1, d2)
        assert any(d.any() for *_, d in eager)  # some world did end and reset
        o1, o2 = (e.get_observations() for e in envs)
        torch.testing.assert_close(o2["policy"], o1["policy"], atol=1e-5, rtol=1e-5)
    finally:
        for e in envs:
            e.close()


def test_turn_origin_is_where_the_base_was_when_the_turn_fired():
    """The env hands Commands.update the base position: stage 1 turns at the reset, stage 2 after the run-up."""
    e1 = make_small_env("robot=none", "task=turn", "stage=1")
    try:
        e1.reset_all()
        assert e1.commands.turned.all()
        assert torch.equal(e1.commands.turn_origin, e1.state.base_pos_w[:, :2])
    finally:
        e1.close()
    env = make_small_env("robot=none", "task=turn", "stage=2", "task.commands.run_s=0.06")
    try:
        env.reset_all()
        assert not env.commands.turned.any()
        fired = torch.zeros(env.num_envs, dtype=torch.bool)
        for _ in range(6):
            before = env.commands.turned.clone()
            env.step(torch.zeros(env.num_envs, env.num_actions))
            now = env.commands.turned & ~before & (env.episode_length_buf > 0)  # fired on this step, not at a reset
            assert torch.equal(env.commands.turn_origin[now], env.state.base_pos_w[now, :2])
            fired |= now
        assert fired.all()
    finally:
        env.close()
