"""rsl_rl 5.5's OnPolicyRunner as tailwarp uses it: iterations counted from 1, atomic checkpoints with
plain-value infos, a progress line instead of rsl_rl's per-iteration text, and a wall-clock budget."""

from __future__ import annotations

import contextlib
import copy
import io
import os
import statistics
import time
from pathlib import Path
from typing import Any, Callable

import torch
from omegaconf import DictConfig, OmegaConf
from rsl_rl.runners import OnPolicyRunner
from rsl_rl.utils.logger import Logger

from tailwarp import checkpoints as ckpt_io
from tailwarp.checkpoints import CHECKPOINT_FORMAT, CheckpointError
from tailwarp.config import to_plain
from tailwarp.progress import TrainingProgress
from tailwarp.runs import check_layout, load_policy_checkpoint, resolve_checkpoint


class TimeBudgetReached(Exception):
    """Raised by the runner at an iteration boundary once ``time_budget_s`` is spent, the deadline passed
    or a stop signal came (after saving)."""


# --------------------------------------------------------------------------------------------------
# rsl_rl with tailwarp's logging and checkpoints
# --------------------------------------------------------------------------------------------------
class TailwarpLogger(Logger):
    """rsl_rl's Logger, TensorBoard and all, whose per-iteration console text is replaced by one
    progress line (``tailwarp.progress``)."""

    progress: TrainingProgress | None = None
    on_iteration: Callable[[int], None] | None = None

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._finished: list[tuple[torch.Tensor, torch.Tensor, torch.Tensor]] = []  # (done, return, length) per step

    def process_env_step(self, rewards: torch.Tensor, dones: torch.Tensor, extras: dict,
                         intrinsic_rewards: torch.Tensor | None = None) -> None:
        """rsl_rl's per-step bookkeeping without its per-step host sync (``nonzero()`` and ``.cpu()``):
        the finished episodes' returns and lengths stay on the device and reach ``rewbuffer`` and
        ``lenbuffer`` once per iteration (:meth:`log`), in rsl_rl's order. With intrinsic rewards
        (RND) rsl_rl's own path runs."""
        if self.writer is None or intrinsic_rewards is not None:
            return super().process_env_step(rewards, dones, extras, intrinsic_rewards)
        if "episode" in extras:
            self.ep_extras.append(extras["episode"])
        elif "log" in extras:
            self.ep_extras.append(extras["log"])
        self.cur_reward_sum += rewards
        self.cur_episode_length += 1
        done = dones > 0
        self._finished.append((done, self.cur_reward_sum.clone(), self.cur_episode_length.clone()))
        self.cur_reward_sum.masked_fill_(done, 0.0)
        self.cur_episode_length.masked_fill_(done, 0.0)

    def flush_finished_episodes(self) -> None:
        """Move the episodes finished since the last call into ``rewbuffer``/``lenbuffer`` (one host read)."""
        if not self._finished:
            return
        done = torch.stack([d for d, _, _ in self._finished])  # [steps, N], step-major like rsl_rl's loop
        self.rewbuffer.extend(torch.stack([r for _, r, _ in self._finished])[done].cpu().tolist())
        self.lenbuffer.extend(torch.stack([n for _, _, n in self._finished])[done].cpu().tolist())
        self._finished.clear()

    def init_logging_writer(self) -> None:
        with contextlib.redirect_stdout(io.StringIO()):
            super().init_logging_writer()

    def log(self, it: int, start_it: int, total_it: int, collect_time: float, learn_time: float,
            *args: Any, **kwargs: Any) -> None:
        self.flush_finished_episodes()
        if self.writer is not None:
            with contextlib.redirect_stdout(io.StringIO()):
                super().log(it, start_it, total_it, collect_time, learn_time, *args, **kwargs)
            if self.progress is not None:
                steps = self.cfg["num_steps_per_env"] * self.num_envs * self.gpu_world_size
                self.progress.update(
                    it,
                    steps / max(collect_time + learn_time, 1e-9),
                    statistics.mean(self.rewbuffer) if self.rewbuffer else None,
                    statistics.mean(self.lenbuffer) if self.lenbuffer else None,
                )
        if self.on_iteration is not None:
            self.on_iteration(it)


