"""``mode=eval``: run the task's protocol on one or several checkpoints and write the results.

Output folder (``out``): ``cfg.out`` if given, else ``<run>/eval/`` of the (first) checkpoint, or
``<run>/eval/compare/`` when several checkpoints are given. One checkpoint: ``metrics.json``, the
CSVs, the figure and ``results.md`` all go into ``out``. Several: each checkpoint's ``metrics.json``
and CSVs go into ``out/<label>/``; the figure (all checkpoints on it) and ``results.md`` (one row
each) into ``out``. Labels are the robot names, made unique with the run folder where needed.
"""

from __future__ import annotations

import copy
import re
import warnings
from pathlib import Path

import numpy as np
import torch
from omegaconf import OmegaConf, open_dict

from .figures import write_figure
from .policy import (arm_action_columns, arm_frozen_from, arm_held, build_actor, cfg_get, checkpoint_infos,
                     checkpoint_robot, load_checkpoint, policy_fn, resolve_checkpoints, to_plain)
from .protocols import PROTOCOLS, EvalSettings, eval_task_config, freeze_steps
from .records import EvalRecord
from .results import write_csvs, write_metrics_json, write_results_md

TASKS = ("turn", "aerial", "balance")


def _conf_dir() -> Path:
    try:
        from tailwarp.config import CONF_DIR

        return Path(CONF_DIR)
    except ImportError:  # pragma: no cover
        return Path(__file__).resolve().parents[2] / "conf"


def _resolve_device(device: str) -> str:
    try:
        from tailwarp.config import resolve_device

        return resolve_device(device)
    except ImportError:  # pragma: no cover
        return "cuda" if device == "auto" and torch.cuda.is_available() else ("cpu" if device == "auto" else device)


def _task_name(cfg) -> str:
    name = cfg_get(cfg, "task.name")
    if name not in TASKS:
        raise ValueError(f"task.name={name!r}: mode=eval runs the paper's protocols for turn, aerial or balance")
    return str(name)


def checkpoint_config(cfg, path: Path, ckpt: dict):
    """The config to build the env for one checkpoint: the user's config (task, device, seed), with
    the robot, sim and agent of the checkpoint's training run (``<run>/config.yaml``; without it the
    robot named in the checkpoint's infos, from ``conf/robot/<name>.yaml``), and for aerial the drop
    axis it was trained with (``task.start.axis``)."""
    cfg = copy.deepcopy(cfg)
    run_cfg_path = Path(path).parent / "config.yaml"
    task = _task_name(cfg)
    with open_dict(cfg):
        if run_cfg_path.is_file():
            run_cfg = OmegaConf.load(run_cfg_path)
            for key in ("robot", "sim"):  # untyped groups: replaced whole (no keys of the user's robot left)
                if run_cfg.get(key) is not None:
                    cfg[key] = run_cfg[key]
            axis = cfg_get(run_cfg, "task.start.axis")
            if cfg_get(run_cfg, "task.name") == task == "aerial" and axis is not None:
                cfg.task.start.axis = axis  # drop the robot about the axis it was trained for (roll or pitch)
            keys = ["agent"] + (["stage"] if cfg_get(run_cfg, "task.name") == task else [])
            for key in keys:  # typed by the schema: merged, so the schema checks the values
                if run_cfg.get(key) is not None:
                    cfg[key] = OmegaConf.merge(cfg[key], run_cfg[key]) if cfg.get(key) is not None else run_cfg[key]
        else:
            robot = checkpoint_robot(path, ckpt, None)
            if robot is not None and robot != robot_label(cfg):
                base = robot.removesuffix("-locked")
                yaml = _conf_dir() / "robot" / f"{base}.yaml"
                if not yaml.is_file():
                    raise FileNotFoundError(f"checkpoint {path} is for robot {robot!r}, but {yaml} does not exist")
                node = OmegaConf.load(yaml)
                if robot.endswith("-locked"):
                    node.arm_locked = True
                cfg["robot"] = node
    trained_task = checkpoint_infos(ckpt).get("task")
    if trained_task not in (None, task):
        warnings.warn(f"checkpoint {path} was trained on task {trained_task!r}; evaluating it on {task!r}")
    return cfg


