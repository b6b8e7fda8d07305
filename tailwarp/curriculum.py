"""Curricula over training iterations: what they schedule and the state they carry across resumes.

A curriculum is told once per PPO iteration the iteration index, that iteration's mean per-step
total reward (averaged over all worlds and the `num_steps_per_env` steps of the rollout) and its
`stats` (each None when undefined in the iteration):
- `episode_survival`: the fraction of the episodes that ended in the iteration by time-out;
- `push_survival`: 1 − falls / pushes, falls = episodes ended by a failure, pushes = impulse pulses
  started in the iteration (clipped to [0, 1]);
- `reward_term_step_mean`: each reward term's mean k·f per world-step of the iteration (what a `gate` reads);
and answers with values the task uses:
- `vx_mps`: the forward-speed command (replaces the task's sampled range), or absent;
- `turn_window_steps`: the window in control steps in which the turn command is issued, or absent;
- `impulse_scale`: a factor on the impulse magnitudes of `task.events.impulse`, or absent;
- `drop_scale`: how hard the aerial training drops are (0: upright from `easy_height_m`, 1: the task's), or absent.

`conf/curriculum/` options: `none`, `iteration_sigmoid` (paper eq. 2, stage 1), `reward_step`
(paper eqs. 3–4, stage 2), `impulse_scale` (ours, for balance: not in the paper), `drop_scale` (ours, for
aerial: not in the paper). Its `state_dict()`
holds plain Python numbers, saved in every checkpoint and in `manifest.json`, and restored on resume.
"""

from __future__ import annotations

import math


def logistic(x: float, base: float, amplitude: float, rate: float, midpoint: float) -> float:
    """base + amplitude / (1 + exp(−rate·(x − midpoint)))."""
    return base + amplitude / (1.0 + math.exp(-rate * (x - midpoint)))


def checked_gate(name: str, gate):
    """A curriculum's `gate` node ({term, min_step_mean}, or None), checked for its keys."""
    if gate is not None and ("term" not in gate or "min_step_mean" not in gate):
        raise ValueError(f"curriculum {name}: gate needs `term` and `min_step_mean`, got {dict(gate)}")
    return gate


def gate_open(name: str, gate, stats: dict | None) -> bool:
    """Whether the iteration's mean k·f per world-step of `gate.term` (`stats["reward_term_step_mean"]`)
    is at least `gate.min_step_mean`; always open without a gate, closed where the means are missing."""
    if gate is None:
        return True
    means = (stats or {}).get("reward_term_step_mean")
    if means is None:
        return False
    term = str(gate.term)
    if term not in means:
        raise ValueError(f"curriculum {name}: gate.term={term!r} is not a reward term of this task; "
                         f"its terms are {sorted(means)}")
    return means[term] >= float(gate.min_step_mean)


class Curriculum:
    """No schedule: the task's own command ranges are used."""

    name = "none"

    def __init__(self, cfg=None):
        self.cfg = cfg
        self.iteration = 0

    def values(self) -> dict[str, float]:
        return {}

    def on_iteration_end(self, mean_reward: float, stats: dict | None = None) -> None:
        self.iteration += 1

    def state_dict(self) -> dict:
        return {"name": self.name, "iteration": self.iteration, **self.values()}

    def load_state_dict(self, state: dict) -> None:
        if state.get("name", self.name) != self.name:
            raise ValueError(f"curriculum state is for {state.get('name')!r}, this run uses {self.name!r}")
        self.iteration = int(state.get("iteration", 0))


class IterationSigmoid(Curriculum):
    """V_x = base + amplitude / (1 + exp(−rate·(iteration − midpoint))) (paper eq. 2: 1.0, 1.5, 0.008, 500)."""

    name = "iteration_sigmoid"

    def values(self) -> dict[str, float]:
        v = self.cfg.vx
        return {"vx_mps": logistic(self.iteration, v.base, v.amplitude, v.rate, v.midpoint)}


class RewardStep(Curriculum):
    """reward_step += 1 whenever an iteration's mean total reward exceeds `threshold` (4.75);
    V_x = 1.77 + 2.73 / (1 + exp(−0.01·(reward_step − 100))) (eq. 3);
    turn window = base + min(cap, reward_step) = 1 + min(300, reward_step) control steps (eq. 4).
    Optional `gate` (ours): promote only while one reward term's per-step mean stays above a floor."""

    name = "reward_step"

    def __init__(self, cfg):
        super().__init__(cfg)
        self.reward_step = 0
        # `gate` (ours; null = the paper): also require the iteration's mean k·f per world-step of one reward
        # term (`stats["reward_term_step_mean"][term]`) to be at least `min_step_mean`.
        self.gate = checked_gate(self.name, cfg.get("gate"))

    def on_iteration_end(self, mean_reward: float, stats: dict | None = None) -> None:
        if mean_reward > float(self.cfg.threshold) and gate_open(self.name, self.gate, stats):
            self.reward_step += 1
        super().on_iteration_end(mean_reward, stats)

    def values(self) -> dict[str, float]:
        v, w = self.cfg.vx, self.cfg.command_range
        return {
            "vx_mps": logistic(self.reward_step, v.base, v.amplitude, v.rate, v.midpoint),
            "turn_window_steps": int(w.base + min(int(w.cap), self.reward_step)),
        }

    def state_dict(self) -> dict:
        return {**super().state_dict(), "reward_step": self.reward_step}

    def load_state_dict(self, state: dict) -> None:
        super().load_state_dict(state)
        self.reward_step = int(state.get("reward_step", 0))