class TailwarpRunner(OnPolicyRunner):
    """rsl_rl 5.5's OnPolicyRunner with:

    * iterations counted from 1 (``model_<k>.pt`` = after k iterations; ``iter`` in the file = k), so
      loading a checkpoint and learning on never repeats an iteration;
    * atomic checkpoints whose ``infos`` carry plain values only (curriculum state, layout, ...);
    * a progress line instead of rsl_rl's per-iteration text (TensorBoard unchanged).
    """

    def __init__(self, env, train_cfg: dict, log_dir: str | None = None, device: str = "cpu",
                 infos: dict | None = None, on_checkpoint: Callable[[Path, int], None] | None = None,
                 quiet: bool = True) -> None:
        out = io.StringIO()
        with contextlib.redirect_stdout(out) if quiet else contextlib.nullcontext():
            super().__init__(env, train_cfg, log_dir=log_dir, device=device)
        self.logger = TailwarpLogger(
            log_dir=log_dir, cfg=self.cfg, env_cfg=self.env.cfg, num_envs=self.env.num_envs,
            is_distributed=self.is_distributed, gpu_world_size=self.gpu_world_size,
            gpu_global_rank=self.gpu_global_rank, device=self.device,
        )
        self.logger.git_status_repos = [str(Path(__file__).resolve().parent)]
        self.logger.on_iteration = self._on_iteration
        self.infos = dict(infos or {})
        self.on_checkpoint = on_checkpoint
        self.iterations_done = 0
        self._last_saved: int | None = None
        self.time_budget_s: float | None = None  # set by train() from cfg.time_budget_s
        self.deadline_unix: float | None = None  # set by train() from cfg.time_deadline_unix
        self.stop_requested: str = ""  # set by a SIGTERM / SIGINT (tailwarp.stop_signals): pause after this iteration
        self._budget_t0 = time.monotonic()

    # -- iteration bookkeeping --------------------------------------------------------------------
    def _on_iteration(self, it: int) -> None:
        self.iterations_done = it
        if (self.is_distributed or self.stop_requested or self.time_budget_s is not None
                or self.deadline_unix is not None) and (why := self._budget_spent()):
            self.save_checkpoint(it)
            raise TimeBudgetReached(f"{why} after iteration {it}")

    def _budget_spent(self) -> str:
        """Why the run must stop now ("" while it may go on): a stop signal received, ``time_budget_s``
        seconds of training spent, or the wall clock past ``time_deadline_unix``. Under torch.distributed
        the ranks agree every iteration (any rank's reason stops them all, at the same iteration)."""
        why = ""
        if self.stop_requested:
            why = self.stop_requested
        elif self.time_budget_s is not None and time.monotonic() - self._budget_t0 >= self.time_budget_s:
            why = f"time_budget_s={self.time_budget_s:g} spent"
        elif self.deadline_unix is not None and time.time() >= self.deadline_unix:
            why = f"time_deadline_unix={self.deadline_unix:.0f} passed"
        if self.is_distributed:
            flag = torch.tensor([float(bool(why))], device=self.device)
            torch.distributed.all_reduce(flag, op=torch.distributed.ReduceOp.MAX)
            return (why or "another rank's stop (signal or time budget)") if flag.item() else ""
        return why

    def learn_to(self, total: int, progress: TrainingProgress | None = None) -> None:
        """Train until ``total`` iterations are done (continuing from ``iterations_done``)."""
        start = self.iterations_done
        if total <= start:
            return
        self.logger.progress = progress
        # rsl_rl runs range(current_learning_iteration, current_learning_iteration + n); counting from 1
        # makes each index the number of iterations done after it, and its own save_interval checkpoints
        # and final checkpoint land on model_<iterations done>.pt.
        self.current_learning_iteration = start + 1
        try:
            self.learn(total - start)
        finally:
            writer = self.logger.writer
            if writer is not None and hasattr(writer, "close"):
                writer.close()

    # -- checkpoints --------------------------------------------------------------------------------
    def save(self, path: str, infos: dict | None = None) -> None:  # called by rsl_rl's learn()
        self.save_checkpoint(int(self.current_learning_iteration))

    def checkpoint_dict(self, iterations_done: int) -> dict:
        saved = self.alg.save()
        saved["iter"] = int(iterations_done)
        infos = dict(self.infos)
        infos.update(format=CHECKPOINT_FORMAT, iterations_done=int(iterations_done),
                     curriculum_state=self.env.curriculum_state())
        saved["infos"] = to_plain(infos)
        return saved

    def save_checkpoint(self, iterations_done: int) -> Path | None:
        log_dir = self.logger.log_dir
        if log_dir is None or self.logger.disable_logs or self._last_saved == iterations_done:
            return None
        path = Path(log_dir) / ckpt_io.checkpoint_name(iterations_done)
        ckpt_io.save_checkpoint(path, self.checkpoint_dict(iterations_done))
        ckpt_io.prune_superseded(log_dir, int(self.cfg["save_interval"]), keep=path)
        self._last_saved = iterations_done
        self.logger.save_model(str(path), iterations_done)
        if self.on_checkpoint is not None:
            self.on_checkpoint(path, iterations_done)
        return path

    def load(self, path: str, load_cfg: dict | None = None, strict: bool = True,
             map_location: str | None = None) -> dict:
        """rsl_rl's ``load``, reading with ``weights_only=True`` and counting iterations tailwarp's way."""
        data = ckpt_io.load_checkpoint(path, map_location=map_location)
        self.load_state(data, load_cfg, strict)
        return data["infos"]

    def load_state(self, data: dict, load_cfg: dict | None, strict: bool = True) -> None:
        try:
            load_iteration = self.alg.load(data, load_cfg, strict)
        except (RuntimeError, KeyError) as e:
            first = str(e).strip().splitlines()[0]
            raise CheckpointError(
                f"checkpoint {data.get('infos', {}).get('path', '')} does not match the networks of "
                f"agent.actor / agent.critic ({first[:200]})"
            ) from None
        if load_iteration:
            self.iterations_done = ckpt_io.checkpoint_iterations(data)

    def describe(self) -> str:
        def mlp(model) -> str:
            dims = [getattr(model, "obs_dim", "?")]
            dims += [m.out_features for m in model.modules() if isinstance(m, torch.nn.Linear)]
            n = sum(p.numel() for p in model.parameters())
            return "→".join(str(d) for d in dims) + f" ({n:,} params)"

        return f"actor {mlp(self.alg._raw_actor)}, critic {mlp(self.alg._raw_critic)}"



