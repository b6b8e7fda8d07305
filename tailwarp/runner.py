"""Training runs: run folders, manifest, stage handoff, resume, and rsl_rl's OnPolicyRunner.

``train(cfg)`` is ``mode=train``. One run folder per run::

    <run_root>/<task>/<robot>/stage<k>/<YYYYmmdd-HHMMSS>-seed<s>/
        config.yaml        the resolved config (device, seed and max_iterations filled in)
        manifest.json      task, robot, stage, seed, init_from, git commit, package versions, iterations
                           done, curriculum state, finished flag, timing (tailwarp.manifest)
        model_<k>.pt       checkpoints after k iterations: model_0 (the starting policy), every
                           agent.save_interval-th, and the last; atomic, weights_only-loadable
        events.out.tfevents.*   TensorBoard (rsl_rl's logger)
        git/<repo>.diff    the uncommitted changes of the checkout that ran (rsl_rl's logger)

Helpers for the other modes (documented in docs/architecture.md): :func:`find_latest_run`,
:func:`resolve_checkpoint`, :func:`load_policy_checkpoint`, :func:`make_policy_runner`.
"""

from __future__ import annotations

import contextlib
import copy
import gc
import io
import os
import random
import re
import statistics
import sys
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np
import torch
from omegaconf import DictConfig, OmegaConf
from rsl_rl.runners import OnPolicyRunner
from rsl_rl.utils.logger import Logger

from tailwarp import checkpoints as ckpt_io
from tailwarp.checkpoints import CHECKPOINT_FORMAT, CheckpointError
from tailwarp.config import (
    ConfigError,
    DistInfo,
    resolve_device,
    resolve_path,
    robot_label,
    stage_index,
    task_name,
    to_plain,
)
from tailwarp.manifest import (
    git_info,
    host_info,
    now_iso,
    package_versions,
    read_manifest,
    write_manifest,
)
from tailwarp.progress import TrainingProgress

# Keys that may differ between a run and its resumption without changing what is trained.
RUNTIME_KEYS = ("mode", "resume", "max_iterations", "init_from", "checkpoint", "out", "run_root", "device")


class TimeBudgetReached(Exception):
    """Raised by the runner at an iteration boundary once ``time_budget_s`` is spent (after saving)."""


class TrainError(RuntimeError):
    """A training request that cannot be carried out; the message (one line) says why."""


USER_ERRORS = (ConfigError, CheckpointError, TrainError)


# --------------------------------------------------------------------------------------------------
# Finding runs and checkpoints (also used by eval / play / export_policy)
# --------------------------------------------------------------------------------------------------
def stage_dir(run_root: str | os.PathLike, task: str, robot: str, stage: int) -> Path:
    return Path(run_root) / task / robot / f"stage{int(stage)}"


def list_runs(run_root: str | os.PathLike, task: str, robot: str, stage: int,
              finished: bool | None = None) -> list[Path]:
    """Run folders (those with a manifest) of one task/robot/stage, oldest first. ``finished=True``
    keeps finished runs only, ``False`` unfinished ones only, ``None`` all."""
    base = stage_dir(run_root, task, robot, stage)
    runs = []
    if base.is_dir():
        for d in base.iterdir():
            if not d.is_dir():
                continue
            m = read_manifest(d)
            if m is None:
                continue
            if finished is not None and bool(m.get("finished")) != finished:
                continue
            runs.append((float(m.get("timing", {}).get("created_unix", 0.0)), d.name, d))
    return [d for _, _, d in sorted(runs)]


def find_latest_run(run_root: str | os.PathLike, task: str, robot: str, stage: int,
                    finished: bool = True) -> Path | None:
    """The newest run folder of ``task``/``robot``/``stage`` under ``run_root`` (by creation time), or
    None. ``finished=True``: only runs that reached their max_iterations; ``False``: any run."""
    runs = list_runs(run_root, task, robot, stage, finished=True if finished else None)
    return runs[-1] if runs else None


def run_checkpoint(run_dir: str | os.PathLike) -> Path:
    """The checkpoint a run folder stands for: the one its manifest names, else its newest file."""
    run_dir = Path(run_dir)
    m = read_manifest(run_dir) or {}
    name = m.get("checkpoint")
    if name and (run_dir / name).is_file():
        return run_dir / name
    return ckpt_io.latest_checkpoint(run_dir)


