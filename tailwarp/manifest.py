"""``manifest.json``: what a run folder holds, where it started from, and how far it got.

The manifest is rewritten atomically at the start of a run, after every checkpoint and at the end, so
it always describes the newest checkpoint on disk. ``finished`` becomes true only when the run reached
its ``max_iterations``; stage handoff and ``checkpoint=null`` (eval) look only at finished runs.
"""

from __future__ import annotations

import datetime
import json
import os
import platform
import socket
import subprocess
import sys
from importlib import metadata
from pathlib import Path
from typing import Any

from tailwarp.checkpoints import atomic_write_text

MANIFEST_NAME = "manifest.json"
MANIFEST_FORMAT = "tailwarp-run/1"
PACKAGES = (
    "tailwarp", "torch", "rsl-rl-lib", "mujoco", "mujoco-warp", "warp-lang", "hydra-core", "omegaconf",
    "numpy", "tensordict",
)
REPO_DIR = Path(__file__).resolve().parent.parent


def now_iso() -> str:
    return datetime.datetime.now().astimezone().isoformat(timespec="seconds")


def package_versions() -> dict[str, str | None]:
    out: dict[str, str | None] = {}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    out["python"] = platform.python_version()
    return out


def git_info(repo_dir: Path = REPO_DIR) -> dict[str, Any]:
    """The commit of the tailwarp checkout that ran, and whether tracked files had local changes."""
    def git(*args: str) -> str | None:
        try:
            r = subprocess.run(["git", *args], cwd=repo_dir, capture_output=True, text=True, timeout=20)
        except (OSError, subprocess.SubprocessError):
            return None
        return r.stdout.strip() if r.returncode == 0 else None

    commit = git("rev-parse", "HEAD")
    status = git("status", "--porcelain", "--untracked-files=no") if commit else None
    return {"commit": commit, "dirty": bool(status) if status is not None else None}


def host_info() -> dict[str, Any]:
    return {"hostname": socket.gethostname(), "platform": platform.platform(), "argv": list(sys.argv),
            "pid": os.getpid()}


def read_manifest(run_dir: str | os.PathLike) -> dict | None:
    """The manifest of a run folder, or None if it has none (or an unreadable one)."""
    path = Path(run_dir) / MANIFEST_NAME
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def write_manifest(run_dir: str | os.PathLike, manifest: dict) -> Path:
    path = Path(run_dir) / MANIFEST_NAME
    manifest = dict(manifest)
    manifest.setdefault("format", MANIFEST_FORMAT)
    manifest.setdefault("timing", {})["updated"] = now_iso()
    atomic_write_text(path, json.dumps(manifest, indent=2, sort_keys=False) + "\n")
    return path
