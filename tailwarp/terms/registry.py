"""Registries of term functions by kind and name.

A term is a small pure function `f(env, **params) -> Tensor[N]` (observations return `[N, D]`).
Config names terms by their registered name (`fn: lin_vel_tracking`), so adding a term is one
decorated function and a line of YAML.
"""

from __future__ import annotations

from typing import Callable

KINDS = ("observation", "reward", "termination")
_REGISTRY: dict[str, dict[str, Callable]] = {kind: {} for kind in KINDS}


def register(kind: str, name: str | None = None):
    """Decorator: `@register("reward")` files the function under its own name (or `name`)."""
    if kind not in _REGISTRY:
        raise ValueError(f"unknown term kind {kind!r}; kinds are {KINDS}")

    def wrap(fn: Callable) -> Callable:
        key = name or fn.__name__
        if key in _REGISTRY[kind]:
            raise ValueError(f"{kind} term {key!r} registered twice")
        _REGISTRY[kind][key] = fn
        return fn

    return wrap


def get_term(kind: str, name: str) -> Callable:
    """Look a term up; an unknown name is an error that lists the known ones."""
    try:
        return _REGISTRY[kind][name]
    except KeyError:
        known = ", ".join(sorted(_REGISTRY[kind]))
        raise KeyError(f"unknown {kind} term {name!r}; registered {kind} terms: {known}") from None


def names(kind: str) -> list[str]:
    return sorted(_REGISTRY[kind])
