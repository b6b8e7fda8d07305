"""Finding runs and checkpoints: run folders, the newest finished run, shipped policies, safe loading.

Used by training (resume, stage handoff) and by eval / play / export_policy. Layout of a run folder:
see tailwarp/runner.py and runs/README.md; shipped policies: ``<run_root>/zoo/<task>-<robot>/``.
"""

from __future__ import annotations

import os
from pathlib import Path

import torch
from omegaconf import DictConfig

from tailwarp import checkpoints as ckpt_io
from tailwarp.checkpoints import CheckpointError  # noqa: F401  (re-exported for callers)
from tailwarp.config import resolve_path, robot_label, stage_index, task_name, to_plain
from tailwarp.manifest import read_manifest


class TrainError(RuntimeError):
    """A training request that cannot be carried out; the message (one line) says why."""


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
        shipped = read_manifest(zoo_dir(run_root, task, robot)) or {}
        other = (f"; the shipped policy there is of stage {shipped['stage']}: pass stage={shipped['stage']}"
                 if "stage" in shipped else "")
        raise TrainError(
            f"checkpoint=null looks for the newest finished run in {stage_dir(run_root, task, robot, stage)}/ "
            f"and a shipped policy of stage {stage} in {zoo_dir(run_root, task, robot)}/, and found neither{other}; "
            f"train one (python -m tailwarp task={task} robot={robot} stage={stage}) or pass checkpoint=PATH"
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


def ship_policy(run_dir: str | os.PathLike, dest: str | os.PathLike, checkpoint: str | None = None,
                note: str = "", commit: str | None = None) -> Path:
    """Write the small shipped form of a run folder into ``dest``: ``policy.pt`` (actor and critic with
    their normalisers and the checkpoint's ``infos``, no optimizer state: ~1.6 MB, a valid rsl_rl
    checkpoint), the run's ``config.yaml`` and its manifest with a ``zoo`` block saying where it came from.
    ``checkpoint``: a file name in ``run_dir`` (default: the run's own). Returns ``dest/policy.pt``."""
    import json
    import shutil

    run_dir, dest = Path(run_dir), Path(dest)
    ckpt_path = run_checkpoint(run_dir) if checkpoint is None else run_dir / checkpoint
    if not ckpt_path.is_file():
        raise ckpt_io.CheckpointError(f"{ckpt_path} is not a checkpoint file of {run_dir}")
    ckpt = load_policy_checkpoint(ckpt_path)
    manifest = read_manifest(run_dir)
    if not manifest:
        raise ckpt_io.CheckpointError(f"{run_dir} has no manifest.json: not a run folder")
    dest.mkdir(parents=True, exist_ok=True)
    infos = {k: v for k, v in (ckpt.get("infos") or {}).items() if k != "path"}
    policy = {"actor_state_dict": ckpt["actor_state_dict"], "critic_state_dict": ckpt["critic_state_dict"],
              "iter": ckpt.get("iter"), "infos": infos}
    ckpt_io.save_checkpoint(dest / "policy.pt", policy)
    shutil.copyfile(run_dir / "config.yaml", dest / "config.yaml")
    manifest.update(checkpoint="policy.pt", checkpoints=["policy.pt"])
    manifest["zoo"] = {"source_run": str(run_dir), "source_checkpoint": ckpt_path.name,
                       "iterations": ckpt.get("iter"), "commit": commit, "note": note}
    (dest / "manifest.json").write_text(json.dumps(manifest, indent=2) + "\n")
    return dest / "policy.pt"


def check_layout(ckpt: dict, layout: dict, source: str | os.PathLike) -> None:
    """Refuse a checkpoint whose observation/action layout differs from the env's."""
    saved = (ckpt.get("infos") or {}).get("observation_layout")
    if saved is None:
        return  # a plain rsl_rl checkpoint: strict state-dict loading still checks the shapes
    diff = ckpt_io.describe_layout_difference(to_plain(saved), to_plain(layout))
    if diff:
        raise TrainError(f"checkpoint {source} does not fit this env, the observation/action layouts differ: {diff}")


