"""Start states of an episode: standing on the ground, or held still in the air (a drop).

`task.start` config:
- `kind: stand`: trunk at the robot's nominal height + `clearance_m`, upright, yaw U(yaw_deg),
  joints at the nominal pose + U(±joint_noise_rad), at rest.
- `kind: drop` (aerial): trunk height U(height_m), rotated by U(angle_deg) about the body axis
  `axis` (`y`: a pitch, the default; `x`: a roll about the body's long axis) with a random sign, then a yaw
  U(yaw_deg) about world z; joints nominal; at rest (zero velocity), as the paper's drops.
  `set_drop_scale` (curriculum `drop_scale`, ours) eases the sampled drops toward an upright one from
  a low height; drops given as fixed values (the evaluation's) are never eased.
"""

from __future__ import annotations

import torch

from tailwarp.math3d import quat_from_axis_angle, quat_mul, yaw_quat
from tailwarp.tasks.sampling import random_sign, uniform


class StartStates:
    def __init__(self, cfg, robot, device, generator: torch.Generator):
        self.cfg = cfg
        self.kind = str(cfg.kind)
        if self.kind not in ("stand", "drop"):
            raise ValueError(f"task.start.kind must be stand|drop, got {self.kind!r}")
        self.device = device
        self.generator = generator
        self.qpos0 = torch.tensor(robot.mjm.qpos0, dtype=torch.float32, device=device)
        self.qpos_adr = torch.tensor(robot.qpos_adr, dtype=torch.long, device=device)
        self.nominal = torch.tensor(robot.nominal_joint_pos, dtype=torch.float32, device=device)
        self.nominal_height = float(robot.nominal_base_height)
        self.nv = robot.mjm.nv
        axis = str(cfg.get("axis", "y"))
        if axis not in ("x", "y"):
            raise ValueError(f"task.start.axis must be x|y, got {axis!r}")
        self.axis = torch.tensor([1.0, 0.0, 0.0] if axis == "x" else [0.0, 1.0, 0.0], device=device)
        # Drop difficulty (curriculum `drop_scale`, ours): None = the task's drops; else
        # (s, easy_height_m, per_drop_min or None)
        self.drop_ease: tuple[float, float, float | None] | None = None

    def set_drop_scale(self, scale: float, easy_height_m: float, per_drop_min: float | None = None) -> None:
        """Ease the sampled drops: angle s'·U(angle_deg), height easy + s'·(U(height_m) − easy), where
        s' = s (s in (0, 1]), or, with `per_drop_min` m, each drop's own s' ~ U(min(m, s), s)."""
        if self.kind != "drop":
            raise ValueError(f"curriculum drop_scale needs task.start.kind: drop, this task starts with {self.kind!r}")
        if not 0.0 < scale <= 1.0:
            raise ValueError(f"drop_scale must be in (0, 1], got {scale}")
        if per_drop_min is not None and not 0.0 < per_drop_min <= 1.0:
            raise ValueError(f"drop_scale per_drop_min must be in (0, 1] or null, got {per_drop_min}")
        self.drop_ease = (float(scale), float(easy_height_m), None if per_drop_min is None else float(per_drop_min))

    def _drop_scales(self, n: int) -> torch.Tensor:
        """[n] the ease factor s' of each drop (see set_drop_scale)."""
        scale, _, low = self.drop_ease
        if low is None or low >= scale:
            return torch.full((n,), scale, device=self.device)
        return low + (scale - low) * torch.rand(n, device=self.device, generator=self.generator)

    def _uniform(self, lo_hi, n: int) -> torch.Tensor:
        return uniform(lo_hi, n, self.generator, self.device)

    def sample(self, n: int, height_m: torch.Tensor | None = None, angle_deg: torch.Tensor | None = None):
        """→ `(qpos [n, nq], qvel [n, nv], yaw [n])`. `height_m`/`angle_deg` fix the drop (evaluation; a
        fixed value is never eased by `set_drop_scale`)."""
        cfg = self.cfg
        qpos = self.qpos0.expand(n, -1).clone()
        yaw = torch.deg2rad(self._uniform(cfg.get("yaw_deg", [-180.0, 180.0]), n))
        noise = float(cfg.get("joint_noise_rad", 0.0) or 0.0)
        joints = self.nominal + noise * (2 * torch.rand(n, self.nominal.shape[0], device=self.device, generator=self.generator) - 1)
        qpos[:, self.qpos_adr] = joints
        quat = yaw_quat(yaw)
        if self.kind == "stand":
            qpos[:, 2] = self.nominal_height + float(cfg.get("clearance_m", 0.0))
        else:
            h = self._uniform(cfg.height_m, n) if height_m is None else torch.as_tensor(height_m, device=self.device).float()
            ease = self._drop_scales(n) if self.drop_ease is not None else None
            if height_m is None and ease is not None:
                easy = self.drop_ease[1]
                h = easy + ease * (h - easy)
            if angle_deg is None:
                angle = random_sign(n, self.generator, self.device) * torch.deg2rad(self._uniform(cfg.angle_deg, n))
                if ease is not None:
                    angle = ease * angle
            else:
                angle = torch.deg2rad(torch.as_tensor(angle_deg, device=self.device).float())
            tilt = quat_from_axis_angle(self.axis.expand(n, 3), angle)
            quat = quat_mul(quat, tilt)  # tilt about the body axis, then yaw about world z
            qpos[:, 2] = h
        qpos[:, 3:7] = quat
        qvel = torch.zeros(n, self.nv, device=self.device)
        return qpos, qvel, yaw