def load_policy_checkpoint(path: str | os.PathLike, map_location: str | torch.device | None = "cpu") -> dict:
    """Safely load a checkpoint (a ``model_<k>.pt`` file, or a run folder: its checkpoint) with
    ``torch.load(weights_only=True)``; raises :class:`CheckpointError` with a one-line reason."""
    path = Path(path)
    if path.is_dir():
        path = run_checkpoint(path)
    data = ckpt_io.load_checkpoint(path, map_location=map_location)
    data.setdefault("infos", {})["path"] = str(path)
    return data


def resolve_checkpoint(cfg: DictConfig) -> Path:
    """The checkpoint ``cfg.checkpoint`` names for eval/play/export_policy: a file; a run folder (its
    checkpoint); or null, the newest finished run of cfg's task/robot/stage under ``run_root``, else the
    shipped policy ``<run_root>/zoo/<task>-<robot>/`` (see scripts/make_zoo.py)."""
    if cfg.get("checkpoint"):
        path = resolve_path(cfg.checkpoint)
        if path.is_dir():
            return run_checkpoint(path)
        if not path.is_file():
            raise CheckpointError(f"checkpoint={cfg.checkpoint}: no such file or run folder ({path})")
        return path
    task, robot, stage = task_name(cfg), robot_label(cfg), stage_index(cfg)
    run_root = resolve_path(cfg.run_root)
    run = find_latest_run(run_root, task, robot, stage, finished=True) or zoo_policy(run_root, task, robot, stage)
    if run is None:
        raise TrainError(
            f"checkpoint=null looks for the newest finished run in {stage_dir(run_root, task, robot, stage)}/ "
            f"and a shipped policy in {zoo_dir(run_root, task, robot)}/, and found neither; train one "
            f"(python -m tailwarp task={task} robot={robot} stage={stage}) or pass checkpoint=PATH"
        )
    return run_checkpoint(run)


def zoo_dir(run_root: str | os.PathLike, task: str, robot: str) -> Path:
    """Where a shipped policy of ``task``/``robot`` lives: ``<run_root>/zoo/<task>-<robot>/``."""
    return Path(run_root) / "zoo" / f"{task}-{robot}"


def zoo_policy(run_root: str | os.PathLike, task: str, robot: str, stage: int) -> Path | None:
    """The shipped policy folder of ``task``/``robot`` if its manifest says it is of ``stage``, else None."""
    folder = zoo_dir(run_root, task, robot)
    m = read_manifest(folder) or {}
    return folder if m and int(m.get("stage", 1)) == int(stage) else None


def check_layout(ckpt: dict, layout: dict, source: str | os.PathLike) -> None:
    """Refuse a checkpoint whose observation/action layout differs from the env's."""
    saved = (ckpt.get("infos") or {}).get("observation_layout")
    if saved is None:
        return  # a plain rsl_rl checkpoint: strict state-dict loading still checks the shapes
    diff = ckpt_io.describe_layout_difference(to_plain(saved), to_plain(layout))
    if diff:
        raise TrainError(f"checkpoint {source} does not fit this env, the observation/action layouts differ: {diff}")


# --------------------------------------------------------------------------------------------------
# rsl_rl with tailwarp's logging and checkpoints
# --------------------------------------------------------------------------------------------------
class TailwarpLogger(Logger):
    """rsl_rl's Logger, TensorBoard and all, whose per-iteration console text is replaced by one
    progress line (``tailwarp.progress``)."""

    progress: TrainingProgress | None = None
    on_iteration: Callable[[int], None] | None = None

    def init_logging_writer(self) -> None:
        with contextlib.redirect_stdout(io.StringIO()):
            super().init_logging_writer()

    def log(self, it: int, start_it: int, total_it: int, collect_time: float, learn_time: float,
            *args: Any, **kwargs: Any) -> None:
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
        self._budget_t0 = time.monotonic()

    # -- iteration bookkeeping --------------------------------------------------------------------
    def _on_iteration(self, it: int) -> None:
        self.iterations_done = it
        if self.time_budget_s is not None and self._budget_spent():
            self.save_checkpoint(it)
            raise TimeBudgetReached(f"time_budget_s={self.time_budget_s:g} spent after iteration {it}")

    def _budget_spent(self) -> bool:
        """Whether the wall-clock budget is spent; under torch.distributed rank 0 decides for all ranks."""
        spent = time.monotonic() - self._budget_t0 >= self.time_budget_s
        if self.is_distributed:
            flag = torch.tensor([float(spent)], device=self.device)
            torch.distributed.broadcast(flag, src=0)
            spent = bool(flag.item())
        return spent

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
# train
# --------------------------------------------------------------------------------------------------
def seed_everything(seed: int) -> None:
    random.seed(seed)
    np.random.seed(seed % (2**32))
    torch.manual_seed(seed)
    if torch.cuda.is_available():
        torch.cuda.manual_seed_all(seed)


