"""`TailwarpEnv`: N worlds on mujoco_warp seen by rsl_rl 5.5 as one `VecEnv`.

One control step (`step`), all batched on `device`, no Python loop over worlds, no host sync
(the curriculum and the bad-world limit read their numbers back once per PPO iteration):
    actions → q_des = q_nominal + action_scale·a (arm held at nominal if `robot.arm_locked`)
    → events (impulse pulses) → physics substeps (one captured graph; MuJoCo position actuators
    apply τ = clip(Kp (q_des − q) − Kd q̇, ±τ_max) at every substep) → derived state
    → terminations → rewards → auto-reset of finished worlds → observations.

The task is entirely config (`conf/task/<name>.yaml`, with per-stage overrides in `task.stages`):
which commands, sections, start states, events, observation terms, reward terms and termination
rules it uses. See docs/architecture.md for the public surface.
"""

from __future__ import annotations

import math

import torch
from omegaconf import DictConfig, OmegaConf
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from tailwarp.curriculum import build_curriculum
from tailwarp.managers import ObservationManager, RewardManager, TerminationManager
from tailwarp.robots import build_robot
from tailwarp.sim import BatchedSim, SimOptions, SimulationError
from tailwarp.state import RobotState
from tailwarp.tasks.clearance import GeomExtent
from tailwarp.tasks.com_motion import ComMotion
from tailwarp.tasks.commands import Commands
from tailwarp.tasks.events import ImpulseEvent
from tailwarp.tasks.feet import FootTimers
from tailwarp.tasks.sections import Sections
from tailwarp.tasks.start_states import StartStates


def task_config_for_stage(task_cfg: DictConfig, stage: int) -> DictConfig:
    """The task config with `task.stages.<stage>` merged over it (a new object; inputs untouched)."""
    stages = task_cfg.get("stages") or {}
    key = str(stage)
    if key not in stages:
        raise ValueError(f"task {task_cfg.name!r} has no stage {stage}; its stages are {sorted(stages)}")
    base = OmegaConf.masked_copy(task_cfg, [k for k in task_cfg if k != "stages"])
    return OmegaConf.merge(base, stages[key])


def sim_options(sim_cfg) -> tuple[SimOptions, int]:
    """Simulation options and the decimation (physics steps per control step) from `cfg.sim`."""
    ratio = float(sim_cfg.control_dt) / float(sim_cfg.timestep)
    substeps = int(round(ratio))
    if substeps < 1 or abs(ratio - substeps) > 1e-6:
        raise ValueError(
            f"sim.control_dt={sim_cfg.control_dt} must be a whole multiple of sim.timestep={sim_cfg.timestep}"
        )
    options = SimOptions(
        substeps=substeps,
        nconmax=int(sim_cfg.nconmax),
        njmax=int(sim_cfg.njmax),
        max_bad_fraction=float(sim_cfg.get("max_bad_fraction", 0.05)),
        max_abs_qvel=float(sim_cfg.get("max_abs_qvel", 1.0e3)),
    )
    return options, substeps


