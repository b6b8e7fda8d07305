"""External pushes: impulses on the trunk as short force pulses (the balancing task).

`task.events.impulse` config:
- `magnitude_Ns: [lo, hi]` (paper: 50–100 N·s), direction uniform on the sphere (`directions: sphere`)
  or in the horizontal plane (`horizontal`), in the robot's heading frame;
- `duration_s`: pulse length, rounded to whole control steps (≥ 1). The force is constant over the
  pulse and equals impulse / (steps · dt), so its integral is exactly the sampled impulse;
- `interval_s: [lo, hi]`: time from the episode start (and from the end of one pulse) to the next.
Sampled magnitudes are multiplied by `magnitude_scale` (1.0; the `impulse_scale` curriculum sets it).
Scheduled evaluation pulses (`schedule_impulse`) are used as given.
The force is written into `xfrc_applied` of the trunk (world frame, applied at the trunk's centre of
mass, so it changes linear momentum only) before the physics substeps of each control step.
"""

from __future__ import annotations

import torch

from tailwarp.tasks.sampling import uniform


class ImpulseEvent:
    def __init__(self, cfg, env, generator: torch.Generator):
        self.env = env
        self.cfg = cfg
        self.generator = generator
        n, dev = env.num_envs, env.device
        self.pulse_steps = max(1, int(round(float(cfg.duration_s) / env.dt)))
        self.next_step = torch.full((n,), -1, dtype=torch.long, device=dev)
        self.force_w = torch.zeros(n, 3, device=dev)
        self.impulse_h = torch.zeros(n, 3, device=dev)  # the current/last pulse's impulse, heading frame
        self.directions = str(cfg.get("directions", "sphere"))
        self.trunk = int(env.robot.trunk_body_id)
        self.random_pulses = True
        self.magnitude_scale = 1.0  # set by the impulse_scale curriculum
        self.started = torch.zeros((), dtype=torch.long, device=dev)  # pulses started since the last take

    def _uniform(self, lo_hi, n):
        return uniform(lo_hi, n, self.generator, self.env.device)

    def _sample_impulse(self, n: int) -> torch.Tensor:
        d = torch.randn(n, 3, device=self.env.device, generator=self.generator)
        if self.directions == "horizontal":
            d[:, 2] = 0.0
        d = d / d.norm(dim=1, keepdim=True).clamp_min(1e-6)
        return d * (self.magnitude_scale * self._uniform(self.cfg.magnitude_Ns, n))[:, None]

    def _interval_steps(self, n: int) -> torch.Tensor:
        if not self.random_pulses:
            return torch.full((n,), 1 << 40, dtype=torch.long, device=self.env.device)
        return (self._uniform(self.cfg.interval_s, n) / self.env.dt).round().long()

    def reset(self, mask: torch.Tensor) -> None:
        n = mask.shape[0]
        self.next_step.copy_(torch.where(mask, self._interval_steps(n), self.next_step))
        self.impulse_h.copy_(torch.where(mask[:, None], self._sample_impulse(n), self.impulse_h))

    def shift(self, steps: torch.Tensor) -> None:
        """Delay every world's next pulse by `steps [N]` control steps (its episode clock was moved on)."""
        self.next_step.copy_(torch.where(self.next_step >= 0, self.next_step + steps, self.next_step))

    def schedule_impulse(self, impulse_Ns: torch.Tensor, at_step: torch.Tensor) -> None:
        """Evaluation: one pulse of `impulse_Ns [N, 3]` (heading frame) starting at control step `at_step [N]`."""
        self.impulse_h.copy_(torch.as_tensor(impulse_Ns, device=self.env.device, dtype=torch.float32))
        self.next_step.copy_(torch.as_tensor(at_step, device=self.env.device).long())
        self.random_pulses = False  # only the scheduled pulse from now on

    def take_started_count(self) -> int:
        """Pulses started since the last call (one host read: once per PPO iteration)."""
        n = int(self.started.item())
        self.started.zero_()
        return n

    def apply(self, episode_step: torch.Tensor) -> None:
        """Before physics: set the trunk force of worlds inside a pulse, zero elsewhere; schedule the next."""
        start = episode_step == self.next_step
        self.started += start.sum()
        # the pulse's force, in the world frame, fixed at its start from the heading at that moment
        yaw = self.env.state.base_yaw
        c, s = torch.cos(yaw), torch.sin(yaw)
        ih = self.impulse_h
        iw = torch.stack((c * ih[:, 0] - s * ih[:, 1], s * ih[:, 0] + c * ih[:, 1], ih[:, 2]), dim=1)
        self.force_w.copy_(torch.where(start[:, None], iw / (self.pulse_steps * self.env.dt), self.force_w))
        active = (episode_step >= self.next_step) & (episode_step < self.next_step + self.pulse_steps)
        self.env.sim.xfrc_applied[:, self.trunk, 0:3] = torch.where(active[:, None], self.force_w, 0.0)
        done = episode_step == self.next_step + self.pulse_steps - 1
        n = episode_step.shape[0]
        self.next_step.copy_(torch.where(done, self.next_step + self.pulse_steps + self._interval_steps(n), self.next_step))
        self.impulse_h.copy_(torch.where(done[:, None], self._sample_impulse(n), self.impulse_h))
        self.active = active

