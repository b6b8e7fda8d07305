"""The paper's three experiments (Result section), driven through the env's scenario API.

Each protocol runs all its scenarios at once, one world per scenario (``num_envs`` = number of
scenarios), with the deterministic policy (the actor's mean), and returns plain records
(:mod:`tailwarp.eval.records`). Scenario control (docs/architecture.md, "Scenario control used by
evaluation"): ``env.reset_all(start)``, ``env.commands.set(...)``, ``env.events.schedule_impulse(...)``,
``env.state`` and ``extras["final_state"]``.

A world's recording stops at its first physical failure (a termination that is not a time-out;
constraint-as-termination rules are switched off by :func:`eval_task_config`). The env's own
time-out is moved past the protocol's horizon, so no world is reset by it.

Settings (defaults = the paper where it says, our choice where it does not; docs/evaluation.md):

* turn: speeds 3.0/3.5/4.0/4.5 m/s commanded from the reset, one +135° heading command at
  ``command_time_s`` = 3.0 s (the speed has settled; inside the training turn window 1.5–7.5 s),
  recorded until 3.0 s after it.
* aerial: drop heights {1.5, 1.75, 2.0, 2.25} m × roll angles {90, 105, 120}°, 3.5 s.
* balance: walking at 1 m/s; one impulse at 2.5 s (the speed has settled) on a grid over (y, z)
  with step 10 N·s and |J| <= 100 N·s (x = 0), plus the x axis at the same step; survived = no
  fall from the start to 3 s after the impulse.
"""

from __future__ import annotations

import copy
import math
from dataclasses import asdict, dataclass, field, fields

import numpy as np
import torch

from . import metrics as M
from .records import AerialTrace, BalancePoint, TurnTrace


# ------------------------------------------------------------------------------------------ settings
@dataclass
class TurnSettings:
    speeds_mps: tuple[float, ...] = (3.0, 3.5, 4.0, 4.5)
    turn_angle_deg: float = 135.0
    command_time_s: float = 3.0
    after_s: float = 3.0
    repeats: int = 1  # episodes per speed, each its own world (own start-state noise); >1 adds `repeats` to metrics.json
    # Each world's command comes at command_time_s + U(0, command_spread_s), one draw per repeat from a
    # generator seeded with spread_seed (repeat k: the same time at every speed and for every checkpoint),
    # rounded to a control step; 0: all at command_time_s. Why: every world runs up from the same
    # standstill, so at a fixed time their gaits are in phase (session 19: all 32 turns of each shipped
    # policy have no foot down 0.08-0.16 s after the command) and the repeats sample one gait phase; a
    # spread of a stride or more samples them all.
    command_spread_s: float = 0.0
    spread_seed: int = 0


@dataclass
class AerialSettings:
    heights_m: tuple[float, ...] = (1.5, 1.75, 2.0, 2.25)
    angles_deg: tuple[float, ...] = (90.0, 105.0, 120.0)
    horizon_s: float = 3.5


@dataclass
class BalanceSettings:
    speed_mps: float = 1.0
    grid_step_Ns: float = 10.0
    max_impulse_Ns: float = 100.0
    x_axis: bool = True
    impulse_time_s: float = 2.5
    window_s: float = 3.0
    # Each grid point's impulse comes at impulse_time_s + U(0, impulse_spread_s), drawn from a generator
    # seeded with impulse_spread_seed (grid point k: the same time for every checkpoint), rounded to a
    # control step; 0: all at impulse_time_s. Why: as in the turn (TurnSettings.command_spread_s), every
    # world walks off from the same standstill, so at a fixed time all pushes meet one phase of the gait.
    impulse_spread_s: float = 0.0
    impulse_spread_seed: int = 0

    def impulses(self) -> np.ndarray:
        """Grid points ``[P, 3]`` (N·s, heading frame): the (y, z) plane with |J| <= max, then the x axis."""
        k = int(math.floor(self.max_impulse_Ns / self.grid_step_Ns + 1e-9))
        v = self.grid_step_Ns * np.arange(-k, k + 1)
        pts = [(0.0, y, z) for y in v for z in v if math.hypot(y, z) <= self.max_impulse_Ns + 1e-9]
        if self.x_axis:
            pts += [(x, 0.0, 0.0) for x in v if x != 0.0]
        return np.array(pts, dtype=float)


