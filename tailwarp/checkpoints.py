"""Safe checkpoint files: atomic writes, ``weights_only`` reads, and the run folder's checkpoint set.

A checkpoint is rsl_rl 5.5's dict (``actor_state_dict``, ``critic_state_dict``, ``optimizer_state_dict``,
``iter``, ``infos``) with two tailwarp conventions:

* ``iter`` is the number of PPO iterations *completed* (``model_<iter>.pt``), so loading it and learning
  on never repeats an iteration (rsl_rl's own checkpoints store the index of the last one, which its
  ``load`` + ``learn`` then runs a second time);
* ``infos`` holds only plain values (see :func:`tailwarp.config.to_plain`): ``format``,
  ``iterations_done``, ``task``, ``robot``, ``stage``, ``seed``, ``observation_layout``,
  ``curriculum_state``.

Files are written to a temporary file in the same folder, fsynced and renamed over the target, so a
crash leaves either the old file or the new one, never half of one. They are read with
``torch.load(weights_only=True)``: a file that needs any Python object beyond tensors and plain
containers is refused (and nothing in it is run).
"""

from __future__ import annotations

import os
import pickle
import re
import tempfile
import zipfile
from pathlib import Path
from typing import Any

import torch

CHECKPOINT_FORMAT = "tailwarp-checkpoint/1"
CHECKPOINT_RE = re.compile(r"^model_(\d+)\.pt$")
REQUIRED_KEYS = ("actor_state_dict", "critic_state_dict", "iter")


class CheckpointError(RuntimeError):
    """A checkpoint that cannot be used; the message says which file and why."""


