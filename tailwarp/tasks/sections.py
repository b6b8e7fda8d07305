"""Sections of an episode, each with its own reward coefficients (the paper's Tables II and III).

`task.sections` config:
- `kind: turn_command`: sections `[run, turn]`; a world is in `turn` from the step its turn command
  is issued to the end of the episode (Table II).
- `kind: base_height`: sections `[air, ground]`; `air` while the trunk height p_z > `threshold_m`
  (0.4 m in the paper), `ground` otherwise (Table III).
- `kind: fixed`: one section, `name`, for every world and step (balance: `run`).
- `force: <section>` (any kind): keep the kind's section names (so coefficients are checked against
  them) but put every world in that section: the turn task's stage 1 uses only `run`.
Reward coefficients name sections; the manager multiplies the `[N, S]` one-hot masks returned here.
"""

from __future__ import annotations

import torch


class Sections:
    def __init__(self, cfg, env):
        self.kind = str(cfg.kind)
        self.env = env
        if self.kind == "turn_command":
            self.names = ["run", "turn"]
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
            second = self.env.commands.turned
        else:
            second = self.env.state.base_pos_w[:, 2] <= self.threshold
        second = second.float()[:, None]
        return torch.cat((1.0 - second, second), dim=1)