@dataclass
class EvalSettings:
    turn: TurnSettings = field(default_factory=TurnSettings)
    aerial: AerialSettings = field(default_factory=AerialSettings)
    balance: BalanceSettings = field(default_factory=BalanceSettings)
    # `eval.actions`: "mean" (the deterministic policy, the default and what results report) or "sample"
    # (actions drawn from the policy's Gaussian with its trained std, seeded by `seed`): a diagnostic for
    # policies that only work with their exploration noise (docs/evaluation.md).
    actions: str = "mean"
    ACTIONS = ("mean", "sample")
    # `eval.hold_arm`: true holds the arm at its nominal pose (its actions set to 0; the legs the policy's):
    # a what-if that separates what the arm's motion does from what its mass does (docs/evaluation.md).
    hold_arm: bool = False
    # `eval.freeze_arm`: true keeps the arm's actions, from the task's event on, at those chosen just before
    # it (turn: from the step before each command, which the policy answers at once; balance: from each
    # push's step, whose action is chosen before the push; aerial: from the first step): the arm stops
    # answering, held by its servos at a pose of the policy's own motion, nearer the legs' training than
    # hold_arm's nominal pose (session 24; docs/evaluation.md). Not with hold_arm.
    freeze_arm: bool = False

    @classmethod
    def from_mapping(cls, m: dict | None) -> "EvalSettings":
        """Overrides, nested ``{"balance": {"grid_step_Ns": 25}}`` or flat ``{"grid_step_Ns": 25}``
        (every setting name belongs to one protocol). Unknown names raise ``KeyError``."""
        s = cls()
        owner = {f.name: task for task in ("turn", "aerial", "balance") for f in fields(getattr(s, task))}
        for key, value in (m or {}).items():
            if key == "actions":
                if str(value) not in cls.ACTIONS:
                    raise ValueError(f"eval.actions={value!r}: choose one of {list(cls.ACTIONS)}")
                s.actions = str(value)
            elif key in ("hold_arm", "freeze_arm"):
                if not isinstance(value, bool) and str(value).lower() not in ("true", "false"):
                    raise ValueError(f"eval.{key}={value!r}: true or false")
                setattr(s, key, value if isinstance(value, bool) else str(value).lower() == "true")
            elif key in ("turn", "aerial", "balance"):
                for sub, v in (value or {}).items():
                    s._set(key, sub, v)
            elif key in owner:
                s._set(owner[key], key, value)
            else:
                raise KeyError(f"eval.{key}: unknown evaluation setting (protocols: turn, aerial, balance; "
                               f"settings: {sorted(owner)})")
        if s.hold_arm and s.freeze_arm:
            raise ValueError("eval.hold_arm and eval.freeze_arm are both true: choose one")
        return s

    def _set(self, task: str, key: str, value) -> None:
        node = getattr(self, task)
        names = {f.name for f in fields(node)}
        if key not in names:
            raise KeyError(f"eval.{task}.{key}: unknown setting (known: {sorted(names)})")
        default = getattr(node, key)
        if isinstance(default, tuple):
            value = tuple(float(v) for v in (value if isinstance(value, (list, tuple)) else [value]))
        elif isinstance(default, bool):
            value = value if isinstance(value, bool) else str(value).lower() in ("1", "true", "yes")
        else:
            value = type(default)(value)
        setattr(node, key, value)

    def for_task(self, task: str) -> dict:
        return asdict(getattr(self, task))

    def num_scenarios(self, task: str) -> int:
        if task == "turn":
            return len(self.turn.speeds_mps) * self.turn.repeats
        if task == "aerial":
            return len(self.aerial.heights_m) * len(self.aerial.angles_deg)
        if task == "balance":
            return len(self.balance.impulses())
        raise ValueError(f"unknown task {task!r}; expected turn, aerial or balance")


# ------------------------------------------------------------------------------- config for the env
CONSTRAINT_TERMINATION_FNS = ("constraint_exceeds",)


