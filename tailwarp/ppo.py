"""rsl_rl 5.5's PPO with an update that does not read the GPU back inside its mini-batch loop.

rsl_rl's ``PPO.update`` reads the device back four times per mini-batch: the adaptive schedule compares
the KL in Python (``if kl_mean > desired_kl * 2``) and the three losses are summed with ``.item()``. At 5
epochs × 4 mini-batches that is 80 host reads per update, and at each one the CPU waits until the GPU has
run everything queued, so the launch time of the small MLPs' kernels and their run time add up instead of
overlapping. ``SyncFreePPO`` (``agent.algorithm.class_name=tailwarp.ppo:SyncFreePPO``) does the same
arithmetic without them:

- the learning rate is a 0-dim tensor on the device that a fused Adam (or AdamW) reads at each step;
  the schedule's rule (÷1.5 above 2·desired_kl, ×1.5 below desired_kl/2, clamped to [1e-5, 1e-2]) runs as
  ``torch.where`` on it, mini-batch by mini-batch as in rsl_rl;
- the losses are summed on the device and read once, after the last mini-batch.

Measured (session 31, NVIDIA H200, WidowX balance, 4096 worlds; docs/results/ppo-host-reads-session31/): no
faster than rsl_rl's update, which takes 6–8 ms per mini-batch either way; the reads do not bound it. It stays
an option, not the default.

Its numbers equal rsl_rl's up to float rounding (fused against foreach Adam; ``tests/test_ppo.py``).
Checkpoints are interchangeable with rsl_rl's PPO: the optimizer state is saved with a float learning rate
and rsl_rl's optimizer flags. Where the fast path does not apply (RND, symmetry, recurrent models,
multi-GPU, or an optimizer other than Adam/AdamW) it runs rsl_rl's own update.
"""

from __future__ import annotations

import inspect
from itertools import chain

import torch
from torch import nn
from rsl_rl.algorithms import PPO

_FUSED_OPTIMIZERS = {"adam": torch.optim.Adam, "adamw": torch.optim.AdamW}
# The adaptive schedule's constants, as in rsl_rl 5.5's PPO.update.
_LR_MIN, _LR_MAX, _LR_FACTOR = 1.0e-5, 1.0e-2, 1.5


