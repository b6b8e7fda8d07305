"""The whole robot's centre of mass: its velocity and acceleration, by finite differences over control steps.

Only the floor pushes the robot sideways, so the centre of mass's horizontal acceleration is the feet's
friction over the total mass. The arm cannot change it (its swing moves the trunk against the arm), which
makes it the quantity to reward a braking force on: a term read off the trunk's own acceleration could be
paid by swinging the arm. Read by `rewards.off_path_braking`.
"""

from __future__ import annotations

import torch


class ComMotion:
    """`vel_w [N, 3]` (m/s) and `acc_w [N, 3]` (m/s²) of the robot's centre of mass, world frame.

    `update(com_w, base_vel_w)` once per control step with the centre of mass's position (MuJoCo's
    `subtree_com` of the trunk, from the step's last substep, the same phase every step):
    - `vel_w` is the position's change over the step divided by the step; for the first step after a reset,
      whose previous position belongs to the world before it, the trunk's velocity stands in;
    - `acc_w` is `vel_w`'s change over the step; 0 for the first two steps after a reset
      (`valid` False), whose velocities are not both measured.
    """

    def __init__(self, num_envs: int, device, dt: float):
        self.dt = float(dt)
        self.pos_prev = torch.zeros(num_envs, 3, device=device)
        self.vel_w = torch.zeros(num_envs, 3, device=device)
        self.acc_w = torch.zeros(num_envs, 3, device=device)
        self.age = torch.zeros(num_envs, dtype=torch.long, device=device)  # updates since the reset, capped at 3

    @property
    def valid(self) -> torch.Tensor:
        """`[N] bool`: `acc_w` is a finite difference of two measured velocities (3rd update on)."""
        return self.age >= 3

    def update(self, com_w: torch.Tensor, base_vel_w: torch.Tensor) -> None:
        measured = (self.age >= 1)[:, None]
        vel = torch.where(measured, (com_w - self.pos_prev) / self.dt, base_vel_w)
        both = (self.age >= 2)[:, None]
        self.acc_w.copy_(torch.where(both, (vel - self.vel_w) / self.dt, 0.0))
        self.vel_w.copy_(vel)
        self.pos_prev.copy_(com_w)
        self.age.copy_((self.age + 1).clamp_max(3))

    def reset(self, mask: torch.Tensor) -> None:
        """Forget the worlds where `mask [N] bool` is set (their next two steps rebuild the differences)."""
        self.age.masked_fill_(mask, 0)
        self.acc_w.masked_fill_(mask[:, None], 0.0)