def _null_constraint_rules(terms) -> list[str]:
    names = []
    if not terms:
        return names
    for name in list(terms.keys()):
        spec = terms[name]
        if spec is not None and str(spec.get("fn", name)) in CONSTRAINT_TERMINATION_FNS:
            terms[name] = None
            names.append(str(name))
    return names


def eval_task_config(cfg):
    """A copy of ``cfg`` for evaluation. Returns ``(cfg, names of the rules switched off)``.

    * The constraint-as-termination rules of the task are switched off (``task.terminations.<name> =
      null`` for every rule whose ``fn`` is ``constraint_exceeds``, also in per-stage overrides), so
      only physical failures end an episode.
    * ``sim.max_bad_fraction = 1``: a world whose simulation diverges is ended as a failure (the env
      does that) and counted (``diverged_worlds`` in results.md) instead of aborting the evaluation.
    """
    from omegaconf import OmegaConf, open_dict

    cfg = copy.deepcopy(cfg)
    names = []
    with open_dict(cfg):
        if cfg.get("sim") is not None:
            cfg.sim.max_bad_fraction = 1.0
        names += _null_constraint_rules(cfg.task.get("terminations"))
        for stage in (cfg.task.get("stages") or {}).values():
            if stage is not None and stage.get("terminations") is not None:
                names += _null_constraint_rules(stage.terminations)
    OmegaConf.set_readonly(cfg, False)
    return cfg, sorted(set(names))


def folder_eval_config(folder):
    """The evaluation config of a run or zoo folder: its ``config.yaml`` on the CPU, through
    :func:`eval_task_config` (constraint rules off). Used by the diagnosis scripts."""
    from pathlib import Path

    from omegaconf import OmegaConf

    path = Path(folder) / "config.yaml"
    if not path.is_file():
        raise FileNotFoundError(f"{folder}: no config.yaml (expected a run folder or a runs/zoo/<task>-<robot>/ folder)")
    cfg = OmegaConf.load(path)
    cfg.device = "cpu"
    return eval_task_config(cfg)[0]


# --------------------------------------------------------------------------------------------- rollout
STATE_KEYS = ("base_pos_w", "base_yaw", "tilt_rad", "foot_contact", "nonfoot_contact")


@dataclass
class Rollout:
    """Full-rate recording: ``t [T+1]`` (0 = after the reset) and ``state[key] [T+1, N, ...]``;
    ``fell_step [N]``: index into ``t`` of the first physical failure, or -1; ``diverged [N]``: the
    simulation of that world blew up (NaN/overflow) before its first failure (counted as one)."""

    t: np.ndarray
    state: dict
    fell_step: np.ndarray
    diverged: np.ndarray

    def world(self, key: str, i: int) -> np.ndarray:
        """World ``i``'s samples of ``key`` up to and including its failure."""
        end = self.fell_step[i] + 1 if self.fell_step[i] >= 0 else self.t.size
        return self.state[key][:end, i]

    def world_t(self, i: int) -> np.ndarray:
        end = self.fell_step[i] + 1 if self.fell_step[i] >= 0 else self.t.size
        return self.t[:end]

    def fell_at_s(self, i: int) -> float | None:
        return float(self.t[self.fell_step[i]]) if self.fell_step[i] >= 0 else None


def _snapshot(src) -> dict:
    get = (lambda k: src[k]) if isinstance(src, dict) else (lambda k: getattr(src, k))
    return {k: get(k).detach().to("cpu").numpy().copy() for k in STATE_KEYS}


