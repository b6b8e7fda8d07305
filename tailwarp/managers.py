"""Managers own the terms a task's config names: weights, sections, sums and logging.

- `ObservationManager`: concatenates observation terms into groups (`policy`, `critic`), adds noise.
- `RewardManager`: r = r_pos · exp(reward_factor · r_neg), coefficients per section.
- `TerminationManager`: OR of the rules, time-outs apart, penalties for constraint violations.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from tailwarp.terms import get_term


class TermConfigError(ValueError):
    """A term block in the task config is malformed (names the block and the term)."""


def _params(spec) -> dict:
    return dict(spec.get("params") or {})


# ----------------------------------------------------------------------------- observations
class ObservationManager:
    """Groups of observation terms. `groups` maps group → list of term names; `noise` maps term →
    half-width of uniform noise added to the `policy` group only (null/absent: none)."""

    def __init__(self, env, groups: dict, noise: dict | None, generator: torch.Generator):
        self.env = env
        self.groups = {g: [(n, get_term("observation", n)) for n in terms] for g, terms in groups.items()}
        self.noise = {k: float(v) for k, v in (noise or {}).items() if v}
        self.generator = generator
        unknown = set(self.noise) - {n for terms in groups.values() for n in terms}
        if unknown:
            raise TermConfigError(f"observation noise given for terms not observed: {sorted(unknown)}")
        self.layout = {g: [[n, int(fn(env).shape[1])] for n, fn in terms] for g, terms in self.groups.items()}

    def compute(self) -> dict[str, torch.Tensor]:
        out = {}
        for group, terms in self.groups.items():
            parts = []
            for name, fn in terms:
                value = fn(self.env)
                if group == "policy" and name in self.noise:
                    u = torch.rand(value.shape, device=value.device, generator=self.generator)
                    value = value + (2.0 * u - 1.0) * self.noise[name]
                parts.append(value)
            out[group] = torch.cat(parts, dim=1)
        return out


# ----------------------------------------------------------------------------- rewards
@dataclass(frozen=True)
class _RewardTerm:
    name: str
    group: str  # "objective" or "constraint"
    fn: object
    params: dict


class RewardManager:
    """Sums the configured terms with per-section coefficients and combines them.

    Config (`task.rewards`): `reward_factor` (0.02, paper eq. 1), `combine` (`multiplicative` as the
    paper, or `additive`: r_pos + reward_factor·r_neg, for comparison), and blocks `general` (Table I,
    constraints), `objective`, `constraint`: each `name: {fn, k, params}` where `k` is a number or a
    mapping section → number; `k: null` or 0 in every section disables the term (it is not evaluated).
    """

    def __init__(self, env, cfg, sections: list[str]):
        self.env = env
        self.sections = list(sections)
        self.reward_factor = float(cfg.reward_factor)
        self.combine = str(cfg.get("combine", "multiplicative"))
        if self.combine not in ("multiplicative", "additive"):
            raise TermConfigError(f"task.rewards.combine must be multiplicative|additive, got {self.combine!r}")
        terms, weights = [], []
        for block, group in (("general", "constraint"), ("objective", "objective"), ("constraint", "constraint")):
            for name, spec in (cfg.get(block) or {}).items():
                if spec is None:
                    continue
                k = self._coefficients(block, name, spec.get("k"))
                if not any(k):
                    continue
                fn = get_term("reward", spec.get("fn", name))
                terms.append(_RewardTerm(name, group, fn, _params(spec)))
                weights.append(k)
        self.terms = terms
        dev = env.device
        self.weights = torch.tensor(weights, dtype=torch.float32, device=dev).reshape(len(terms), len(self.sections)).T.contiguous()  # [S, T]
        self.objective = torch.tensor([t.group == "objective" for t in terms], device=dev)
        n = env.num_envs
        self.episode_sums = torch.zeros(n, len(terms), device=dev)
        self.last_values = torch.zeros(n, len(terms), device=dev)

    def _coefficients(self, block: str, name: str, k) -> list[float]:
        if k is None:
            return [0.0] * len(self.sections)
        if isinstance(k, (int, float)):
            return [float(k)] * len(self.sections)
        try:
            extra = set(k) - set(self.sections)
        except TypeError:
            raise TermConfigError(f"task.rewards.{block}.{name}.k must be a number or a section mapping") from None
        if extra:
            raise TermConfigError(
                f"task.rewards.{block}.{name}.k names sections {sorted(extra)}; this task's sections are {self.sections}"
            )
        return [float(k.get(s) or 0.0) for s in self.sections]

    @property
    def names(self) -> list[str]:
        return [t.name for t in self.terms]

    def compute(self, section_masks: torch.Tensor) -> torch.Tensor:
        """`section_masks [N, S]` (one-hot rows) → total reward `[N]`. Per-term k·f go to episode sums."""
        n = section_masks.shape[0]
        values = torch.stack([t.fn(self.env, **t.params) for t in self.terms], dim=1) if self.terms else section_masks.new_zeros(n, 0)
        weighted = values * (section_masks @ self.weights)
        self.last_values = weighted
        self.episode_sums += weighted
        return combine_reward(weighted, self.objective, self.reward_factor, self.combine)


def combine_reward(weighted: torch.Tensor, objective: torch.Tensor, factor: float, combine: str) -> torch.Tensor:
    """Per-term k·f ``[..., terms]`` → the total reward ``[...]``: eq. 1, r_pos · exp(factor · r_neg)
    (``multiplicative``), or r_pos + factor · r_neg (``additive``); ``objective [terms]`` marks r_pos's terms."""
    r_pos = (weighted * objective).sum(dim=-1)
    r_neg = (weighted * ~objective).sum(dim=-1)
    if combine == "multiplicative":
        return r_pos * torch.exp(factor * r_neg)
    return r_pos + factor * r_neg