# --------------------------------------------------------------------------------------------------
# Exploration noise
# --------------------------------------------------------------------------------------------------
def cap_action_std(runner: OnPolicyRunner, actions: list[str], prefix: str, cap: float) -> list[str]:
    """Sample the actions whose name starts with ``prefix`` with a std of at most ``cap``: the actor's
    Gaussian clamps its learned std per action (``std_range`` made a pair of ``[A]`` tensors; the other
    actions keep the scalar range). The clamp happens where rsl_rl's own does, in the distribution's
    ``update``, so sampling, log-probabilities and entropy all see it, and a capped std gets no gradient.
    Nothing in the checkpoint changes (``std_range`` is not a parameter): apply it on every start and
    resume. Returns the capped action names."""
    actor = getattr(runner.alg, "_raw_actor", runner.alg.actor)
    dist = getattr(actor, "distribution", None)
    if dist is None or not hasattr(dist, "std_range"):
        raise ValueError("cap_action_std: the actor has no Gaussian distribution with a std_range")
    param = dist.std_param if dist.std_type == "scalar" else dist.log_std_param
    if param.numel() != len(actions):
        raise ValueError(f"cap_action_std: {param.numel()} action stds, {len(actions)} action names")
    lo, hi = float(torch.as_tensor(dist.std_range[0]).min()), torch.as_tensor(dist.std_range[1])
    ids = [i for i, a in enumerate(actions) if a.startswith(prefix)]
    high = torch.broadcast_to(hi.to(param.device, torch.float32), param.shape).clone()
    high[ids] = torch.clamp(high[ids], max=float(cap))
    low = torch.full_like(high, lo)
    dist.std_range = [low, high]
    dist.log_std_range = [low.log(), high.log()]
    return [actions[i] for i in ids]


# --------------------------------------------------------------------------------------------------
# Policies for eval / play / export_policy
# --------------------------------------------------------------------------------------------------
def make_policy_runner(cfg: DictConfig, env, checkpoint: str | os.PathLike | None = None,
                       device: str | None = None) -> tuple[TailwarpRunner, dict]:
    """An rsl_rl runner for ``env`` (no run folder, no logging) with a checkpoint's actor and critic
    loaded; ``checkpoint=None`` uses :func:`resolve_checkpoint`. The layouts are checked first.
    Returns ``(runner, checkpoint dict)``; ``runner.get_inference_policy(device)`` gives the policy
    (call it with the env's observation TensorDict), ``runner.export_policy_to_onnx(dir)`` exports."""
    path = Path(checkpoint) if checkpoint is not None else resolve_checkpoint(cfg)
    data = load_policy_checkpoint(path)
    check_layout(data, to_plain(env.observation_layout()), path)
    device = device or str(getattr(env, "device", "cpu"))
    train_cfg = copy.deepcopy(OmegaConf.to_container(cfg.agent, resolve=True))
    runner = TailwarpRunner(env, train_cfg, log_dir=None, device=device, infos=dict(data.get("infos") or {}))
    runner.load_state(data, {"actor": True, "critic": True, "optimizer": False, "iteration": True})
    return runner, data