class SyncFreePPO(PPO):
    """rsl_rl's PPO (same constructor, same update), without host reads in the update's loop."""

    def __init__(self, actor, critic, storage, *args, optimizer: str = "adam", **kwargs) -> None:
        super().__init__(actor, critic, storage, *args, optimizer=optimizer, **kwargs)
        name = optimizer.lower()
        self.fast_update = (self.rnd is None and self.symmetry is None and not self.is_multi_gpu
                            and not (self.actor.is_recurrent or self.critic.is_recurrent)
                            and name in _FUSED_OPTIMIZERS)
        if self.fast_update:
            lr = torch.tensor(self.__dict__.pop("_lr_value"), dtype=torch.float32, device=self.device)
            self.__dict__["_lr_tensor"] = lr
            self.optimizer = _FUSED_OPTIMIZERS[name](
                chain(self.actor.parameters(), self.critic.parameters()), lr=lr, fused=True,
                capturable=self._capturable())

    def _capturable(self) -> bool:
        """Whether the optimizer must be able to run inside a CUDA graph (GraphedPPO's on CUDA)."""
        return False

    # rsl_rl reads and writes ``learning_rate`` as a float (its logger once per iteration, ``load``).
    @property
    def learning_rate(self) -> float:
        lr = self.__dict__.get("_lr_tensor")
        return float(lr.item()) if lr is not None else self.__dict__["_lr_value"]

    @learning_rate.setter
    def learning_rate(self, value) -> None:
        lr = self.__dict__.get("_lr_tensor")
        if lr is not None:
            lr.fill_(float(value))
        else:
            self.__dict__["_lr_value"] = float(value)

    # ------------------------------------------------------------------ checkpoints
    def save(self) -> dict:
        """rsl_rl's checkpoint dict; the optimizer's groups carry a float learning rate and rsl_rl's
        default flags, so that rsl_rl's own PPO loads it unchanged."""
        saved = super().save()
        if self.fast_update:
            for group in saved["optimizer_state_dict"]["param_groups"]:
                group.update(lr=float(group["lr"]), fused=None, foreach=None, capturable=False)
        return saved

    def load(self, loaded_dict: dict, load_cfg: dict | None, strict: bool) -> bool:
        out = super().load(loaded_dict, load_cfg, strict)
        if self.fast_update:  # point the loaded groups back at the device learning rate, fused
            lr = self.__dict__["_lr_tensor"]
            for group in self.optimizer.param_groups:
                group.update(lr=lr, fused=True, foreach=None, capturable=self._capturable())
                for p in group["params"]:
                    state = self.optimizer.state.get(p)
                    if state and "step" in state:  # fused Adam keeps its step count on the device
                        state["step"] = state["step"].to(device=p.device, dtype=torch.float32)
        return out

    # ------------------------------------------------------------------ the update
    def update(self) -> dict[str, float]:
        """rsl_rl's update, with the learning rate adapted on the device and the losses read once."""
        if not self.fast_update:
            return super().update()
        lr = self.__dict__["_lr_tensor"]
        adaptive = self.desired_kl is not None and self.schedule == "adaptive"
        sums = torch.zeros(3, device=self.device)  # value, surrogate, entropy
        num_updates = 0
        for batch in self.storage.mini_batch_generator(self.num_mini_batches, self.num_learning_epochs):
            self._mini_batch_step(batch, lr, adaptive, sums)
            num_updates += 1
        return self._finish_update(sums, num_updates)

    def _mini_batch_step(self, batch, lr: torch.Tensor, adaptive: bool, sums: torch.Tensor) -> None:
        """One gradient step of rsl_rl's update on `batch`; adds the (value, surrogate, entropy) losses to
        `sums` and adapts `lr` in place, without reading the device."""
        if self.normalize_advantage_per_mini_batch:
            with torch.no_grad():
                batch.advantages = (batch.advantages - batch.advantages.mean()) / (batch.advantages.std() + 1e-8)
        with torch.amp.autocast(device_type=torch.device(self.device).type, enabled=self.use_mixed_precision,
                                dtype=torch.bfloat16):
            self._actor_forward(batch)
            actions_log_prob = self.actor.get_output_log_prob(batch.actions)
            values = self.critic(batch.observations, masks=batch.masks, hidden_state=batch.hidden_states[1])
            distribution_params = self.actor.output_distribution_params
            entropy = self.actor.output_entropy
            if adaptive:
                with torch.inference_mode():
                    kl_mean = torch.mean(self.actor.get_kl_divergence(batch.old_distribution_params,
                                                                      distribution_params))
                    lr.copy_(_adapted_lr(lr, kl_mean, self.desired_kl))
            surrogate_loss, value_loss = self._losses(batch, actions_log_prob, values)
            loss = surrogate_loss + self.value_loss_coef * value_loss - self.entropy_coef * entropy.mean()
        self.optimizer.zero_grad()
        loss.backward()
        nn.utils.clip_grad_norm_(self.actor.parameters(), self.max_grad_norm)
        nn.utils.clip_grad_norm_(self.critic.parameters(), self.max_grad_norm)
        self.optimizer.step()
        sums += torch.stack([value_loss.detach(), surrogate_loss.detach(), entropy.mean().detach()]).float()

    def _actor_forward(self, batch) -> None:
        """The actor's forward as rsl_rl's update runs it: it sets the distribution and draws an action it discards."""
        self.actor(batch.observations, masks=batch.masks, hidden_state=batch.hidden_states[0], stochastic_output=True)

    def _finish_update(self, sums: torch.Tensor, num_updates: int) -> dict[str, float]:
        """rsl_rl's end of the update (normalisers, storage), then the one host read of the mean losses."""
        obs = self.storage.observations.flatten(0, 1)
        self.actor.update_normalization(obs)
        self.critic.update_normalization(obs)
        self.storage.clear()
        mean_value, mean_surrogate, mean_entropy = (sums / max(num_updates, 1)).tolist()  # the one host read
        return {"value": mean_value, "surrogate": mean_surrogate, "entropy": mean_entropy}

    def _losses(self, batch, actions_log_prob: torch.Tensor, values: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """PPO's clipped surrogate and (clipped) value losses, as rsl_rl computes them."""
        ratio = torch.exp(actions_log_prob - torch.squeeze(batch.old_actions_log_prob))
        advantages = torch.squeeze(batch.advantages)
        surrogate = -advantages * ratio
        surrogate_clipped = -advantages * torch.clamp(ratio, 1.0 - self.clip_param, 1.0 + self.clip_param)
        surrogate_loss = torch.max(surrogate, surrogate_clipped).mean()
        if self.use_clipped_value_loss:
            value_clipped = batch.values + (values - batch.values).clamp(-self.clip_param, self.clip_param)
            value_loss = torch.max((values - batch.returns).pow(2), (value_clipped - batch.returns).pow(2)).mean()
        else:
            value_loss = (batch.returns - values).pow(2).mean()
        return surrogate_loss, value_loss


# rsl_rl's constructor signature, so that tailwarp.config checks agent.algorithm's keys against it
SyncFreePPO.__init__.__signature__ = inspect.signature(PPO.__init__)


def _adapted_lr(lr: torch.Tensor, kl_mean: torch.Tensor, desired_kl: float) -> torch.Tensor:
    """rsl_rl's adaptive rule on a device tensor: ÷1.5 (not below 1e-5) when the KL is above twice the
    target, ×1.5 (not above 1e-2) when it is positive and below half of it, else unchanged."""
    down = torch.clamp(lr / _LR_FACTOR, min=_LR_MIN)
    up = torch.clamp(lr * _LR_FACTOR, max=_LR_MAX)
    kl = kl_mean.to(lr.dtype)
    return torch.where(kl > desired_kl * 2.0, down, torch.where((kl < desired_kl / 2.0) & (kl > 0.0), up, lr))