def resolve_max_iterations(cfg: DictConfig) -> int:
    """``max_iterations``, else the task's default for this stage: ``task.max_iterations`` (an int, or
    a mapping from stage index to int), else ``curriculum.max_iterations``."""
    if cfg.get("max_iterations") is not None:
        return int(cfg.max_iterations)
    stage = stage_index(cfg)
    for group in ("task", "curriculum"):
        node = cfg.get(group)
        if not isinstance(node, DictConfig):
            continue
        value = node.get("max_iterations")
        if isinstance(value, DictConfig):
            value = next((value.get(k) for k in (stage, str(stage), f"stage{stage}") if value.get(k) is not None), None)
        if value is not None:
            return int(value)
    raise ConfigError(
        f"max_iterations: task '{task_name(cfg)}' stage {stage} has no default (task.max_iterations); "
        "pass max_iterations=N"
    )


def create_run_dir(run_root: Path, task: str, robot: str, stage: int, seed: int) -> Path:
    base = stage_dir(run_root, task, robot, stage)
    base.mkdir(parents=True, exist_ok=True)
    stem = f"{time.strftime('%Y%m%d-%H%M%S')}-seed{seed}"
    for n in range(1000):
        d = base / (stem if n == 0 else f"{stem}-{n}")
        try:
            d.mkdir()
            return d
        except FileExistsError:
            continue
    raise TrainError(f"cannot create a run folder in {base}")


def _resolve_resume(cfg: DictConfig, run_root: Path, task: str, robot: str, stage: int) -> tuple[Path, Path]:
    """(run folder, checkpoint) that ``resume=true|PATH`` continues."""
    if cfg.resume is True:
        run = find_latest_run(run_root, task, robot, stage, finished=False)
        if run is None:
            raise TrainError(
                f"resume=true continues the newest run in {stage_dir(run_root, task, robot, stage)}/ "
                "and there is none; start one without resume, or pass resume=PATH"
            )
        return run, run_checkpoint(run)
    path = resolve_path(cfg.resume)
    if path.is_dir():
        run, ckpt = path, run_checkpoint(path)
    elif path.is_file():
        run, ckpt = path.parent, path
    else:
        raise TrainError(f"resume={cfg.resume}: no run folder or checkpoint at {path}")
    if read_manifest(run) is None:
        raise TrainError(f"resume={cfg.resume}: {run} is not a tailwarp run folder (no manifest.json)")
    return run, ckpt


def _current_overrides() -> list[str]:
    try:
        from hydra.core.hydra_config import HydraConfig

        if HydraConfig.initialized():
            return list(HydraConfig.get().overrides.task)
    except Exception:  # noqa: BLE001
        pass
    return []


def _sets_max_iterations(cfg: DictConfig) -> bool:
    """Whether this invocation asks for a target (max_iterations=N on its command line)."""
    current = _current_overrides()
    if not current:
        return cfg.get("max_iterations") is not None
    return any(re.match(r"^[+~]*max_iterations=", o) for o in current)


def resume_overrides(original: list[str], current: list[str]) -> list[str]:
    """The command line of a resumed run: the run's own overrides (from its manifest) without the
    per-invocation keys (RUNTIME_KEYS), then this invocation's; for a key given twice the later wins."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    parser = OverridesParser.create()
    merged: dict[str, str] = {}
    for lines, drop_runtime in ((original, True), (current, False)):
        for line in lines:
            key = parser.parse_overrides([line])[0].key_or_group
            if drop_runtime and key.split(".")[0] in RUNTIME_KEYS:
                continue
            merged.pop(key, None)
            merged[key] = line
    return list(merged.values())


def _compose(overrides: list[str]) -> DictConfig:
    """Compose conf/config.yaml with Hydra's compose API (inside a running Hydra app or outside)."""
    from hydra import compose, initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra

    from tailwarp.config import CONF_DIR

    if GlobalHydra.instance().is_initialized():
        return compose(config_name="config", overrides=overrides)
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3", job_name="tailwarp"):
        return compose(config_name="config", overrides=overrides)


