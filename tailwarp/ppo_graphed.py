"""rsl_rl 5.5's PPO update replayed as one CUDA graph (``agent.algorithm.class_name=tailwarp.ppo_graphed:GraphedPPO``).

rsl_rl's update runs 5 epochs × 4 mini-batches of a small MLP's forward, backward and Adam step: a few hundred
kernels per mini-batch (452 aten ops, counted on the CPU in session 31), each too short to hide the CPU's time to
launch it. ``SyncFreePPO`` (tailwarp.ppo) already removed the update's host reads, so nothing in its loop needs
the CPU to see a value; here the whole loop is captured once into a CUDA graph and replayed at every update, one
launch instead of thousands. The arithmetic is SyncFreePPO's, mini-batch for mini-batch:

- each update copies the rollout storage into fixed buffers and draws rsl_rl's permutation into a fixed index
  buffer (``torch.randperm``, the same draw as rsl_rl's generator), because a graph reads and writes the
  addresses it was captured with. rsl_rl rebinds some tensors between updates (the storage's advantages, the
  normalisers' ``_std``); those are copied back into the captured tensors;
- the first update runs eagerly on a side stream (it creates Adam's state and warms the libraries), the second
  captures the loop and replays it, later ones only replay; loading a checkpoint drops the graph;
- the actor's forward stops at its distribution: rsl_rl's update also draws an action from it and discards it,
  and ``torch.normal`` with a tensor std reads the device back to check ``std >= 0``, which a graph cannot hold
  (found on an H200, session 32). The arithmetic is unchanged; the random stream is not rsl_rl's from the first
  update on;
- off CUDA (the tests), or where SyncFreePPO's fast path does not apply, the same code runs eagerly. If the
  capture fails (an operation a graph cannot hold), it warns with the reason, keeps it in ``capture_error`` and
  runs eagerly from then on: the update that failed is run again eagerly, since capturing changed nothing.

Its numbers are rsl_rl's up to float rounding (fused Adam; ``tests/test_ppo.py`` on the CPU,
``scripts/gpu/check_graphed_ppo.py`` for the graph on a GPU). Checkpoints are rsl_rl's, as SyncFreePPO's.
"""

from __future__ import annotations

import inspect
import warnings

import torch
from rsl_rl.algorithms import PPO
from rsl_rl.storage import RolloutStorage

from tailwarp.ppo import SyncFreePPO