def rollout(env, policy, steps: int, obs=None) -> Rollout:
    """Step every world ``steps`` control steps with ``policy(obs) -> actions``; record the state.

    The env's time-out is moved past the horizon. Samples after a world's first failure are kept in
    the arrays (the env has reset that world) but :meth:`Rollout.world` cuts them off.
    """
    n = env.num_envs
    env.max_episode_length = max(int(env.max_episode_length), steps + 2)
    obs = env.get_observations() if obs is None else obs
    records = [_snapshot(env.state)]
    fell_step = np.full(n, -1, dtype=np.int64)
    diverged = np.zeros(n, dtype=bool)
    with torch.inference_mode():
        for k in range(1, steps + 1):
            actions = policy(obs)
            obs, _, dones, extras = env.step(actions.to(env.device))
            records.append(_snapshot(extras.get("final_state") or env.state))
            time_outs = extras.get("time_outs")
            failed = dones.bool() if time_outs is None else dones.bool() & ~time_outs.bool()
            if time_outs is not None and bool(time_outs.bool().any()):
                raise RuntimeError(f"the env timed out at step {k} of {steps}: the horizon exceeds its episode length")
            new = failed.to("cpu").numpy() & (fell_step < 0)
            bad = extras.get("bad_worlds")
            if bad is not None:
                diverged |= new & bad.bool().to("cpu").numpy()
            fell_step[new] = k
    t = env.dt * np.arange(steps + 1)
    state = {key: np.stack([r[key] for r in records]) for key in STATE_KEYS}
    return Rollout(t, state, fell_step, diverged)


def _t(env, values, dtype=torch.float32):
    return torch.as_tensor(np.asarray(values), dtype=dtype, device=env.device)


def _steps(env, seconds: float) -> int:
    return int(round(seconds / env.dt))


# ------------------------------------------------------------------------------------------- protocols
def run_turn(env, policy, s: TurnSettings, worlds=None) -> tuple[list[TurnTrace], dict]:
    """The turn protocol: world ``i`` runs at ``worlds[i] = (speed, repeat)`` (default: every speed of
    ``s`` times ``range(s.repeats)``); repeat k's command comes at :func:`command_steps`'s time k."""
    if s.repeats < 1:
        raise ValueError(f"eval.turn.repeats must be >= 1, got {s.repeats}")
    runs = [(v, k) for v in s.speeds_mps for k in range(s.repeats)] if worlds is None else [(float(v), int(k)) for v, k in worlds]
    speeds = [v for v, _ in runs]
    n = len(runs)
    _check_worlds(env, n, "turn")
    env.reset_all()
    turn_steps = command_steps(env, s, [k for _, k in runs])
    angle = math.radians(s.turn_angle_deg)
    env.commands.set(vx=_t(env, speeds), vy=_t(env, np.zeros(n)), turn_angle_rad=_t(env, np.full(n, angle)),
                     turn_step=_t(env, turn_steps, torch.long))
    heading0 = env.commands.heading0.detach().to("cpu").numpy().astype(float).copy()
    ro = rollout(env, policy, int(turn_steps.max()) + _steps(env, s.after_s))
    return [TurnTrace(float(v), ro.world_t(i), ro.world("base_pos_w", i)[:, :2], ro.world("base_yaw", i),
                      float(turn_steps[i] * env.dt), float(heading0[i]), float(heading0[i] + angle), ro.fell_at_s(i), repeat=k)
            for i, (v, k) in enumerate(runs)], _info(ro)


def command_steps(env, s: TurnSettings, repeat_of_world) -> np.ndarray:
    """`[n]` control step of each world's turn command: command_time_s, plus U(0, command_spread_s) drawn
    from spread_seed, one draw per repeat index (``repeat_of_world[i]`` of world i), rounded to a step.
    Repeat k's command comes at the same time at every speed and in every checkpoint's evaluation."""
    if s.command_spread_s < 0:
        raise ValueError(f"eval.turn.command_spread_s must be >= 0, got {s.command_spread_s}")
    k = np.asarray(repeat_of_world, dtype=np.int64)
    extra = (np.random.default_rng(s.spread_seed).uniform(0.0, s.command_spread_s, int(k.max()) + 1)[k]
             if s.command_spread_s > 0 else np.zeros(k.size))
    return np.array([_steps(env, s.command_time_s + e) for e in extra], dtype=np.int64)


def run_aerial(env, policy, s: AerialSettings) -> tuple[list[AerialTrace], dict]:
    cells = [(h, a) for h in s.heights_m for a in s.angles_deg]
    _check_worlds(env, len(cells), "aerial")
    obs = env.reset_all(start={"height_m": _t(env, [c[0] for c in cells]), "angle_deg": _t(env, [c[1] for c in cells])})
    ro = rollout(env, policy, _steps(env, s.horizon_s), obs)
    return [AerialTrace(float(h), float(a), ro.world_t(i), ro.world("tilt_rad", i), ro.world("foot_contact", i),
                        ro.world("nonfoot_contact", i), ro.fell_at_s(i))
            for i, (h, a) in enumerate(cells)], _info(ro)


