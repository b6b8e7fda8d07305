"""A tiny rsl_rl VecEnv without a simulator, with the surface of tailwarp.env.TailwarpEnv.

Used by the runner's unit tests (``train(cfg, env_factory=dummy_env.make_env)``): it reads the same
config keys (num_envs, device, seed, robot, agent.num_steps_per_env), counts its own steps, advances a
toy curriculum once per PPO iteration, and exposes observation_layout / curriculum_state /
load_curriculum_state / set_iteration / close.
"""

from __future__ import annotations

import math

import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

LEG_JOINTS = [f"{leg}_{j}" for leg in ("FR", "FL", "HR", "HL") for j in ("hip_abad", "hip", "knee")]
ARM_JOINTS = ["arm_waist", "arm_shoulder", "arm_elbow", "arm_forearm_roll", "arm_wrist_angle", "arm_wrist_rotate"]

# Every DummyEnv ever built / closed in this process (tests check that the runner releases its env).
INSTANCES: list["DummyEnv"] = []


def _get(cfg, dotted: str, default=None):
    node = cfg
    for part in dotted.split("."):
        try:
            node = node[part] if part in node else None
        except TypeError:
            node = None
        if node is None:
            return default
    return node


class DummyEnv(VecEnv):
    def __init__(self, cfg, extra_policy_obs: int = 0, fail_at_step: int | None = None) -> None:
        self.cfg = cfg
        self.num_envs = int(_get(cfg, "num_envs", 4))
        self.device = str(_get(cfg, "device", "cpu"))
        robot = _get(cfg, "robot.name", None) or "widowx"
        self.observed_joints = LEG_JOINTS + ([] if robot == "none" else ARM_JOINTS)
        locked = bool(_get(cfg, "robot.arm_locked", False)) and robot != "none"  # arm observed, not actuated
        self.joint_names = LEG_JOINTS if locked else self.observed_joints
        self.num_actions = len(self.joint_names)
        self._unactuated = len(self.observed_joints) - self.num_actions  # observed as 0 (held at nominal)
        self.max_episode_length = 20
        self.steps_per_iteration = int(_get(cfg, "agent.num_steps_per_env", 24))
        self.extra_policy_obs = int(extra_policy_obs)  # a different observation layout (handoff tests)
        self.fail_at_step = fail_at_step  # raise inside step() (error-path tests)
        n, a = self.num_envs, self.num_actions
        self._gen = torch.Generator(device="cpu").manual_seed(int(_get(cfg, "seed", 0)))
        self.state = torch.zeros(n, a, device=self.device)
        self.target = torch.zeros(n, a, device=self.device)
        self.episode_length_buf = torch.zeros(n, dtype=torch.long, device=self.device)
        self.command = torch.zeros(n, 3, device=self.device)
        self.step_count = 0
        self.iteration = 0
        # a counter that is not the iteration (like reward_step): it survives init_curriculum=checkpoint
        self.curriculum_name = str(_get(cfg, "curriculum.name", "none"))
        self.level = 0
        self.closed = False
        self._reset(torch.arange(n, device=self.device))
        INSTANCES.append(self)

    # -- tailwarp's surface ------------------------------------------------------------------------
    def observation_layout(self) -> dict:
        o = len(self.observed_joints)
        policy = [["joint_pos", o], ["joint_vel", o], ["command", 3]]
        if self.extra_policy_obs:
            policy.append(["extra", self.extra_policy_obs])
        return {"policy": policy, "critic": policy + [["target", o]], "actions": list(self.joint_names)}

    def curriculum_state(self) -> dict:
        return {"name": self.curriculum_name, "iteration": self.iteration, "vx": self._vx(),
                "env_steps": self.step_count, "level": self.level}

    def load_curriculum_state(self, state: dict) -> None:
        self.iteration = int(state["iteration"])
        self.step_count = int(state["env_steps"])
        self.level = int(state["level"])

    def set_iteration(self, iteration: int) -> None:
        self.iteration = int(iteration)

    def close(self) -> None:
        self.closed = True

    # -- rsl_rl VecEnv -----------------------------------------------------------------------------
    def _vx(self) -> float:
        return 1.0 + 1.5 / (1.0 + math.exp(-0.008 * (self.iteration - 500)))

    def _reset(self, ids: torch.Tensor) -> None:
        if len(ids) == 0:
            return
        k = len(ids)
        self.state[ids] = (torch.rand(k, self.num_actions, generator=self._gen) - 0.5).to(self.device)
        self.target[ids] = (torch.rand(k, self.num_actions, generator=self._gen) - 0.5).to(self.device)
        self.command[ids, 0] = self._vx()
        self.episode_length_buf[ids] = 0

    def get_observations(self) -> TensorDict:
        pad = torch.zeros(self.num_envs, self._unactuated, device=self.device)
        parts = [torch.cat([self.state, pad], 1), torch.cat([self.target - self.state, pad], 1), self.command]
        if self.extra_policy_obs:
            parts.append(torch.zeros(self.num_envs, self.extra_policy_obs, device=self.device))
        policy = torch.cat(parts, dim=1)
        critic = torch.cat([policy, self.target, pad], dim=1)
        return TensorDict({"policy": policy, "critic": critic}, batch_size=[self.num_envs], device=self.device)

    def step(self, actions: torch.Tensor):
        if self.fail_at_step is not None and self.step_count >= self.fail_at_step:
            raise RuntimeError("dummy env failure")
        self.last_actions = actions.detach().clone()  # what the policy sampled (tests of its noise)
        self.state.mul_(0.8).add_(0.2 * actions.clamp(-1, 1))
        err = ((self.state - self.target) ** 2).mean(dim=1)
        rewards = torch.exp(-4.0 * err)
        self.episode_length_buf += 1
        time_outs = self.episode_length_buf >= self.max_episode_length
        dones = time_outs.clone()
        self._reset(dones.nonzero(as_tuple=False).flatten())
        self.step_count += 1
        if self.step_count % self.steps_per_iteration == 0:
            self.iteration += 1
            self.level += 1
        extras = {"time_outs": time_outs, "log": {"tracking_error": err.mean(), "/curriculum/vx": self._vx()}}
        return self.get_observations(), rewards, dones, extras


def make_env(cfg, **kwargs) -> DummyEnv:
    return DummyEnv(cfg, **kwargs)