def resume_config(cfg: DictConfig, run_dir: Path) -> DictConfig:
    """The config a resumed run continues with: composed from the run's recorded overrides with this
    command line's on top, so ``resume=PATH`` alone continues with the run's own settings."""
    from tailwarp.config import validate_config

    manifest = read_manifest(run_dir) or {}
    overrides = resume_overrides(list(manifest.get("overrides") or []), _current_overrides())
    if not _current_overrides():  # called without Hydra's record of the command line (API use)
        return cfg
    try:
        new = _compose(overrides)
    except Exception as e:  # noqa: BLE001
        raise TrainError(f"resume: the run's recorded overrides no longer compose ({str(e).strip().splitlines()[0]})") from None
    validate_config(new)
    want = {"task": manifest.get("task"), "robot": manifest.get("robot"), "stage": manifest.get("stage")}
    have = {"task": task_name(new), "robot": robot_label(new), "stage": stage_index(new)}
    if want != have:
        diff = ", ".join(f"{k}={want[k]} (not {have[k]})" for k in want if want[k] != have[k])
        raise TrainError(f"resume={cfg.resume}: that run is {diff}; drop the override or resume another run")
    return new


def _resolve_init_from(cfg: DictConfig, run_root: Path, task: str, robot: str, stage: int) -> Path | None:
    value = cfg.init_from if cfg.get("init_from") is not None else cfg.stage.get("init_from")
    if value is None or value == "none":
        return None
    if value == "previous_stage":
        prev = stage - 1
        where = stage_dir(run_root, task, robot, prev)
        run = find_latest_run(run_root, task, robot, prev, finished=True)
        if run is None:
            unfinished = len(list_runs(run_root, task, robot, prev, finished=False))
            note = f" ({unfinished} unfinished)" if unfinished else ""
            raise TrainError(
                f"stage {stage} starts from the newest finished stage-{prev} run of task={task} robot={robot}, "
                f"and {where}/ has none{note}; train it first (python -m tailwarp task={task} "
                f"robot={robot} stage={prev}) or pass init_from=PATH"
            )
        return run_checkpoint(run)
    path = resolve_path(value)
    if path.is_dir():
        return run_checkpoint(path)
    if path.is_file():
        return path
    raise TrainError(f"init_from={value}: no run folder or checkpoint at {path}")


def _config_diff(old: Any, new: Any, prefix: str = "") -> dict[str, list]:
    """Leaf keys whose values differ between two plain config dicts."""
    out: dict[str, list] = {}
    if isinstance(old, dict) and isinstance(new, dict):
        for k in sorted(set(old) | set(new), key=str):
            key = f"{prefix}.{k}" if prefix else str(k)
            if not prefix and k in RUNTIME_KEYS:
                continue
            out.update(_config_diff(old.get(k), new.get(k), key))
    elif old != new:
        out[prefix] = [old, new]
    return out


def free_device_memory() -> None:
    gc.collect()
    if torch.cuda.is_available():
        torch.cuda.empty_cache()


