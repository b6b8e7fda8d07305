"""``python -m tailwarp [mode=...] [group=option ...] [key=value ...]``: compose, validate, dispatch.

The command line is Hydra's (``conf/config.yaml``); see README.md for examples. Before Hydra sees it,
the command line is normalised (``stage=2`` → ``stage='2'``, see
:func:`tailwarp.config.normalize_overrides`) and, for a single run, composed once so that a misspelt
key or a value of the wrong type ends with one line naming it and exit status 2, before anything is
imported or simulated. Every mode's module is imported only when that mode runs.
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import hydra
from omegaconf import DictConfig

from tailwarp.config import (
    CONF_DIR,
    ConfigError,
    normalize_overrides,
    resolve_device,
    resolve_path,
    to_plain,
    validate_config,
)

EXIT_USER_ERROR = 2
_MODE_MODULES = {
    "describe": "tailwarp.robots", "export": "tailwarp.robots", "bench": "tailwarp.bench",
    "eval": "tailwarp.eval", "play": "tailwarp.eval", "export_policy": "tailwarp.eval",
}


# --------------------------------------------------------------------------------------------------
# Errors of composition, as one line
# --------------------------------------------------------------------------------------------------
def _known_keys_near(key: str, overrides: list[str]) -> list[str]:
    """Keys that exist next to ``key`` (for "did you mean"), composing without the failing override."""
    from hydra import compose, initialize_config_dir

    rest = [o for o in overrides if not re.match(rf"^[+~]*{re.escape(key)}=", o)]
    parent, _, _ = key.rpartition(".")
    try:
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3", job_name="tailwarp"):
            cfg = compose(config_name="config", overrides=rest)
        node = cfg
        for part in [p for p in parent.split(".") if p]:
            node = node[part]
        return [str(k) for k in node.keys()]
    except Exception:  # noqa: BLE001
        return []


def concise_error(e: BaseException, overrides: list[str] | None = None) -> str:
    """Hydra's / OmegaConf's composition error as one line that names the key or option."""
    import difflib

    msg = str(e).strip()
    m = re.search(r"Could not override '([^']+)'", msg)
    if m:
        key = m.group(1)
        leaf = key.rpartition(".")[2]
        near = difflib.get_close_matches(leaf, _known_keys_near(key, overrides or []), n=1, cutoff=0.6)
        hint = f" (did you mean '{key.rpartition('.')[0] + '.' if '.' in key else ''}{near[0]}'?)" if near else ""
        return f"unknown config key '{key}'{hint}; to add a new key on purpose use +{key}=..."
    m = re.search(r"Could not find '([^']+)'", msg)
    if m:
        group, _, option = m.group(1).rpartition("/")
        opts = re.findall(r"^\t(\S+)$", msg.split("Available options", 1)[-1], flags=re.M) if "Available options" in msg else []
        near = difflib.get_close_matches(option, opts, n=1, cutoff=0.5)
        hint = f" (did you mean '{near[0]}'?)" if near else ""
        avail = f"; available: {', '.join(opts)}" if opts else ""
        return f"{group}={option}: no such option{hint}{avail}"
    cause = e.__cause__ or e.__context__
    full_key = getattr(cause, "full_key", None) or getattr(e, "full_key", None)
    if full_key and cause is not None:
        cause_msg = str(getattr(cause, "msg", None) or cause).strip().splitlines()[0]
        return f"{full_key}: {cause_msg}"
    lines = []
    for line in msg.splitlines():
        line = line.strip()
        if not line or line.startswith("Set the environment variable HYDRA_FULL_ERROR"):
            continue
        if line.startswith("Config search path") or line.startswith("full_key:") or line.startswith("object_type"):
            break
        lines.append(line)
    return " ".join(lines) or type(e).__name__


def preflight(overrides: list[str]) -> None:
    """Compose the config once with Hydra's compose API and validate it; :class:`ConfigError` (one
    line) on any problem. Skipped for multirun (each job is validated when it starts)."""
    from hydra import compose, initialize_config_dir
    from hydra.core.hydra_config import HydraConfig
    from omegaconf import open_dict

    try:
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3", job_name="tailwarp"):
            cfg = compose(config_name="config", overrides=overrides, return_hydra_config=True)
    except Exception as e:  # noqa: BLE001 - every composition error is a user error here
        raise ConfigError(concise_error(e, overrides)) from None
    HydraConfig.instance().set_config(cfg)  # group choices, as inside @hydra.main
    with open_dict(cfg):
        del cfg["hydra"]
    validate_config(cfg)


# --------------------------------------------------------------------------------------------------
# Dispatch
# --------------------------------------------------------------------------------------------------
def _is_multirun() -> bool:
    try:
        from hydra.core.hydra_config import HydraConfig
        from hydra.types import RunMode

        return HydraConfig.initialized() and HydraConfig.get().mode == RunMode.MULTIRUN
    except Exception:  # noqa: BLE001
        return False


def _prepared(cfg: DictConfig) -> DictConfig:
    """A copy with the device resolved, paths absolute and every RNG seeded (modes other than train)."""
    import copy

    from tailwarp.runner import seed_everything

    cfg = copy.deepcopy(cfg)
    cfg.device = resolve_device(cfg.device)
    cfg.run_root = str(resolve_path(cfg.run_root))
    for key in ("out", "init_from"):
        if cfg.get(key) not in (None, "none", "previous_stage"):
            cfg[key] = str(resolve_path(cfg[key]))
    ckpt = cfg.get("checkpoint")
    if isinstance(ckpt, str):
        cfg.checkpoint = str(resolve_path(ckpt))
    elif ckpt is not None:
        cfg.checkpoint = [str(resolve_path(c)) for c in ckpt]
    seed_everything(int(cfg.seed))
    return cfg


def dispatch(cfg: DictConfig, env_factory=None):
    """Run ``cfg.mode``. Returns what the mode returns (train: the run folder)."""
    mode = cfg.mode
    try:
        if mode == "train":
            from tailwarp.runner import train

            return train(cfg, env_factory=env_factory)
        if mode == "describe":
            from tailwarp.robots import describe_robot

            info = describe_robot(cfg.robot, cfg.sim)
            print(info if isinstance(info, str) else json.dumps(to_plain(info), indent=2))
            return info
        if mode == "export":
            from tailwarp.robots import export_robot

            if cfg.get("out") is None:
                raise ConfigError("out: mode=export writes the assembled MJCF to out=PATH (e.g. out=widowx.xml)")
            out = resolve_path(cfg.out)
            result = export_robot(cfg.robot, cfg.sim, out)
            print(f"wrote {result or out}")
            return result or out
        if mode == "bench":
            from tailwarp.bench import run_bench

            return run_bench(_prepared(cfg))
        if mode == "eval":
            from tailwarp.eval import run_eval

            return run_eval(_prepared(cfg))
        if mode == "play":
            from tailwarp.eval import run_play

            return run_play(_prepared(cfg))
        if mode == "export_policy":
            from tailwarp.eval import export_policy

            return export_policy(_prepared(cfg))
    except ModuleNotFoundError as e:
        wanted = _MODE_MODULES.get(mode, "tailwarp.env")
        if e.name and (e.name == wanted or wanted.startswith(e.name + ".") or e.name.startswith(wanted)):
            raise ConfigError(f"mode={mode}: this checkout has no {e.name} yet") from None
        raise
    except ImportError as e:
        if getattr(e, "name", None) and str(e.name).startswith("tailwarp"):
            raise ConfigError(f"mode={mode}: {e}") from None
        raise
    raise ConfigError(f"mode: '{mode}' is not implemented")


def run(cfg: DictConfig, env_factory=None):
    """The Hydra task: validate, then dispatch. A user error ends a single run with one line on
    stderr and exit status 2; in a multirun it fails that job only (Hydra goes on with the others)."""
    from tailwarp.runner import USER_ERRORS

    try:
        validate_config(cfg)
        return dispatch(cfg, env_factory=env_factory)
    except USER_ERRORS as e:
        if _is_multirun():
            raise
        print(f"error: {e}", file=sys.stderr, flush=True)
        sys.exit(EXIT_USER_ERROR)


@hydra.main(version_base="1.3", config_path="../conf", config_name="config")
def _hydra_main(cfg: DictConfig):
    return run(cfg)


def main(argv: list[str] | None = None) -> None:
    args = normalize_overrides(list(sys.argv[1:] if argv is None else argv))
    if not any(a.startswith("-") for a in args):  # a single run (no -m, --cfg, --help, ...)
        try:
            preflight(args)
        except ConfigError as e:
            print(f"error: {e}", file=sys.stderr, flush=True)
            sys.exit(EXIT_USER_ERROR)
    sys.argv = [sys.argv[0] if sys.argv else str(Path(__file__))] + args
    _hydra_main()


if __name__ == "__main__":
    main()