class TailwarpEnv(VecEnv):
    """See the module docstring. Shapes: N = `num_envs`, A = `num_actions`, nu = actuated joints."""

    def __init__(self, cfg: DictConfig, num_envs: int | None = None, device: str | None = None, seed: int | None = None):
        self.cfg = cfg
        self.stage = int(cfg.stage.index)
        self.task_cfg = task_config_for_stage(cfg.task, self.stage)
        task = self.task_cfg
        self.num_envs = int(num_envs if num_envs is not None else cfg.num_envs)
        self.seed = int(seed if seed is not None else cfg.seed)
        self.generator = None  # set after the device is known

        # robot and simulation
        self.robot = build_robot(cfg.robot, cfg.sim)
        options, substeps = sim_options(cfg.sim)
        self.sim = BatchedSim(self.robot.mjm, self.num_worlds_check(self.num_envs), device or cfg.device, options)
        self.device = self.sim.device
        self.dt = float(cfg.sim.control_dt)
        self.decimation = substeps
        self.generator = torch.Generator(device=self.device)
        self.generator.manual_seed(self.seed)
        self.max_episode_length = int(math.ceil(float(task.episode_length_s) / self.dt))
        self.episode_length_buf = torch.zeros(self.num_envs, dtype=torch.long, device=self.device)

        # actuated joints and actions
        dev, n = self.device, self.num_envs
        as_t = lambda a, dt=torch.float32: torch.tensor(a, dtype=dt, device=dev)  # noqa: E731
        self.nominal_joint_pos = as_t(self.robot.nominal_joint_pos)
        self.nominal_base_height = float(self.robot.nominal_base_height)
        self.leg_ids = as_t(self.robot.leg_ids, torch.long)
        self.arm_ids = as_t(self.robot.arm_ids, torch.long)
        self.all_ids = torch.arange(self.nominal_joint_pos.shape[0], device=dev)
        self.arm_locked = bool(cfg.robot.get("arm_locked", False)) and len(self.robot.arm_ids) > 0
        self.action_ids = self.leg_ids if self.arm_locked else self.all_ids
        self.num_actions = int(self.action_ids.shape[0])
        self.action_scale = float(task.action.scale)
        self.action_clip = float(task.action.clip)
        nu = self.nominal_joint_pos.shape[0]
        self.q_des = self.nominal_joint_pos.expand(n, nu).clone()
        self.q_des_prev = self.q_des.clone()
        self.foot_radius = float(self.robot.mjm.geom_size[self.robot.foot_geom_ids[0], 0])
        self.arm_geoms = GeomExtent.of_bodies(self.robot.mjm, self.robot.arm_body_ids, dev)  # arm_floor_clearance

        # task components
        self.state = RobotState(self.sim, self.robot, dev)
        self.commands = Commands(n, dev, task.commands, self.dt, self.generator)
        self.start = StartStates(task.start, self.robot, dev, self.generator)
        self.feet = FootTimers(n, dev, self.dt)
        self.com = ComMotion(n, dev, self.dt)
        self.sections = Sections(task.sections, self)
        impulse_cfg = (task.get("events") or {}).get("impulse")
        self.events = ImpulseEvent(impulse_cfg, self, self.generator) if impulse_cfg else None
        self.joint_pos_hist = [self.q_des.clone(), self.q_des.clone()]
        self.observations = ObservationManager(self, task.observations.groups, task.observations.get("noise"), self.generator)
        self.rewards = RewardManager(self, task.rewards, self.sections.names)
        self.terminations = TerminationManager(self, task.terminations, self.sections.names)
        self.curriculum = build_curriculum(cfg.curriculum)
        self.num_steps_per_env = int(cfg.agent.num_steps_per_env)
        self._apply_curriculum()

        # bookkeeping for logs (tensors, read by rsl_rl once per iteration)
        self._iter_steps = 0
        self._iter_reward = torch.zeros((), device=dev)
        self._iter_done = torch.zeros((), device=dev)
        self._iter_timeouts = torch.zeros((), device=dev)
        self._iter_term_sums = torch.zeros(len(self.rewards.terms), device=dev)
        self._iter_term_steps = torch.zeros(len(self.rewards.terms), device=dev)  # sum of k·f per term over the iteration
        self._iter_causes = torch.zeros(len(self.terminations.names), device=dev)
        self._iter_bad = torch.zeros((), device=dev)
        self._iter_ep_len = torch.zeros((), device=dev)
        self._worst_bad_step = torch.zeros((), dtype=torch.long, device=dev)
        self.total_bad_worlds = 0
        # NaN/inf seen in each observation group this iteration: rsl_rl's check_for_nan without its host
        # reads at every step (read back with the other logs, once per iteration)
        self._iter_nonfinite_obs = torch.zeros(len(self.observations.groups), dtype=torch.bool, device=dev)
        self.keep_final_state = False  # set True to get extras["final_state"] (copies, so off in training)
        if bool(cfg.get("env_compile", False)):
            self.compile_torch_side()

        self.reset_all()

    def compile_torch_side(self) -> None:
        """`env_compile=true`: fuse the per-step torch work with torch.compile (static shapes, no
        recompiles: the shapes never change and the terms read no Python numbers that change).

        Compiled: the state derivation (run twice per step: after physics and after resets) and the
        observation, reward and termination managers' `compute`. Not compiled: the physics (already one
        captured warp graph) and the reset sampling (it draws from the env's torch.Generator)."""
        self.state.compile()
        for manager in (self.observations, self.rewards, self.terminations):
            manager.compute = torch.compile(manager.compute, dynamic=False)

    @staticmethod
    def num_worlds_check(n: int) -> int:
        if n < 1:
            raise ValueError(f"num_envs must be >= 1, got {n}")
        return n

    # ------------------------------------------------------------------ VecEnv
    def get_observations(self) -> TensorDict:
        obs = self.observations.compute()
        return TensorDict(obs, batch_size=[self.num_envs], device=self.device)

    def step(self, actions: torch.Tensor):
        """`actions [N, A]` → `(obs, rewards [N], dones [N], extras)`; finished worlds are reset inside."""
        a = actions.clamp(-self.action_clip, self.action_clip)
        self.q_des_prev.copy_(self.q_des)
        q_des = self.nominal_joint_pos.expand_as(self.q_des).clone()
        q_des[:, self.action_ids] += self.action_scale * a
        self.q_des.copy_(q_des)
        self.sim.ctrl.copy_(self.q_des)
        if self.events is not None:
            self.events.apply(self.episode_length_buf)

        self.sim.step()
        self.state.update()
        self.episode_length_buf += 1
        self.feet.update(self.state.foot_contact)
        self.com.update(self.state.com_pos_w, self.state.base_lin_vel_w)
        self.commands.update(self.episode_length_buf, self.state.base_pos_w[:, :2])

        bad = self.sim.bad_worlds()
        self._worst_bad_step = torch.maximum(self._worst_bad_step, bad.sum())  # checked once per iteration
        section_masks = self.sections.masks()
        terminated, time_outs, penalty, fired = self.terminations.compute(section_masks)
        # a bad world's numbers are garbage: no reward, ended as a failure (not a time-out)
        terminated = terminated | bad
        time_outs = time_outs & ~bad
        reward = self.rewards.compute(section_masks) + penalty
        reward = torch.where(bad, torch.zeros_like(reward), torch.nan_to_num(reward))
        dones = terminated | time_outs

        extras = {"time_outs": time_outs, "termination": {k: fired[:, i] for i, k in enumerate(self.terminations.names)}}
        if self.keep_final_state:  # evaluation: the state of worlds before their auto-reset
            extras["final_state"] = self.state.snapshot()
        extras["bad_worlds"] = bad
        self._accumulate_logs(reward, dones, time_outs, fired, bad)
        self._reset(dones)
        obs = self.get_observations()
        self._iter_nonfinite_obs |= torch.stack([~torch.isfinite(v).all() for v in obs.values()])
        self._roll_history()
        extras["log"] = self._iteration_logs()
        return obs, reward, dones, extras

    # ------------------------------------------------------------------ resets
    def reset_all(self, start: dict | None = None) -> TensorDict:
        """Reset every world (optionally with a fixed drop `start={"height_m": [N], "angle_deg": [N]}`)."""
        mask = torch.ones(self.num_envs, dtype=torch.bool, device=self.device)
        self._reset(mask, start)
        self.joint_pos_hist = [self.state.joint_pos.clone(), self.state.joint_pos.clone()]
        return self.get_observations()

    def _reset(self, mask: torch.Tensor, start: dict | None = None) -> None:
        start = start or {}
        qpos, qvel, yaw = self.start.sample(self.num_envs, start.get("height_m"), start.get("angle_deg"))
        self.sim.reset_worlds(mask, qpos, qvel)
        self.rewards.episode_sums.masked_fill_(mask[:, None], 0.0)
        self.episode_length_buf.masked_fill_(mask, 0)
        nominal = self.nominal_joint_pos.expand_as(self.q_des)
        self.q_des.copy_(torch.where(mask[:, None], nominal, self.q_des))
        self.q_des_prev.copy_(torch.where(mask[:, None], nominal, self.q_des_prev))
        self.feet.reset(mask)
        self.com.reset(mask)
        self.sections.reset(mask)
        self.commands.resample(mask, yaw)
        if self.events is not None:
            self.events.reset(mask)
        self.state.update()
        self.commands.update(self.episode_length_buf, self.state.base_pos_w[:, :2])  # the reset's position
        for h in self.joint_pos_hist:
            h.copy_(torch.where(mask[:, None], self.state.joint_pos, h))

    def spread_episode_starts(self) -> None:
        """Move every world's episode clock to a random step in [0, max_episode_length), with its pending
        turn command and pushes delayed by as much, so that each world's first episode is shortened and
        its time-outs no longer come all at once (`spread_episode_starts=true`; rsl_rl's
        `init_at_random_ep_len`, in place and with the schedules kept relative to the episode)."""
        steps = torch.randint(0, int(self.max_episode_length), (self.num_envs,), device=self.device,
                              generator=self.generator, dtype=self.episode_length_buf.dtype)
        self.episode_length_buf.copy_(steps)
        self.commands.shift(steps.long())
        if self.events is not None:
            self.events.shift(steps.long())

    def _roll_history(self) -> None:
        self.joint_pos_hist[1].copy_(self.joint_pos_hist[0])
        self.joint_pos_hist[0].copy_(self.state.joint_pos)

    # ------------------------------------------------------------------ curriculum and logs
    def _apply_curriculum(self) -> None:
        values = self.curriculum.values()
        if "vx_mps" in values:
            self.commands.vx_override = float(values["vx_mps"])
        if "turn_window_steps" in values:
            self.commands.turn_window_steps = int(values["turn_window_steps"])
        if "impulse_scale" in values:
            if self.events is None:
                raise ValueError(f"curriculum {self.curriculum.name!r} scales impulses, but task "
                                 f"{self.cfg.task.name!r} has no task.events.impulse")
            self.events.magnitude_scale = float(values["impulse_scale"])
        if "drop_scale" in values:
            low = self.curriculum.cfg.get("per_drop_min")
            self.start.set_drop_scale(float(values["drop_scale"]), float(self.curriculum.cfg.easy_height_m),
                                      None if low is None else float(low))

    def _accumulate_logs(self, reward, dones, time_outs, fired, bad) -> None:
        self._iter_reward += reward.sum()
        d = dones.float()
        self._iter_done += d.sum()
        self._iter_timeouts += time_outs.float().sum()
        self._iter_term_sums += (self.rewards.episode_sums * d[:, None]).sum(dim=0)
        self._iter_term_steps += self.rewards.last_values.sum(dim=0)
        self._iter_causes += (fired.float() * d[:, None]).sum(dim=0)
        self._iter_bad += bad.float().sum()
        self._iter_ep_len += (self.episode_length_buf.float() * d).sum()
        self._iter_steps += 1

    def _check_finite_observations(self) -> None:
        """Raise `SimulationError` when an observation group held NaN or inf at a step of this iteration.
        Bad worlds are reset before they are observed, so this means an observation term went wrong."""
        flags = self._iter_nonfinite_obs.tolist()
        self._iter_nonfinite_obs.zero_()
        if any(flags):
            groups = [g for g, f in zip(self.observations.groups, flags) if f]
            raise SimulationError(f"observation group(s) {groups} held NaN or inf values at a step of this "
                                  f"iteration in worlds the simulation did not flag as diverged: an observation "
                                  f"term ({', '.join(n for g in groups for n, _ in self.observations.groups[g])}) "
                                  f"produced them")

    def _iteration_logs(self) -> dict:
        """Empty except on the last step of a PPO iteration, where it holds that iteration's means.

        rsl_rl averages each key over the steps that carry it, so one entry per iteration is exact.
        """
        if self._iter_steps < self.num_steps_per_env:
            return {}
        worst = int(self._worst_bad_step.item())
        self._worst_bad_step.zero_()
        self.sim.check_bad_count(worst)
        self._check_finite_observations()
        mean_reward = (self._iter_reward / (self._iter_steps * self.num_envs)).item()
        ended, timeouts = self._iter_done.item(), self._iter_timeouts.item()
        pushes = self.events.take_started_count() if self.events is not None else 0
        stats = {"episode_survival": timeouts / ended if ended > 0 else None,
                 "push_survival": min(1.0, max(0.0, 1.0 - (ended - timeouts) / pushes)) if pushes > 0 else None}
        survival_keys = list(stats)
        # mean k·f of each reward term per world-step of the iteration (a curriculum gate may read one)
        term_means = (self._iter_term_steps / (self._iter_steps * self.num_envs)).tolist()
        stats["reward_term_step_mean"] = dict(zip(self.rewards.names, term_means))
        log = {}
        if ended > 0:  # per-episode means only where an episode ended: no episode is not an episode of length 0
            episodes = self._iter_done
            log.update({f"Episode_Reward/{k}": self._iter_term_sums[i] / episodes for i, k in enumerate(self.rewards.names)})
            log.update({f"Episode_Termination/{k}": self._iter_causes[i] / episodes for i, k in enumerate(self.terminations.names)})
            log["Episode/length_s"] = self._iter_ep_len / episodes * self.dt
        log["Episode/ended"] = torch.tensor(float(ended))
        log["Train/mean_step_reward"] = torch.tensor(mean_reward)
        for key in survival_keys:
            if stats[key] is not None:
                log[f"Episode/{key}"] = torch.tensor(stats[key])
        bad = int(self._iter_bad.item())
        self.total_bad_worlds += bad
        log["Sim/bad_worlds"] = torch.tensor(float(bad))
        self.curriculum.on_iteration_end(mean_reward, stats)
        self._apply_curriculum()
        log.update({f"Curriculum/{k}": torch.tensor(float(v)) for k, v in self.curriculum.values().items()})
        self._iter_steps = 0
        for buf in (self._iter_reward, self._iter_done, self._iter_timeouts, self._iter_term_sums, self._iter_term_steps,
                    self._iter_causes, self._iter_bad, self._iter_ep_len):
            buf.zero_()
        return log

    # ------------------------------------------------------------------ public helpers
    def observation_layout(self) -> dict:
        """Which terms (and dims) make each observation group, and which joints the actions drive."""
        names = self.robot.actuated_joint_names
        return {
            **{g: [list(x) for x in terms] for g, terms in self.observations.layout.items()},
            "actions": [names[i] for i in self.action_ids.tolist()],
        }

    def curriculum_state(self) -> dict:
        return self.curriculum.state_dict()

    def load_curriculum_state(self, state: dict) -> None:
        """Restore a checkpoint's curriculum. A checkpoint of another curriculum (an override, or a new
        default, on resume: the manifest's `resumes` records it) is reported, and this one starts fresh."""
        saved = state.get("name", self.curriculum.name)
        if saved != self.curriculum.name:
            print(f"[tailwarp] the checkpoint's curriculum was {saved!r}, this run uses "
                  f"{self.curriculum.name!r}: it starts from its initial state", flush=True)
        else:
            self.curriculum.load_state_dict(state)
        self._apply_curriculum()

    def set_iteration(self, iteration: int) -> None:
        """Align the curriculum's iteration counter with the runner's (fresh runs: 0; resumes: the saved one)."""
        self.curriculum.iteration = int(iteration)
        self._apply_curriculum()

    def close(self) -> None:
        self.sim.close()


def make_env(cfg: DictConfig, **overrides) -> TailwarpEnv:
    """Build the env from the full composed config (`num_envs`, `device`, `seed` may be overridden)."""
    return TailwarpEnv(cfg, **overrides)