def run_balance(env, policy, s: BalanceSettings) -> tuple[list[BalancePoint], dict]:
    J = s.impulses()
    n = J.shape[0]
    _check_worlds(env, n, "balance")
    if getattr(env, "events", None) is None:
        raise ValueError("the balance protocol needs the task's impulse event (task.events.impulse)")
    env.reset_all()
    at = impulse_steps(env, s, n)
    env.commands.set(vx=_t(env, np.full(n, s.speed_mps)), vy=_t(env, np.zeros(n)),
                     turn_angle_rad=_t(env, np.zeros(n)), turn_step=_t(env, np.full(n, -1), torch.long))
    env.events.schedule_impulse(_t(env, J), _t(env, at, torch.long))
    ro = rollout(env, policy, int(at.max()) + _steps(env, s.window_s))
    out = []
    for i in range(n):
        t_imp = float(at[i] * env.dt)
        fell = np.zeros(ro.t.size, dtype=bool)
        if ro.fell_step[i] >= 0:
            fell[ro.fell_step[i]] = True
        # from the start: a policy that falls before the impulse has not survived it either
        ok = M.survived(ro.t, fell, t_imp, s.window_s, t_start=0.0)
        fell_at = ro.fell_at_s(i)
        speed = (None if fell_at is not None and fell_at <= t_imp else
                 M.speed_before_mps(ro.world_t(i), ro.world("base_pos_w", i)[:, :2], t_imp))
        out.append(BalancePoint(tuple(float(v) for v in J[i]), ok, t_imp, fell_at, speed))
    return out, _info(ro)


def impulse_steps(env, s: BalanceSettings, n: int) -> np.ndarray:
    """`[n]` control step of each grid point's impulse: impulse_time_s, plus U(0, impulse_spread_s) drawn
    from impulse_spread_seed, one draw per grid point, rounded to a step."""
    if s.impulse_spread_s < 0:
        raise ValueError(f"eval.balance.impulse_spread_s must be >= 0, got {s.impulse_spread_s}")
    extra = (np.random.default_rng(s.impulse_spread_seed).uniform(0.0, s.impulse_spread_s, n)
             if s.impulse_spread_s > 0 else np.zeros(n))
    return np.array([_steps(env, s.impulse_time_s + e) for e in extra], dtype=np.int64)


def turn_freeze_steps(env, s: TurnSettings, repeat_of_world=None) -> np.ndarray:
    """`[n]` the step before each world's turn command, in run_turn's world order (``repeat_of_world``
    as command_steps' where run_turn was given ``worlds``): the policy sees the command from its own
    step on and its arm answers at once, so eval.freeze_arm keeps this step's."""
    if repeat_of_world is None:
        repeat_of_world = [k for _ in s.speeds_mps for k in range(s.repeats)]
    return np.maximum(command_steps(env, s, repeat_of_world) - 1, 0)


def freeze_steps(env, task: str, s: EvalSettings) -> np.ndarray:
    """`[n]` the control step from which ``eval.freeze_arm`` keeps each world's arm actions, in the task's
    protocol's world order (EvalSettings.freeze_arm)."""
    if task == "turn":
        return turn_freeze_steps(env, s.turn)
    if task == "balance":
        return impulse_steps(env, s.balance, s.balance.impulses().shape[0])
    if task == "aerial":
        return np.zeros(len(s.aerial.heights_m) * len(s.aerial.angles_deg), dtype=np.int64)
    raise ValueError(f"no protocol for task {task!r}")


PROTOCOLS = {"turn": ("turn", run_turn), "aerial": ("aerial", run_aerial), "balance": ("balance", run_balance)}


def _info(ro: Rollout) -> dict:
    return {"worlds": int(ro.fell_step.size), "fell_worlds": int((ro.fell_step >= 0).sum()),
            "diverged_worlds": int(ro.diverged.sum())}


def _check_worlds(env, n: int, task: str) -> None:
    if env.num_envs != n:
        raise ValueError(f"the {task} protocol has {n} scenarios but the env has {env.num_envs} worlds")