def train(cfg: DictConfig, env_factory: Callable[[DictConfig], Any] | None = None) -> Path | None:
    """``mode=train``: build the env and PPO, train to ``max_iterations``, write the run folder.

    Returns the run folder (None on torchrun ranks other than 0, which write nothing).
    ``env_factory(cfg)`` builds the env (default ``tailwarp.env.make_env``).
    """
    dist = DistInfo.from_env()
    task, robot, stage = task_name(cfg), robot_label(cfg), stage_index(cfg)
    run_root = resolve_path(cfg.run_root)

    # Where the weights come from; every error here comes before anything is simulated.
    resuming = cfg.resume not in (False, None)
    start_ckpt, start_path, run_dir = None, None, None
    if resuming:
        run_dir, start_path = _resolve_resume(cfg, run_root, task, robot, stage)
        cfg = resume_config(cfg, run_dir)
        task, robot, stage = task_name(cfg), robot_label(cfg), stage_index(cfg)
    else:
        start_path = _resolve_init_from(cfg, run_root, task, robot, stage)
    device = resolve_device(cfg.device, dist)
    seed = int(cfg.seed) + dist.rank
    if start_path is not None:
        start_ckpt = load_policy_checkpoint(start_path)
    if resuming and not _sets_max_iterations(cfg):  # continue to the run's own target
        total = int((read_manifest(run_dir) or {}).get("max_iterations") or resolve_max_iterations(cfg))
    else:
        total = resolve_max_iterations(cfg)
    start = ckpt_io.checkpoint_iterations(start_ckpt) if resuming else 0
    if resuming and start >= total:
        raise TrainError(
            f"run {run_dir} already has {start} iterations (max_iterations={total}); "
            f"pass max_iterations=N with N > {start} to train it further"
        )

    run_cfg = copy.deepcopy(cfg)
    run_cfg.device, run_cfg.seed, run_cfg.max_iterations = device, seed, total
    run_cfg.run_root = str(run_root)
    seed_everything(seed)

    if env_factory is None:
        from tailwarp.env import make_env as env_factory  # noqa: N813 - lazy: the simulator is heavy
    env = env_factory(run_cfg)
    manifest: dict = {}
    progress = None
    try:
        layout = to_plain(env.observation_layout())
        if start_ckpt is not None:
            check_layout(start_ckpt, layout, start_path)
        if dist.is_main and run_dir is None:
            run_dir = create_run_dir(run_root, task, robot, stage, int(cfg.seed))
        main = dist.is_main
        train_cfg = copy.deepcopy(OmegaConf.to_container(run_cfg.agent, resolve=True))
        resolved = to_plain(OmegaConf.to_container(run_cfg, resolve=True))

        def on_checkpoint(path: Path, done: int) -> None:
            manifest.update(iterations_done=done, checkpoint=path.name,
                            checkpoints=[p.name for _, p in ckpt_io.list_checkpoints(run_dir)],
                            curriculum_state=to_plain(env.curriculum_state()))
            write_manifest(run_dir, manifest)

        runner = TailwarpRunner(
            env, train_cfg, log_dir=str(run_dir) if main else None, device=device,
            infos={"task": task, "robot": robot, "stage": stage, "seed": seed, "observation_layout": layout},
            on_checkpoint=on_checkpoint if main else None,
        )
        if resuming:
            runner.load_state(start_ckpt, {"actor": True, "critic": True, "optimizer": True, "iteration": True})
            state = (start_ckpt["infos"] or {}).get("curriculum_state")
            if state is not None:
                env.load_curriculum_state(state)
        elif start_ckpt is not None:
            # Stage handoff / init_from: the networks and their normalizers; optimizer and iteration fresh.
            runner.load_state(start_ckpt, {"actor": True, "critic": True, "optimizer": False, "iteration": False})
        runner.iterations_done = start
        env.set_iteration(start)

        label = f"[{task}/{robot}/stage{stage} seed{int(cfg.seed)}]"
        if main:
            manifest = _start_manifest(run_dir, resolved, task, robot, stage, seed, total, start, layout,
                                       start_path if not resuming else None, start_ckpt, dist, device,
                                       resuming, env)
            _print_header(label, run_dir, runner, start, total, start_path, resuming, device, cfg)
        if not resuming:
            runner.save_checkpoint(0)  # model_0.pt: the starting policy (stage 2: stage 1's final one)
        progress = TrainingProgress(label, start, total, enabled=main)
        t0 = time.monotonic()
        runner.time_budget_s = None if cfg.get("time_budget_s") is None else float(cfg.time_budget_s)
        runner._budget_t0 = t0
        try:
            runner.learn_to(total, progress)
        except TimeBudgetReached as e:
            progress.close()
            if main:
                manifest.update(status="paused", finished=False, error=None, iterations_done=runner.iterations_done,
                                curriculum_state=to_plain(env.curriculum_state()))
                _add_timing(manifest, time.monotonic() - t0, runner.iterations_done - start, env, train_cfg, dist)
                write_manifest(run_dir, manifest)
                print(f"{label} {e}: paused at {run_dir} ({manifest['checkpoint']}); "
                      f"continue with resume={run_dir}", flush=True)
            return run_dir if main else None
        except BaseException as e:
            if main:
                manifest.update(status="interrupted" if isinstance(e, KeyboardInterrupt) else "failed",
                                error=f"{type(e).__name__}: {str(e).strip().splitlines()[0] if str(e).strip() else ''}")
                _add_timing(manifest, time.monotonic() - t0, runner.iterations_done - start, env, train_cfg, dist)
                write_manifest(run_dir, manifest)
            raise
        progress.close()
        if main:
            runner.save_checkpoint(runner.iterations_done)
            manifest.update(status="finished", finished=True, error=None,
                            iterations_done=runner.iterations_done,
                            curriculum_state=to_plain(env.curriculum_state()))
            _add_timing(manifest, time.monotonic() - t0, runner.iterations_done - start, env, train_cfg, dist)
            manifest["timing"]["finished"] = now_iso()
            write_manifest(run_dir, manifest)
            print(f"{label} finished: {run_dir} ({manifest['checkpoint']})", flush=True)
        return run_dir if main else None
    except BaseException as e:
        if run_dir is not None:
            e.tailwarp_run_dir = str(run_dir)  # type: ignore[attr-defined]  (multirun summary)
        raise
    finally:
        if progress is not None:
            progress.close()
        try:
            env.close()
        finally:
            del env
            free_device_memory()


