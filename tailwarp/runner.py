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

Helpers for the other modes live in tailwarp.runs (re-exported here; docs/architecture.md): :func:`find_latest_run`,
:func:`resolve_checkpoint`, :func:`load_policy_checkpoint`, :func:`make_policy_runner`.
"""

from __future__ import annotations

import copy
import gc
import random
import re
import sys
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np
import torch
from omegaconf import DictConfig, OmegaConf

from tailwarp import checkpoints as ckpt_io
from tailwarp.checkpoints import CheckpointError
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
from tailwarp.ppo_runner import TailwarpRunner, TimeBudgetReached, cap_action_std, make_policy_runner  # noqa: F401
from tailwarp.progress import TrainingProgress
from tailwarp.runs import (  # noqa: F401  (the helpers other modes use, re-exported from here)
    TrainError,
    check_layout,
    find_latest_run,
    list_runs,
    load_policy_checkpoint,
    resolve_checkpoint,
    run_checkpoint,
    stage_dir,
    zoo_dir,
    zoo_policy,
)
from tailwarp.stop_signals import pause_on_signals, refuse_after_stop
from tailwarp.sweep import SweepSummary  # noqa: F401  (re-exported)

# Keys that may differ between a run and its resumption without changing what is trained.
RUNTIME_KEYS = ("mode", "resume", "max_iterations", "init_from", "init_curriculum", "checkpoint", "out", "run_root",
                "device")

USER_ERRORS = (ConfigError, CheckpointError, TrainError)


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


ITERATION_ONLY_CURRICULA = ("none", "iteration_sigmoid")


def _start_curriculum(cfg: DictConfig, start_ckpt: dict | None, start_path: Path | None) -> dict | None:
    """``init_curriculum=checkpoint``: the curriculum state the run starts from (the starting checkpoint's),
    checked before anything is built; None for ``fresh``. The iteration counter still starts at 0 (it is
    the runner's), so a curriculum that follows the iteration alone has nothing to carry and is refused."""
    if cfg.get("init_curriculum", "fresh") != "checkpoint":
        return None
    if start_ckpt is None:
        raise TrainError("init_curriculum=checkpoint: this run starts from a fresh policy; it needs init_from=PATH "
                         "(or a stage handoff) to take the curriculum from")
    name = str(cfg.curriculum.name)
    if name in ITERATION_ONLY_CURRICULA:
        raise TrainError(f"init_curriculum=checkpoint: curriculum {name} follows the iteration alone, which restarts "
                         "at 0 with init_from; there is nothing to carry (resume=RUN continues a run with its iteration)")
    state = (start_ckpt.get("infos") or {}).get("curriculum_state")
    if not state:
        raise TrainError(f"init_curriculum=checkpoint: {start_path} holds no curriculum state")
    if state.get("name") != name:
        raise TrainError(f"init_curriculum=checkpoint: {start_path} was trained with curriculum {state.get('name')}, "
                         f"this run uses {name}; pick curriculum={state.get('name')} or init_curriculum=fresh")
    return dict(state)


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
    refuse_after_stop(f"[{task}/{robot}/stage{stage} seed{cfg.seed}]")  # a sweep stops at its first stop signal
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
    start_curriculum = None if resuming else _start_curriculum(cfg, start_ckpt, start_path)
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
        dropped: list[str] = []
        if start_ckpt is not None and not resuming and bool(run_cfg.robot.get("arm_locked", False)):
            # a locked-arm run from its arm robot's policy: same observations, the arm's actions dropped
            start_ckpt, dropped = ckpt_io.narrow_actions(start_ckpt, layout["actions"])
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
            # a heartbeat: a run that still says "running" long after this was killed without a word
            manifest.setdefault("timing", {})["checkpoint_unix"] = time.time()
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
            if start_curriculum is not None:  # init_curriculum=checkpoint: its counters and scales, iteration 0
                env.load_curriculum_state(start_curriculum)
        runner.iterations_done = start
        env.set_iteration(start)
        capped = []
        if run_cfg.get("arm_std_max") is not None:
            capped = cap_action_std(runner, layout["actions"], "arm_", float(run_cfg.arm_std_max))

        label = f"[{task}/{robot}/stage{stage} seed{int(cfg.seed)}]"
        if main:
            manifest = _start_manifest(run_dir, resolved, task, robot, stage, seed, total, start, layout,
                                       start_path if not resuming else None, start_ckpt, dist, device,
                                       resuming, env)
            _print_header(label, run_dir, runner, start, total, start_path, resuming, device, cfg)
            if run_cfg.get("arm_std_max") is not None:
                print(f"{label} arm_std_max={float(run_cfg.arm_std_max):g}: " + (
                    f"{len(capped)} arm actions sampled with a std of at most that" if capped
                    else "this robot's policy drives no arm joint, nothing to cap"), flush=True)
            if start_curriculum is not None:
                values = {k: v for k, v in start_curriculum.items() if k not in ("name", "iteration")}
                print(f"{label} init_curriculum=checkpoint: {start_curriculum['name']} starts from {start_path}'s "
                      f"{values}", flush=True)
            if dropped:
                manifest["init_from_dropped_actions"] = dropped
                write_manifest(run_dir, manifest)
                print(f"{label} robot.arm_locked: the policy of {start_path} drives the legs only; its outputs "
                      f"for {', '.join(dropped)} were dropped", flush=True)
        if not resuming:
            runner.save_checkpoint(0)  # model_0.pt: the starting policy (stage 2: stage 1's final one)
        def curriculum_values() -> dict[str, float]:  # numbers only: not its name or iteration count
            state = env.curriculum_state() or {}
            return {k: float(v) for k, v in state.items()
                    if k not in ("name", "iteration") and isinstance(v, (int, float)) and not isinstance(v, bool)}

        if bool(cfg.get("spread_episode_starts", False)):
            env.spread_episode_starts()
        progress = TrainingProgress(label, start, total, enabled=main, extra=curriculum_values)
        t0 = time.monotonic()
        runner.time_budget_s = None if cfg.get("time_budget_s") is None else float(cfg.time_budget_s)
        runner.deadline_unix = None if cfg.get("time_deadline_unix") is None else float(cfg.time_deadline_unix)
        runner._budget_t0 = t0
        try:
            with pause_on_signals(runner, label):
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
        previous = manifest.get("status")
        if previous == "running":
            # every way out of train() that Python sees marks the run; "running" means the process was
            # killed (SIGKILL, out of memory, the machine lost) after its last checkpoint
            last = (manifest.get("timing") or {}).get("checkpoint_unix")
            when = f", written {time.time() - float(last):.0f} s ago" if last else ""
            print(f"warning: {run_dir.name} still says status=running: the process that trained it ended without "
                  f"marking it (killed?). Resuming from its last checkpoint ({manifest.get('checkpoint')}{when}); "
                  f"iterations after it are lost.", file=sys.stderr, flush=True)
        old_cfg_path = run_dir / "config.yaml"
        changed = {}
        if old_cfg_path.is_file():
            old = to_plain(OmegaConf.to_container(OmegaConf.load(old_cfg_path), resolve=False))
            changed = _config_diff(old, resolved)
        if changed:
            keys = ", ".join(list(changed)[:8]) + (" ..." if len(changed) > 8 else "")
            print(f"warning: resuming {run_dir.name} with a config that differs from the run's in: {keys}",
                  file=sys.stderr, flush=True)
            # config.yaml describes how the newest checkpoints were trained (evaluation reads it, e.g. the
            # std cap for eval.actions=sample); the older values stay in the manifest's `resumes`.
            atomic_write_text(old_cfg_path, OmegaConf.to_yaml(OmegaConf.create(resolved)))
        manifest.setdefault("resumes", []).append({
            "at_iteration": start, "from_checkpoint": str(start_ckpt["infos"].get("path")) if start_ckpt else None,
            "previous_status": previous,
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
                "stage": (start_ckpt.get("infos") or {}).get("stage"),
                "curriculum": resolved.get("init_curriculum", "fresh")}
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

__all__ = [
    "TrainError", "USER_ERRORS", "TailwarpRunner", "train", "find_latest_run", "list_runs", "run_checkpoint",
    "resolve_checkpoint", "load_policy_checkpoint", "make_policy_runner", "SweepSummary", "check_layout",
    "stage_dir", "zoo_dir", "zoo_policy", "TimeBudgetReached",
]

