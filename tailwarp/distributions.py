"""Action distributions for rsl_rl's MLPModel (``agent.actor.distribution_cfg.class_name=...``).

``SyncFreeGaussian`` is rsl_rl 5.5's ``GaussianDistribution`` with a sampler that does not read the GPU back.
rsl_rl samples with ``torch.distributions.Normal.sample``, i.e. ``torch.normal(mean, std)`` with a tensor std,
and torch checks ``std.min() >= 0`` on the host first: one device read at every env step of the rollout, which
stops the CPU from queueing the next step's work while the GPU runs this one. The std is already clamped to
``std_range`` (at least 1e-6), so the check can never fail. Here the draw is torch's own arithmetic for
``torch.normal(mean, std)`` written out (a standard normal, times std, plus mean): the same numbers from the
same generator state (``tests/test_ppo.py``), the same parameters and checkpoints.
"""

from __future__ import annotations

import torch
from rsl_rl.modules.distribution import GaussianDistribution


class SyncFreeGaussian(GaussianDistribution):
    """rsl_rl's GaussianDistribution (same parameters, log-probabilities, entropy, KL), sampled without a host read."""

    def sample(self) -> torch.Tensor:
        mean, std = self._distribution.loc, self._distribution.scale
        shape = torch.broadcast_shapes(mean.shape, std.shape)
        with torch.no_grad():  # as Normal.sample
            return torch.empty(shape, dtype=mean.dtype, device=mean.device).normal_(0.0, 1.0).mul_(std).add_(mean)
