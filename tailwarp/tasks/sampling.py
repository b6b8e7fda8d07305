"""Batched random draws shared by commands, start states and events (one seeded generator per env)."""

from __future__ import annotations

import torch


def uniform(lo_hi, n: int, generator: torch.Generator, device) -> torch.Tensor:
    """`[n]` draws from U(lo, hi), `lo_hi` a `[lo, hi]` pair from config."""
    lo, hi = (float(v) for v in lo_hi)
    return lo + (hi - lo) * torch.rand(n, device=device, generator=generator)


def random_sign(n: int, generator: torch.Generator, device) -> torch.Tensor:
    """`[n]` of ±1 with equal odds."""
    return torch.where(torch.rand(n, device=device, generator=generator) < 0.5, -1.0, 1.0)