class GraphedPPO(SyncFreePPO):
    """SyncFreePPO whose update, on CUDA, is one captured CUDA graph replayed at every iteration."""

    def __init__(self, actor, critic, storage, *args, **kwargs) -> None:
        super().__init__(actor, critic, storage, *args, **kwargs)
        self.graphed = self._capturable()
        self.capture_error: str | None = None
        self._graph: torch.cuda.CUDAGraph | None = None
        self._warmed = False
        self._static: dict | None = None  # the fixed buffers the loop reads (storage copy, permutation, sums)
        self._pinned: dict[tuple[int, str], torch.Tensor] = {}  # the buffers the graph was captured with

    def _capturable(self) -> bool:  # SyncFreePPO sets fast_update before it builds the optimizer
        return self.fast_update and torch.device(self.device).type == "cuda" and _stops_at_distribution(self.actor)

    def _actor_forward(self, batch) -> None:
        """rsl_rl's MLPModel forward up to its distribution, without the discarded draw (module docstring)."""
        if not _stops_at_distribution(self.actor):
            return super()._actor_forward(batch)
        latent = self.actor.get_latent(batch.observations, masks=batch.masks, hidden_state=batch.hidden_states[0])
        self.actor.distribution.update(self.actor.mlp(latent))

    def load(self, loaded_dict: dict, load_cfg: dict | None, strict: bool) -> bool:
        out = super().load(loaded_dict, load_cfg, strict)
        self._graph, self._warmed, self._pinned = None, False, {}  # the optimizer's state tensors are new
        return out

    # ------------------------------------------------------------------ the update
    def update(self) -> dict[str, float]:
        if not self.fast_update:
            return super().update()
        self._stage()
        if self._graph is not None:
            self._graph.replay()
        elif self.graphed and self._warmed:
            self._capture_and_replay()
        elif self.graphed:
            side = torch.cuda.Stream()
            side.wait_stream(torch.cuda.current_stream())
            with torch.cuda.stream(side):
                self._loop()
            torch.cuda.current_stream().wait_stream(side)
            self._warmed = True
        else:
            self._loop()
        out = self._finish_update(self._static["sums"], self.num_learning_epochs * self.num_mini_batches)
        self._pin_buffers()
        return out

    def _capture_and_replay(self) -> None:
        graph = torch.cuda.CUDAGraph()
        self.optimizer.zero_grad(set_to_none=True)
        try:
            with torch.cuda.graph(graph):
                self._loop()
        except Exception as exc:  # noqa: BLE001 - any op a graph cannot hold; capturing ran nothing
            self.graphed, self.capture_error = False, f"{type(exc).__name__}: {exc}".splitlines()[0]
            warnings.warn(f"GraphedPPO: the update could not be captured as a CUDA graph ({self.capture_error}); "
                          "running it eagerly from now on", RuntimeWarning, stacklevel=3)
            torch.cuda.synchronize()
            self._loop()
            return
        self._graph = graph
        self._graph.replay()  # capturing ran nothing: this is the update

    def _stage(self) -> None:
        """Copy this rollout into the fixed buffers and draw the mini-batches' permutation into its own."""
        st = self.storage
        flat = {"observations": st.observations.flatten(0, 1), "actions": st.actions.flatten(0, 1),
                "values": st.values.flatten(0, 1), "returns": st.returns.flatten(0, 1),
                "advantages": st.advantages.flatten(0, 1), "old_actions_log_prob": st.actions_log_prob.flatten(0, 1),
                "old_distribution_params": tuple(p.flatten(0, 1) for p in st.distribution_params)}
        if self._static is None:
            size = (st.num_envs * st.num_transitions_per_env // self.num_mini_batches) * self.num_mini_batches
            self._static = {k: (tuple(p.clone() for p in v) if isinstance(v, tuple) else v.clone())
                            for k, v in flat.items()}
            self._static["perm"] = torch.empty(size, dtype=torch.long, device=self.device)
            self._static["sums"] = torch.zeros(3, device=self.device)  # value, surrogate, entropy
            self._pin_buffers()
        else:
            for k, v in flat.items():
                if isinstance(v, tuple):
                    for dst, src in zip(self._static[k], v):
                        dst.copy_(src)
                else:
                    self._static[k].copy_(v)
        torch.randperm(self._static["perm"].numel(), out=self._static["perm"])  # rsl_rl's generator's draw

    def _loop(self) -> None:
        """Every epoch's mini-batches from the fixed buffers, as rsl_rl's mini_batch_generator slices them."""
        s, lr = self._static, self.__dict__["_lr_tensor"]
        adaptive = self.desired_kl is not None and self.schedule == "adaptive"
        s["sums"].zero_()
        size = s["perm"].numel() // self.num_mini_batches
        for _ in range(self.num_learning_epochs):
            for i in range(self.num_mini_batches):
                idx = s["perm"][i * size:(i + 1) * size]
                batch = RolloutStorage.Batch(
                    observations=s["observations"][idx], actions=s["actions"][idx], values=s["values"][idx],
                    advantages=s["advantages"][idx], returns=s["returns"][idx],
                    old_actions_log_prob=s["old_actions_log_prob"][idx],
                    old_distribution_params=tuple(p[idx] for p in s["old_distribution_params"]))
                self._mini_batch_step(batch, lr, adaptive, s["sums"])

    def _pin_buffers(self) -> None:
        """Keep every module buffer at the tensor the graph was captured with: rsl_rl's normaliser rebinds its
        ``_std`` at each update (``self._std = torch.sqrt(self._var)``); copy the new value into the old tensor."""
        for model in (self.actor, self.critic):
            for module in model.modules():
                for name, buf in list(module._buffers.items()):
                    if buf is None:
                        continue
                    key = (id(module), name)
                    pinned = self._pinned.setdefault(key, buf)
                    if buf is not pinned:
                        pinned.copy_(buf)
                        module._buffers[name] = pinned


def _stops_at_distribution(actor) -> bool:
    """Whether the actor is rsl_rl's feed-forward MLPModel shape: get_latent, then mlp, then a distribution."""
    return (not actor.is_recurrent and callable(getattr(actor, "get_latent", None))
            and getattr(actor, "mlp", None) is not None and getattr(actor, "distribution", None) is not None)


# rsl_rl's constructor signature, so that tailwarp.config checks agent.algorithm's keys against it
GraphedPPO.__init__.__signature__ = inspect.signature(PPO.__init__)