def _start_manifest(run_dir: Path, resolved: dict, task: str, robot: str, stage: int, seed: int, total: int,
                    start: int, layout: dict, init_path: Path | None, start_ckpt: dict | None,
                    dist: DistInfo, device: str, resuming: bool, env) -> dict:
    from tailwarp.checkpoints import atomic_write_text

    if resuming:
        manifest = read_manifest(run_dir) or {}
        old_cfg_path = run_dir / "config.yaml"
        changed = {}
        if old_cfg_path.is_file():
            old = to_plain(OmegaConf.to_container(OmegaConf.load(old_cfg_path), resolve=False))
            changed = _config_diff(old, resolved)
        if changed:
            keys = ", ".join(list(changed)[:8]) + (" ..." if len(changed) > 8 else "")
            print(f"warning: resuming {run_dir.name} with a config that differs from the run's in: {keys}",
                  file=sys.stderr, flush=True)
        manifest.setdefault("resumes", []).append({
            "at_iteration": start, "from_checkpoint": str(start_ckpt["infos"].get("path")) if start_ckpt else None,
            "time": now_iso(), "changed": changed, "git": git_info(), "host": host_info(),
        })
        manifest.update(status="running", finished=False, max_iterations=total, error=None)
        write_manifest(run_dir, manifest)
        return manifest

    atomic_write_text(run_dir / "config.yaml", OmegaConf.to_yaml(OmegaConf.create(resolved)))
    init = None
    if init_path is not None:
        init = {"checkpoint": str(init_path), "run": str(init_path.parent),
                "iterations": ckpt_io.checkpoint_iterations(start_ckpt),
                "stage": (start_ckpt.get("infos") or {}).get("stage")}
    choices, overrides = {}, []
    try:
        from hydra.core.hydra_config import HydraConfig

        if HydraConfig.initialized():
            hc = HydraConfig.get()
            choices = {k: v for k, v in hc.runtime.choices.items() if not str(k).startswith("hydra")}
            overrides = list(hc.overrides.task)
    except Exception:  # noqa: BLE001
        pass
    manifest = {
        "task": task, "robot": robot, "stage": stage, "seed": seed,
        "status": "running", "finished": False, "error": None,
        "max_iterations": total, "iterations_done": start,
        "init_from": init,
        "checkpoint": None, "checkpoints": [],
        "curriculum_state": to_plain(env.curriculum_state()),
        "observation_layout": layout,
        "num_envs": int(resolved.get("num_envs", 0)), "device": device, "world_size": dist.world_size,
        "choices": to_plain(choices), "overrides": overrides,
        "git": git_info(), "packages": package_versions(), "host": host_info(),
        "timing": {"created": now_iso(), "created_unix": time.time(), "finished": None,
                   "train_seconds": 0.0, "env_steps": 0},
        "resumes": [],
    }
    write_manifest(run_dir, manifest)
    return manifest


def _add_timing(manifest: dict, seconds: float, iterations: int, env, train_cfg: dict, dist: DistInfo) -> None:
    timing = manifest.setdefault("timing", {})
    steps = int(iterations) * int(train_cfg["num_steps_per_env"]) * int(env.num_envs) * dist.world_size
    timing["train_seconds"] = float(timing.get("train_seconds", 0.0)) + float(seconds)
    timing["env_steps"] = int(timing.get("env_steps", 0)) + steps
    if timing["train_seconds"] > 0:
        timing["env_steps_per_s"] = timing["env_steps"] / timing["train_seconds"]


