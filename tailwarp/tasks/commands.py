"""Per-world commands: forward/lateral speed and a commanded heading that may jump once (a turn).

`task.commands` config:
- `kind`: `none` (aerial: zero speeds, heading = start yaw), `velocity` (balance: speeds sampled,
  heading held at the start yaw), `heading_turn` (turn: as `velocity`, plus one heading jump).
- `vx_mps`, `vy_mps`: `[lo, hi]` uniform ranges; a curriculum may replace V_x by its scheduled value.
- `curriculum_vx`: how a curriculum's V_x is used: `fixed` (every world gets it; our reading of the
  paper) or `up_to` (ours: each world draws U[vx_mps[0], V_x], so the policy keeps seeing the slower
  commands it has learned).
- `turn_angle_deg: [lo, hi]`: magnitude of the heading jump, sign drawn ±1 with equal odds
  (the paper: "turn commands ranging from 0° to 135°", both directions).
- `run_s`: time before the turn may be issued (the robot gets to speed first). `turn_window_steps`:
  the turn is issued at control step round(run_s/dt) + U{0, …, window−1}. The stage-2 curriculum sets
  the window ("command range" = 1 + min(300, reward_step), read as that many control steps).

Speeds are in the commanded-heading frame (x along the commanded heading, y to its left), so after
a turn command "V_x" means running along the new heading: the ideal path turns at once.
"""

from __future__ import annotations

import torch

from tailwarp.tasks.sampling import random_sign, uniform

KINDS = ("none", "velocity", "heading_turn")
CURRICULUM_VX = ("fixed", "up_to")


class Commands:
    def __init__(self, num_envs: int, device, cfg, dt: float, generator: torch.Generator):
        self.kind = str(cfg.kind)
        if self.kind not in KINDS:
            raise ValueError(f"task.commands.kind must be one of {KINDS}, got {self.kind!r}")
        self.cfg = cfg
        self.dt = dt
        self.generator = generator
        self.device = device
        z = lambda: torch.zeros(num_envs, device=device)  # noqa: E731
        self.vx, self.vy, self.heading = z(), z(), z()
        self.heading0, self.turn_angle = z(), z()
        self.turn_step = torch.full((num_envs,), -1, dtype=torch.long, device=device)
        self.turned = torch.zeros(num_envs, dtype=torch.bool, device=device)
        self.turn_origin = torch.zeros(num_envs, 2, device=device)  # base xy (m) where the turn was issued
        self.vx_override: float | None = None  # set by a curriculum
        self.curriculum_vx = str(cfg.get("curriculum_vx", "fixed"))
        if self.curriculum_vx not in CURRICULUM_VX:
            raise ValueError(f"task.commands.curriculum_vx must be one of {CURRICULUM_VX}, got {self.curriculum_vx!r}")
        self.turn_window_steps = int(cfg.get("turn_window_steps", 1) or 1)

    def _uniform(self, lo_hi, n: int) -> torch.Tensor:
        return uniform(lo_hi, n, self.generator, self.device)

    def resample(self, mask: torch.Tensor, start_yaw: torch.Tensor) -> None:
        """New commands for the worlds in `mask [N] bool` (values for all worlds are drawn, then blended)."""
        n = mask.shape[0]
        zero = torch.zeros(n, device=self.device)
        if self.kind == "none":
            vx, vy = zero, zero
        else:
            if self.vx_override is None:
                vx = self._uniform(self.cfg.vx_mps, n)
            elif self.curriculum_vx == "up_to":
                vx = self._uniform([min(float(self.cfg.vx_mps[0]), self.vx_override), self.vx_override], n)
            else:
                vx = zero + self.vx_override
            vy = self._uniform(self.cfg.get("vy_mps", [0.0, 0.0]), n)
        angle, step = zero, torch.full((n,), -1, dtype=torch.long, device=self.device)
        if self.kind == "heading_turn":
            angle = random_sign(n, self.generator, self.device) * torch.deg2rad(self._uniform(self.cfg.turn_angle_deg, n))
            first = int(round(float(self.cfg.run_s) / self.dt))
            offset = torch.randint(0, max(1, self.turn_window_steps), (n,), device=self.device, generator=self.generator)
            step = first + offset
        self.vx.copy_(torch.where(mask, vx, self.vx))
        self.vy.copy_(torch.where(mask, vy, self.vy))
        self.heading0.copy_(torch.where(mask, start_yaw, self.heading0))
        self.heading.copy_(torch.where(mask, start_yaw, self.heading))
        self.turn_angle.copy_(torch.where(mask, angle, self.turn_angle))
        self.turn_step.copy_(torch.where(mask, step, self.turn_step))
        self.turned.copy_(self.turned & ~mask)

    def set(self, vx=None, vy=None, turn_angle_rad=None, turn_step=None) -> None:
        """Fix commands for every world (evaluation). Headings restart from the stored start yaw."""
        for name, value in (("vx", vx), ("vy", vy), ("turn_angle", turn_angle_rad), ("turn_step", turn_step)):
            if value is not None:
                buf = getattr(self, name)
                buf.copy_(torch.as_tensor(value, device=self.device).to(buf.dtype).expand_as(buf))
        self.heading.copy_(self.heading0)
        self.turned.zero_()

    def shift(self, steps: torch.Tensor) -> None:
        """Delay the pending turn of every world by `steps [N]` control steps (its episode clock was moved on)."""
        pending = (~self.turned) & (self.turn_step >= 0)
        self.turn_step.copy_(torch.where(pending, self.turn_step + steps, self.turn_step))

    def update(self, episode_step: torch.Tensor, base_xy: torch.Tensor) -> None:
        """Issue the turn in worlds whose episode reached `turn_step` (call after each step and reset, with
        the base's world position `base_xy [N, 2]`, kept as `turn_origin` where the turn is issued: the
        corner of the ideal path)."""
        fire = (~self.turned) & (self.turn_step >= 0) & (episode_step >= self.turn_step)
        self.heading.copy_(torch.where(fire, self.heading0 + self.turn_angle, self.heading))
        self.turn_origin.copy_(torch.where(fire[:, None], base_xy, self.turn_origin))
        self.turned |= fire