class SurvivalScale(Curriculum):
    """A difficulty factor driven by survival (ours; the paper gives balance and aerial no curriculum).

    `scale` starts at `start`, grows by `step` after every iteration whose survival (`stats[signal]`:
    `push_survival` or `episode_survival`) is at least `promote_at`, shrinks by `step` after one below
    `demote_below` (null: never), and stays within [`start`, `max`]. Iterations where the signal is
    undefined (no push, or no episode ended) leave it unchanged, and so do the first
    `settle_iterations` (default 0) of every start and resume: the signal lags the episodes' clocks
    there (session 13: a run's pushes come before their falls, so push survival read 1.0 for the
    first ~5 iterations with pushes and the scale was promoted ~0.16 at every resume). An optional
    `gate` ({term, min_step_mean}, as for `reward_step`) holds promotions while one reward term's
    per-step mean is below its floor (demotions are not gated). Subclasses name the value it answers.
    """

    SIGNALS = ("push_survival", "episode_survival")
    key = "scale"
    default_signal = "episode_survival"

    def __init__(self, cfg):
        super().__init__(cfg)
        lo, hi = float(cfg.start), float(cfg.max)
        if not 0.0 < lo <= hi:
            raise ValueError(f"curriculum {self.name}: need 0 < start <= max, got start={lo}, max={hi}")
        self.signal = str(cfg.get("signal", self.default_signal))
        if self.signal not in self.SIGNALS:
            raise ValueError(f"curriculum {self.name}: signal={self.signal!r}; choose one of {list(self.SIGNALS)}")
        self.scale = lo
        self.settle = int(cfg.get("settle_iterations") or 0)
        if self.settle < 0:
            raise ValueError(f"curriculum {self.name}: settle_iterations={self.settle} must be >= 0")
        self._since_start = 0  # iterations of this process (a start or a resume); not saved
        self.gate = checked_gate(self.name, cfg.get("gate"))

    def on_iteration_end(self, mean_reward: float, stats: dict | None = None) -> None:
        c = self.cfg
        survival = (stats or {}).get(self.signal)
        settled = self._since_start >= self.settle
        self._since_start += 1
        if survival is not None and settled:
            if survival >= float(c.promote_at):
                if gate_open(self.name, self.gate, stats):
                    self.scale += float(c.step)
            elif c.get("demote_below") is not None and survival < float(c.demote_below):
                self.scale -= float(c.step)
            self.scale = min(max(self.scale, float(c.start)), float(c.max))
        super().on_iteration_end(mean_reward, stats)

    def values(self) -> dict[str, float]:
        return {self.key: self.scale}

    def load_state_dict(self, state: dict) -> None:
        super().load_state_dict(state)
        self.scale = float(state.get(self.key, self.scale))


class ImpulseScale(SurvivalScale):
    """Balance: the impulses of `task.events.impulse` are multiplied by `impulse_scale`."""

    name = "impulse_scale"
    key = "impulse_scale"
    default_signal = "push_survival"


class DropScale(SurvivalScale):
    """Aerial: training drops are eased by `drop_scale` s (tailwarp.tasks.start_states): the drop angle
    is s·U(angle_deg) and the height easy_height_m + s·(U(height_m) − easy_height_m), with s drawn per
    drop from U(min(per_drop_min, s), s) when `per_drop_min` is set. Evaluation drops
    (fixed height and angle) are not scaled. Signal: `episode_survival`, which in the aerial task is
    the fraction of drops that reached the time-out on the feet (every other end is a failure)."""

    name = "drop_scale"
    key = "drop_scale"

    def __init__(self, cfg):
        super().__init__(cfg)
        if float(cfg.max) > 1.0:
            raise ValueError(f"curriculum drop_scale: max={cfg.max} would make drops harder than the task's ranges; need <= 1")
        if float(cfg.easy_height_m) <= 0.0:
            raise ValueError(f"curriculum drop_scale: easy_height_m={cfg.easy_height_m} must be > 0")
        low = cfg.get("per_drop_min")
        if low is not None and not 0.0 < float(low) <= 1.0:
            raise ValueError(f"curriculum drop_scale: per_drop_min={low} must be in (0, 1] or null")


CURRICULA = {c.name: c for c in (Curriculum, IterationSigmoid, RewardStep, ImpulseScale, DropScale)}


def build_curriculum(cfg) -> Curriculum:
    """From the `cfg.curriculum` node (`name` selects the schedule)."""
    name = str(cfg.name)
    if name not in CURRICULA:
        raise ValueError(f"curriculum.name={name!r} is unknown; choose one of {sorted(CURRICULA)}")
    return CURRICULA[name](cfg)