def applied_pulse_s(duration_s, control_dt_s: float) -> float | None:
    """The pulse the impulse event applies: ``duration_s`` rounded to whole control steps, at least one
    (tailwarp/tasks/events.py); ``None`` without a duration."""
    if duration_s is None or not control_dt_s:
        return None
    return round(max(1, int(round(float(duration_s) / control_dt_s))) * control_dt_s, 9)


def fall_rules(terminations) -> dict[str, str]:
    """``{name: "fn(param=value, ...)"}`` of the rules that count as a failure (every non-null termination but
    the time-out), in the order given: what "fell" means in a protocol's numbers."""
    out = {}
    for name, spec in (terminations or {}).items():
        if spec is None or bool(spec.get("time_out", False)):
            continue
        params = spec.get("params") or {}
        out[str(name)] = f"{spec.get('fn', name)}(" + ", ".join(f"{k}={params[k]}" for k in params) + ")"
    return out


def task_fall_rules(task: str) -> dict[str, str]:
    """:func:`fall_rules` of ``conf/task/<task>.yaml`` as evaluated (its constraint rules off)."""
    own = OmegaConf.create({"task": OmegaConf.load(_conf_dir() / "task" / f"{task}.yaml")})
    return fall_rules(eval_task_config(own)[0].task.get("terminations"))


def robot_label(cfg) -> str:
    name = str(cfg_get(cfg, "robot.name", "?"))
    return name + "-locked" if bool(cfg_get(cfg, "robot.arm_locked", False)) else name


def _check_layout(path: Path, ckpt: dict, env) -> None:
    expected = checkpoint_infos(ckpt).get("observation_layout")
    if expected is None:
        return
    actual = to_plain(env.observation_layout())
    norm = lambda d: {k: [list(x) if isinstance(x, (list, tuple)) else x for x in v] for k, v in d.items()}  # noqa: E731
    if norm(expected) != norm(actual):
        try:
            from tailwarp.checkpoints import describe_layout_difference

            diff = describe_layout_difference(expected, actual)
        except ImportError:  # pragma: no cover
            diff = f"checkpoint {expected} vs env {actual}"
        raise ValueError(f"checkpoint {path} does not fit this env's observations/actions: {diff}")


def _labels(robots: list[str], paths: list[Path]) -> list[str]:
    """One label per checkpoint: its robot, or, where several share a robot, the robot and the shortest
    tail of the path (at least ``run/model_k``) that tells them apart (``widowx:runs_a/turn/widowx/
    stage2/RUN/model_2022`` against ``widowx:runs_b/...``); the same file given twice is numbered."""
    tails = [p.with_suffix("").parts for p in paths]
    labels = []
    for r, parts in zip(robots, tails):
        same = [t for rr, t in zip(robots, tails) if rr == r]
        if len(same) == 1:
            labels.append(r)
            continue
        distinct = list(dict.fromkeys(same))  # the same file twice cannot be told apart by its path
        k = 2
        while k < max(len(t) for t in distinct) and len({t[-k:] for t in distinct}) < len(distinct):
            k += 1
        labels.append(f"{r}:{'/'.join(parts[-k:])}")
    counts = {lab: labels.count(lab) for lab in labels}
    seen: dict[str, int] = {}
    for i, lab in enumerate(labels):
        if counts[lab] > 1:
            seen[lab] = seen.get(lab, 0) + 1
            labels[i] = f"{lab}#{seen[lab]}"
    return labels


