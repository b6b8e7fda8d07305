"""Shared fixtures: composing the real config in-process, and running the real CLI in a subprocess."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))  # tests/dummy_env.py, tests/envtools.py


def compose(*overrides: str, hydra_config: bool = True):
    """The composed config for ``overrides`` in CLI syntax (``stage=2`` accepted), as ``python -m
    tailwarp`` would build it. With ``hydra_config`` Hydra's runtime info (group choices) is set up
    and the ``hydra`` node removed, as inside ``@hydra.main``."""
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from hydra.core.hydra_config import HydraConfig
    from omegaconf import open_dict

    import tailwarp.config as tc

    with initialize_config_dir(config_dir=str(tc.CONF_DIR), version_base="1.3", job_name="tailwarp"):
        cfg = hydra_compose(config_name="config", overrides=tc.normalize_overrides(list(overrides)),
                            return_hydra_config=hydra_config)
    if hydra_config:
        HydraConfig.instance().set_config(cfg)
        with open_dict(cfg):
            del cfg["hydra"]
    return cfg


@pytest.fixture
def compose_cfg():
    return compose


def run_cli(*args: str, cwd: Path = REPO, timeout: float = 900, env: dict | None = None) -> subprocess.CompletedProcess:
    """``python -m tailwarp ARGS`` in a subprocess (output captured as text)."""
    full_env = dict(os.environ)
    full_env.setdefault("PYTHONUNBUFFERED", "1")
    full_env["PYTHONPATH"] = str(REPO) + os.pathsep + full_env.get("PYTHONPATH", "")
    full_env.update(env or {})
    return subprocess.run([sys.executable, "-m", "tailwarp", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout, env=full_env)


@pytest.fixture
def cli():
    return run_cli


@pytest.fixture(autouse=True)
def _forget_stop_signals():
    """A test that signals its own process (tests/test_runner.py) must not stop the next test's training."""
    yield
    from tailwarp import stop_signals

    stop_signals.reset()
