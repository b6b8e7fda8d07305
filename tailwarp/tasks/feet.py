"""How long each foot has been in its current stance or air phase (for the foot air-time reward)."""

from __future__ import annotations

import torch


class FootTimers:
    """`stance_time [N, 4]`, `air_time [N, 4]` in seconds; exactly one of the two is 0 per foot."""

    def __init__(self, num_envs: int, device, dt: float):
        self.dt = dt
        self.stance_time = torch.zeros(num_envs, 4, device=device)
        self.air_time = torch.zeros(num_envs, 4, device=device)

    def update(self, contact: torch.Tensor) -> None:
        """Advance by one control step given `contact [N, 4] bool` at its end."""
        self.stance_time.copy_(torch.where(contact, self.stance_time + self.dt, torch.zeros_like(self.stance_time)))
        self.air_time.copy_(torch.where(contact, torch.zeros_like(self.air_time), self.air_time + self.dt))

    def reset(self, mask: torch.Tensor) -> None:
        self.stance_time.masked_fill_(mask[:, None], 0.0)
        self.air_time.masked_fill_(mask[:, None], 0.0)