def _print_header(label: str, run_dir: Path, runner: TailwarpRunner, start: int, total: int,
                  start_path: Path | None, resuming: bool, device: str, cfg: DictConfig) -> None:
    what = "resuming" if resuming else "training"
    src = ""
    if start_path is not None:
        src = f", {'from' if resuming else 'starting from'} {start_path}"
    print(f"{label} {what} iterations {start}→{total} on {device}, {runner.env.num_envs} envs{src}", flush=True)
    print(f"{label} {runner.describe()}", flush=True)
    print(f"{label} run folder {run_dir}", flush=True)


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


# --------------------------------------------------------------------------------------------------
# Multirun summary (a Hydra callback, configured in conf/config.yaml)
# --------------------------------------------------------------------------------------------------
try:
    from hydra.experimental.callback import Callback as _HydraCallback
except Exception:  # noqa: BLE001
    _HydraCallback = object  # type: ignore[misc,assignment]


class SweepSummary(_HydraCallback):  # type: ignore[misc]
    """Says, at the end of a multirun, which jobs finished and which failed (and where their run
    folders are); also writes ``summary.json`` into the sweep folder. Hydra goes on with the next job
    when one fails and exits non-zero at the end."""

    def __init__(self) -> None:
        self.jobs: list[dict] = []
        self.sweep_dir: str | None = None
        self._printed = False
        self._atexit = False
        self._multirun = False

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        self._multirun = True
        try:
            self.sweep_dir = str(config.hydra.sweep.dir)
        except Exception:  # noqa: BLE001
            self.sweep_dir = None
        if not self._atexit:
            import atexit

            atexit.register(self.report)  # Hydra raises before on_multirun_end when a job failed
            self._atexit = True

    def on_job_end(self, config: DictConfig, job_return: Any, **kwargs: Any) -> None:
        from hydra.core.utils import JobStatus

        if not self._multirun:
            return
        status = getattr(job_return, "status", None)
        ok = status == JobStatus.COMPLETED
        value = getattr(job_return, "_return_value", None)
        entry = {"overrides": list(getattr(job_return, "overrides", []) or []),
                 "status": "ok" if ok else "failed"}
        if ok:
            entry["run_dir"] = str(value) if value is not None else None
        else:
            entry["error"] = f"{type(value).__name__}: {str(value).strip().splitlines()[0] if str(value).strip() else ''}"
            entry["run_dir"] = getattr(value, "tailwarp_run_dir", None)
            print(f"job failed ({' '.join(entry['overrides'])}): {entry['error']}", file=sys.stderr, flush=True)
        self.jobs.append(entry)

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        self.report()

    def report(self) -> None:
        if self._printed or not self.jobs:
            return
        self._printed = True
        failed = [j for j in self.jobs if j["status"] != "ok"]
        lines = [f"multirun: {len(self.jobs) - len(failed)} of {len(self.jobs)} jobs finished, {len(failed)} failed"]
        for j in self.jobs:
            where = j.get("run_dir") or "-"
            extra = f"  {j['error']}" if j["status"] != "ok" else ""
            lines.append(f"  {'ok    ' if j['status'] == 'ok' else 'FAILED'} {' '.join(j['overrides'])}  -> {where}{extra}")
        print("\n".join(lines), file=sys.stderr if failed else sys.stdout, flush=True)
        if self.sweep_dir:
            try:
                import json

                from tailwarp.checkpoints import atomic_write_text

                Path(self.sweep_dir).mkdir(parents=True, exist_ok=True)
                atomic_write_text(Path(self.sweep_dir) / "summary.json", json.dumps(self.jobs, indent=2) + "\n")
            except OSError:
                pass


def format_exception_line(e: BaseException) -> str:
    text = str(e).strip()
    return text.splitlines()[0] if text else type(e).__name__


__all__ = [
    "TrainError", "USER_ERRORS", "TailwarpRunner", "train", "find_latest_run", "list_runs", "run_checkpoint",
    "resolve_checkpoint", "load_policy_checkpoint", "make_policy_runner", "SweepSummary", "check_layout",
    "stage_dir",
]