# --------------------------------------------------------------------------------------------------
# Writing
# --------------------------------------------------------------------------------------------------
def _fsync_dir(path: Path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def atomic_write_bytes(path: str | os.PathLike, writer) -> None:
    """Create ``path`` atomically: ``writer(fileobj)`` fills a temporary file in the same folder, which
    is flushed, fsynced and renamed over ``path`` (``os.replace``); on any error the target is untouched."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            writer(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    _fsync_dir(path.parent)


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    atomic_write_bytes(path, lambda f: f.write(text.encode("utf-8")))


def save_checkpoint(path: str | os.PathLike, checkpoint: dict) -> Path:
    """Write a checkpoint dict atomically; returns the path."""
    path = Path(path)
    atomic_write_bytes(path, lambda f: torch.save(checkpoint, f))
    return path


# --------------------------------------------------------------------------------------------------
# Reading
# --------------------------------------------------------------------------------------------------
def load_checkpoint(path: str | os.PathLike, map_location: str | torch.device | None = "cpu") -> dict:
    """Read a checkpoint with ``torch.load(weights_only=True)``.

    Raises :class:`CheckpointError` with a one-line reason when the file is missing, empty, truncated or
    corrupt, needs pickled Python objects (refused; nothing in it runs), or lacks rsl_rl's keys.
    """
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"no checkpoint file at {path}")
    size = path.stat().st_size
    if size == 0:
        raise CheckpointError(f"checkpoint {path} is empty (0 bytes): the file was truncated")
    if not zipfile.is_zipfile(path):
        raise CheckpointError(
            f"checkpoint {path} is truncated or corrupt: not a complete PyTorch (zip) checkpoint ({size} bytes)"
        )
    try:
        data = torch.load(path, map_location=map_location, weights_only=True)
    except pickle.UnpicklingError as e:
        m = re.search(r"GLOBAL ([\w.]+)", str(e))
        if m:
            raise CheckpointError(
                f"checkpoint {path} was refused: it needs the Python object '{m.group(1)}' to load, and tailwarp "
                "reads checkpoints with torch.load(weights_only=True) so that a file can carry only tensors and "
                "plain values (nothing in it was run)"
            ) from None
        raise CheckpointError(f"checkpoint {path} is truncated or corrupt (unreadable pickle data)") from None
    except (RuntimeError, EOFError, OSError, ValueError, zipfile.BadZipFile, KeyError) as e:
        first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise CheckpointError(f"checkpoint {path} is truncated or corrupt ({first[:160]})") from None
    if not isinstance(data, dict):
        raise CheckpointError(f"checkpoint {path} holds a {type(data).__name__}, not rsl_rl's checkpoint dict")
    missing = [k for k in REQUIRED_KEYS if k not in data]
    if missing:
        raise CheckpointError(f"checkpoint {path} is not an rsl_rl 5.5 checkpoint: missing {', '.join(missing)}")
    if data.get("infos") is None:
        data["infos"] = {}
    return data


def checkpoint_iterations(ckpt: dict) -> int:
    """Iterations completed when ``ckpt`` was written (tailwarp's ``infos.iterations_done``; for a plain
    rsl_rl checkpoint, whose ``iter`` is the last iteration's index, ``iter + 1``)."""
    infos = ckpt.get("infos") or {}
    if infos.get("format") == CHECKPOINT_FORMAT and "iterations_done" in infos:
        return int(infos["iterations_done"])
    return int(ckpt["iter"]) + 1


# --------------------------------------------------------------------------------------------------
# The checkpoints of a run folder
# --------------------------------------------------------------------------------------------------
def checkpoint_name(iterations_done: int) -> str:
    return f"model_{iterations_done}.pt"


def list_checkpoints(run_dir: str | os.PathLike) -> list[tuple[int, Path]]:
    """``(iterations, path)`` of every ``model_<k>.pt`` in a run folder, oldest first."""
    run_dir = Path(run_dir)
    out = []
    if run_dir.is_dir():
        for p in run_dir.iterdir():
            m = CHECKPOINT_RE.match(p.name)
            if m and p.is_file():
                out.append((int(m.group(1)), p))
    return sorted(out)


def latest_checkpoint(run_dir: str | os.PathLike) -> Path:
    """The newest ``model_<k>.pt`` of a run folder (largest k); :class:`CheckpointError` if none."""
    ckpts = list_checkpoints(run_dir)
    if not ckpts:
        raise CheckpointError(f"run folder {run_dir} has no checkpoint (model_<k>.pt)")
    return ckpts[-1][1]


def prune_superseded(run_dir: str | os.PathLike, save_interval: int, keep: Path) -> list[Path]:
    """Remove checkpoints older than ``keep`` that are off the ``save_interval`` grid.

    A run folder keeps ``model_0`` (the starting policy), every ``save_interval``-th checkpoint and the
    newest. The newest of a run that ended off the grid is superseded once the run is resumed and
    writes a newer one, so a run trained 3 + 2 iterations holds the same files as one trained 5.
    """
    keep_k = int(CHECKPOINT_RE.match(Path(keep).name).group(1))
    removed = []
    for k, p in list_checkpoints(run_dir):
        if k < keep_k and k % save_interval != 0:
            p.unlink(missing_ok=True)
            removed.append(p)
    return removed


def narrow_actions(ckpt: dict, actions: list[str]) -> tuple[dict, list[str]]:
    """``ckpt`` with its actor cut down to ``actions``, a strict subset of the checkpoint's own actions:
    the rows of the actor's output layer (its last ``mlp.<i>``) and of its ``distribution.*`` noise
    parameters that belong to the other actions are dropped, and ``infos.observation_layout.actions``
    becomes ``actions``. The observations, the critic and the normalisers are kept as they are.

    What it is for: starting a locked-arm run (``robot.arm_locked: true``: the arm's joints observed,
    not actuated) from its arm robot's policy, whose legs then act as they did. Returns ``(ckpt,
    dropped action names)``; ``(ckpt, [])`` unchanged when the checkpoint has no layout, has the same
    actions, or lacks one of ``actions`` (the layout check then says what differs)."""
    infos = ckpt.get("infos") or {}
    layout = infos.get("observation_layout") or {}
    saved = [str(a) for a in (layout.get("actions") or [])]
    actions = [str(a) for a in actions]
    if not saved or saved == actions or not set(actions) < set(saved):
        return ckpt, []
    keep = torch.tensor([saved.index(a) for a in actions])
    actor = dict(ckpt["actor_state_dict"])
    layers = [int(m.group(1)) for k in actor if (m := re.fullmatch(r"mlp\.(\d+)\.weight", k))]
    if not layers:
        raise CheckpointError("cannot narrow the actor to fewer actions: no mlp.<i>.weight in actor_state_dict")
    last = f"mlp.{max(layers)}."
    for key, value in actor.items():
        if key.startswith(last) or key.startswith("distribution."):
            if value.shape[0] != len(saved):
                raise CheckpointError(
                    f"cannot narrow the actor to fewer actions: {key} has {value.shape[0]} rows, the checkpoint "
                    f"{len(saved)} actions (a state-dependent noise head?)")
            actor[key] = value.index_select(0, keep).clone()
    dropped = [a for a in saved if a not in actions]
    new_layout = {**layout, "actions": actions}
    return {**ckpt, "actor_state_dict": actor, "infos": {**infos, "observation_layout": new_layout}}, dropped


def describe_layout_difference(expected: dict, actual: dict) -> str:
    """What differs between two observation/action layouts (``{"policy": [[name, dim], ...], ...,
    "actions": [joint, ...]}``), as one line; empty when they agree."""
    diffs = []
    for key in sorted(set(expected) | set(actual)):
        a, b = expected.get(key), actual.get(key)
        if a == b:
            continue
        if a is None or b is None:
            diffs.append(f"{key}: {'missing in the checkpoint' if a is None else 'missing in this env'}")
            continue
        norm = lambda xs: [tuple(x) if isinstance(x, (list, tuple)) else x for x in xs]  # noqa: E731
        a, b = norm(a), norm(b)
        only_a = [x for x in a if x not in b]
        only_b = [x for x in b if x not in a]
        parts = []
        if only_a:
            parts.append("checkpoint only " + ", ".join(_fmt_entry(x) for x in only_a))
        if only_b:
            parts.append("env only " + ", ".join(_fmt_entry(x) for x in only_b))
        if not parts:
            parts.append("same entries in a different order")
        diffs.append(f"{key}: " + "; ".join(parts))
    return " | ".join(diffs)


def _fmt_entry(x: Any) -> str:
    if isinstance(x, tuple) and len(x) == 2:
        return f"{x[0]}[{x[1]}]"
    return str(x)
