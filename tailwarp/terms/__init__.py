"""Observation, reward and termination terms (importing this package registers them all)."""

from tailwarp.terms import observations, rewards, terminations  # noqa: F401  (registration side effect)
from tailwarp.terms.registry import get_term, names, register

__all__ = ["get_term", "names", "register"]