def _safe(label: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", label)


def _out_dir(cfg, paths: list[Path]) -> Path:
    out = cfg_get(cfg, "out")
    if out is not None:
        try:
            from tailwarp.config import resolve_path

            return resolve_path(out)
        except ImportError:  # pragma: no cover
            return Path(out)
    base = paths[0].parent / "eval"
    return base / "compare" if len(paths) > 1 else base


def evaluate_checkpoint(cfg, path: Path, settings: EvalSettings, device: str, label: str | None = None) -> EvalRecord:
    """Build the env for one checkpoint, run the task's protocol, return its record."""
    from tailwarp.env import make_env

    task = _task_name(cfg)
    ckpt = load_checkpoint(path)
    ecfg = checkpoint_config(cfg, path, ckpt)
    ecfg, disabled = eval_task_config(ecfg)
    seed = int(cfg_get(cfg, "seed", 0))
    torch.manual_seed(seed)
    np.random.seed(seed)
    env = make_env(ecfg, num_envs=settings.num_scenarios(task), device=device, seed=seed)
    env.keep_final_state = True  # metrics read the state of a world before its auto-reset
    try:
        _check_layout(path, ckpt, env)
        actor, _ = build_actor(ckpt, ecfg, obs=env.get_observations().to("cpu"))
        actor = actor.to(env.device)
        attr, fn = PROTOCOLS[task]
        policy = policy_fn(actor, stochastic=settings.actions == "sample")
        if settings.hold_arm:
            policy = arm_held(policy, arm_action_columns(env))
        if settings.freeze_arm:
            policy = arm_frozen_from(policy, arm_action_columns(env), freeze_steps(env, task, settings))
        items, info = fn(env, policy, getattr(settings, attr))
    finally:
        env.close()
    robot = robot_label(ecfg)
    rec = EvalRecord(task=task, robot=str(cfg_get(ecfg, "robot.name")), checkpoint=str(Path(path).resolve()),
                     label=label or robot)
    setattr(rec, task, items)
    if task == "balance":
        rec.training_region_Ns = tuple(float(v) for v in cfg_get(ecfg, "task.events.impulse.magnitude_Ns", (50.0, 100.0)))
    rec.protocol = {"task": task, **settings.for_task(task), "actions": settings.actions,
                    "control_dt_s": float(cfg_get(ecfg, "sim.control_dt", 0.0)),
                    "seed": seed, "device": device, "terminations_disabled": disabled}
    for what_if in ("hold_arm", "freeze_arm"):  # recorded only when on, so the default records stay as they were
        if getattr(settings, what_if):
            rec.protocol[what_if] = True
    if task == "balance":  # the push's pulse length, recorded (like hold_arm) only when not the task's own
        pulse = applied_pulse_s(cfg_get(ecfg, "task.events.impulse.duration_s"), rec.protocol["control_dt_s"])
        own = applied_pulse_s(OmegaConf.load(_conf_dir() / "task" / "balance.yaml").events.impulse.duration_s,
                              rec.protocol["control_dt_s"])
        if pulse is not None and pulse != own:
            rec.protocol["impulse_pulse_s"] = pulse
    rules = fall_rules(cfg_get(ecfg, "task.terminations"))
    if rules != task_fall_rules(task):  # recorded (like the pulse) only when not the task's own rules
        rec.protocol["fall_rules"] = rules
    rec.outcome = info
    if info.get("diverged_worlds"):
        warnings.warn(f"{path}: the simulation of {info['diverged_worlds']} of {info['worlds']} worlds diverged; "
                      "they count as failures")
    return rec


def run_eval(cfg, settings: EvalSettings | dict | None = None) -> Path:
    """``mode=eval``. ``settings`` (or ``cfg.eval`` when the config has it) override the protocol
    defaults, e.g. ``{"balance": {"grid_step_Ns": 25}}``. Returns the output folder."""
    task = _task_name(cfg)
    if settings is None:
        settings = to_plain(cfg_get(cfg, "eval"))
    if not isinstance(settings, EvalSettings):
        settings = EvalSettings.from_mapping(settings)
    paths = resolve_checkpoints(cfg)
    device = _resolve_device(str(cfg_get(cfg, "device", "auto")))
    out = _out_dir(cfg, paths)

    records = []
    for path in paths:
        print(f"[eval] {task}: {path}")
        records.append(evaluate_checkpoint(cfg, path, settings, device))
    for rec, label in zip(records, _labels([r.label for r in records], paths)):
        rec.label = label

    for rec in records:
        sub = out if len(records) == 1 else out / _safe(rec.label)
        write_metrics_json(rec, sub)
        write_csvs(rec, sub)
    fig = write_figure(records, out)
    md = write_results_md(records, out)
    print(f"[eval] wrote {out} ({fig.name}, {md.name}, metrics.json per checkpoint)")
    return out
