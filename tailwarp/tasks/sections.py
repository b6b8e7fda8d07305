"""Sections of an episode, each with its own reward coefficients (the paper's Tables II and III).

`task.sections` config:
- `kind: turn_command`: sections `[run, turn]`; a world is in `turn` from the step its turn command
  is issued (Table II) until the end of the episode, or, with `turn_ends_deg: X`, until its heading
  first comes within X degrees of the commanded one (then `run` again, latched for the episode).
  The paper does not say when its turning section ends. Left open, the yaw-rate reward r_w (up to
  k_w·3 = 9 per step, signed toward the commanded heading) keeps paying for yaw wobble about the
  reached heading: the policies of sessions 3–5 wobbled at ±1–2 rad/s and ignored the speed command.
- `kind: base_height`: sections `[air, ground]`; `air` while the trunk height p_z > `threshold_m`
  (0.4 m in the paper), `ground` otherwise (Table III).
- `kind: fixed`: one section, `name`, for every world and step (balance: `run`).
- `force: <section>` (any kind): keep the kind's section names (so coefficients are checked against
  them) but put every world in that section: the turn task's stage 1 uses only `run`.
Reward coefficients name sections; the manager multiplies the `[N, S]` one-hot masks returned here.
"""

from __future__ import annotations

import math

import torch

from tailwarp.math3d import wrap_to_pi


class Sections:
    def __init__(self, cfg, env):
        self.kind = str(cfg.kind)
        self.env = env
        self.turn_ends = None
        if self.kind == "turn_command":
            self.names = ["run", "turn"]
            ends = cfg.get("turn_ends_deg")
            if ends is not None:
                if not 0.0 < float(ends) < 180.0:
                    raise ValueError(f"task.sections.turn_ends_deg must be in (0, 180) degrees or null, got {ends!r}")
                self.turn_ends = math.radians(float(ends))
                self._turn_done = torch.zeros(env.num_envs, dtype=torch.bool, device=env.device)
        elif self.kind == "base_height":
            self.names = ["air", "ground"]
            self.threshold = float(cfg.threshold_m)
        elif self.kind == "fixed":
            self.names = [str(cfg.name)]
        else:
            raise ValueError(f"task.sections.kind must be turn_command|base_height|fixed, got {self.kind!r}")
        force = cfg.get("force")
        if force is not None and force not in self.names:
            raise ValueError(f"task.sections.force={force!r} is not one of this kind's sections {self.names}")
        self._forced = None
        if force is not None or self.kind == "fixed":
            self._forced = torch.zeros(env.num_envs, len(self.names), device=env.device)
            self._forced[:, self.names.index(force or self.names[0])] = 1.0

    def masks(self) -> torch.Tensor:
        """`[N, S]` float one-hot: which section each world is in now."""
        if self._forced is not None:
            return self._forced
        if self.kind == "turn_command":
            second = self._turning()
        else:
            second = self.env.state.base_pos_w[:, 2] <= self.threshold
        second = second.float()[:, None]
        return torch.cat((1.0 - second, second), dim=1)

    def reset(self, mask: torch.Tensor) -> None:
        """Clear per-episode section state of the worlds in `mask` `[N]` bool (the turn-ended latch)."""
        if self.turn_ends is not None:
            self._turn_done.masked_fill_(mask, False)

    def _turning(self) -> torch.Tensor:
        """`[N]` bool: the turn command is issued and (with `turn_ends_deg`) the heading not yet reached.

        The latch `done = turned & (done | reached)` is idempotent within a step; `reset` clears it.
        """
        turned = self.env.commands.turned
        if self.turn_ends is None:
            return turned
        err = wrap_to_pi(self.env.commands.heading - self.env.state.base_yaw).abs()
        self._turn_done.copy_(turned & (self._turn_done | (err < self.turn_ends)))  # in place: graph-safe
        return turned & ~self._turn_done