# ----------------------------------------------------------------------------- terminations
class TerminationManager:
    """Config (`task.terminations`): `name: {fn, params, penalty, time_out, sections}`; null disables a rule.

    `penalty` (a negative number, or null) is added to the reward of the step on which the rule fires;
    that is how the aerial task's constraints-as-terminations carry "a large negative reward".
    `sections` (a list of the task's section names, or null: all) limits where a rule applies: it fires
    only in worlds that are in one of them at that step (aerial: the constraints in `air` only).
    """

    def __init__(self, env, cfg, sections: list[str] | None = None):
        self.env = env
        self.rules = []
        sections = list(sections or [])
        only = []
        for name, spec in (cfg or {}).items():
            if spec is None:
                continue
            fn = get_term("termination", spec.get("fn", name))
            self.rules.append((name, fn, _params(spec), float(spec.get("penalty") or 0.0), bool(spec.get("time_out", False))))
            where = spec.get("sections")
            if where is not None:
                unknown = sorted(set(where) - set(sections))
                if unknown:
                    raise TermConfigError(f"task.terminations.{name}.sections names {unknown}; "
                                          f"this task's sections are {sections}")
            only.append([1.0 if where is None or s in where else 0.0 for s in sections])
        if sum(r[4] for r in self.rules) > 1:
            raise TermConfigError("task.terminations: at most one rule may be the time-out")
        self.names = [r[0] for r in self.rules]
        dev = env.device
        self.penalties = torch.tensor([r[3] for r in self.rules], device=dev)
        self.is_timeout = torch.tensor([r[4] for r in self.rules], dtype=torch.bool, device=dev)
        # [S, R]: 1 where rule r applies in section s; None when every rule applies everywhere
        self.section_rules = (torch.tensor(only, device=dev).reshape(len(self.rules), len(sections)).T.contiguous()
                              if sections and any(0.0 in row for row in only) else None)

    def compute(self, section_masks: torch.Tensor | None = None) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
        """`section_masks [N, S]` (needed when a rule names `sections`) → `(terminated [N], time_outs [N],
        penalty [N], fired [N, R])`; time-outs only where no failure fired."""
        n = self.env.num_envs
        if not self.rules:
            z = torch.zeros(n, dtype=torch.bool, device=self.env.device)
            return z, z, torch.zeros(n, device=self.env.device), z[:, None]
        fired = torch.stack([fn(self.env, **p) for _, fn, p, _, _ in self.rules], dim=1)
        if self.section_rules is not None:
            if section_masks is None:
                raise ValueError("TerminationManager.compute: a rule names `sections`; pass the section masks")
            fired = fired & ((section_masks @ self.section_rules) > 0.5)
        failed = (fired & ~self.is_timeout).any(dim=1)
        time_outs = (fired & self.is_timeout).any(dim=1) & ~failed
        penalty = (fired.float() * self.penalties).sum(dim=1)
        return failed, time_outs, penalty, fired
