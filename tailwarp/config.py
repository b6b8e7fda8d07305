"""The configuration schema, its validation, and the small helpers every mode shares.

``conf/config.yaml`` starts its defaults list with ``tailwarp_schema`` (the :class:`TailwarpConfig`
dataclass registered below), so Hydra type-checks every override of a schema field while it composes.
:func:`validate_config` then checks what a type cannot say (unknown keys added with ``+key=...``,
allowed values, which stages a task has, rsl_rl's constructor arguments) and raises
:class:`ConfigError`, whose message is one line naming the key.

The groups owned by other modules (``robot``, ``task``, ``curriculum``, ``sim``) are typed ``Any`` here:
their own modules validate their contents. ``agent`` (rsl_rl's ``train_cfg``) and ``stage`` are typed.
"""

import difflib
import inspect
import os
import re
from dataclasses import dataclass, field, fields, is_dataclass
from pathlib import Path
from typing import Any, Dict, List, Optional

from hydra.core.config_store import ConfigStore
from omegaconf import DictConfig, ListConfig, OmegaConf

SCHEMA_NAME = "tailwarp_schema"
CONF_DIR = Path(__file__).resolve().parent.parent / "conf"

MODES = ("train", "eval", "play", "bench", "describe", "export", "export_policy")
GROUPS = ("robot", "task", "stage", "curriculum", "agent", "sim")
# The group whose option names are numbers: Hydra needs them as strings (see normalize_overrides).
STAGE_GROUP = "stage"

_DEVICE_RE = re.compile(r"^(auto|cpu|cuda(:\d+)?)$")


class ConfigError(ValueError):
    """A configuration problem the user can fix; its message is one line naming the key."""


# --------------------------------------------------------------------------------------------------
# Schema
# --------------------------------------------------------------------------------------------------
@dataclass
class PPOConfig:
    """``agent.algorithm``: the keyword arguments of ``rsl_rl.algorithms.PPO`` (plus ``class_name``)."""

    class_name: str = "PPO"
    num_learning_epochs: int = 5
    num_mini_batches: int = 4
    clip_param: float = 0.2
    gamma: float = 0.99
    lam: float = 0.95
    value_loss_coef: float = 1.0
    entropy_coef: float = 0.01
    learning_rate: float = 1.0e-3
    max_grad_norm: float = 1.0
    optimizer: str = "adam"
    use_clipped_value_loss: bool = True
    schedule: str = "adaptive"
    desired_kl: float = 0.01
    normalize_advantage_per_mini_batch: bool = False
    use_mixed_precision: bool = False
    rnd_cfg: Optional[Dict[str, Any]] = None
    symmetry_cfg: Optional[Dict[str, Any]] = None
    grad_reduce_bucket_mb: float = 25.0
    share_cnn_encoders: bool = False


@dataclass
class ModelConfig:
    """``agent.actor`` / ``agent.critic``: the keyword arguments of ``rsl_rl.models.MLPModel``."""

    class_name: str = "MLPModel"
    hidden_dims: List[int] = field(default_factory=lambda: [512, 256, 128])
    activation: str = "elu"
    obs_normalization: bool = True
    # The actor's action distribution (e.g. GaussianDistribution); the critic has none.
    distribution_cfg: Optional[Dict[str, Any]] = None


@dataclass
class AgentConfig:
    """``agent``: rsl_rl 5.5's ``train_cfg`` for ``OnPolicyRunner``, key for key."""

    num_steps_per_env: int = 24
    save_interval: int = 50
    obs_groups: Dict[str, List[str]] = field(
        default_factory=lambda: {"actor": ["policy"], "critic": ["critic"]}
    )
    algorithm: PPOConfig = field(default_factory=PPOConfig)
    actor: ModelConfig = field(default_factory=ModelConfig)
    critic: ModelConfig = field(default_factory=ModelConfig)
    logger: Any = "tensorboard"
    run_name: Optional[str] = None
    check_for_nan: bool = True
    torch_compile_mode: Optional[str] = None


INIT_CURRICULUM_CHOICES = ("fresh", "checkpoint")


@dataclass
class StageConfig:
    """``stage``: which stage of a task this run is and where its starting policy comes from."""

    index: int = 1  # read by tailwarp.env to pick the task's per-stage settings (task.stages.<index>)
    # Where the starting policy comes from when the top-level ``init_from`` is null:
    # null = a fresh policy; "previous_stage" = the newest finished run of stage index-1
    # of the same task and robot (actor + critic with normalizers; optimizer and iteration fresh).
    init_from: Optional[str] = None


@dataclass
class BenchConfig:
    """``bench``: how long mode=bench measures (tailwarp/bench.py)."""

    steps: int = 200  # timed env steps (and physics graph launches)
    train_iterations: int = 5  # timed PPO iterations (collection + update); 0 skips the training figure
    train_logger: str = "none"  # none | tailwarp | rsl_rl: which logger runs during the timed iterations
    profile_iterations: int = 0  # K > 0: K more iterations profiled (tailwarp/bench_profile.py)


@dataclass
class TailwarpConfig:
    """The top level of the composed config."""

    mode: str = "train"
    device: str = "auto"
    num_envs: int = 4096
    max_iterations: Optional[int] = None
    time_budget_s: Optional[float] = None
    time_deadline_unix: Optional[float] = None  # train: a Unix time at which a run pauses as at time_budget_s
    env_compile: bool = False  # torch.compile the env's torch side (tailwarp.env.TailwarpEnv.compile_torch_side)
    arm_std_max: Optional[float] = None  # train: cap of the arm actions' sampled std (tailwarp.ppo_runner.cap_action_std)
    spread_episode_starts: bool = False  # train: random episode clocks before the first iteration (TailwarpEnv.spread_episode_starts)
    seed: int = 0
    run_root: str = "runs"
    init_from: Optional[str] = None
    init_curriculum: str = "fresh"  # fresh | checkpoint: with init_from, where the curriculum starts (runner.train)
    resume: Any = False
    checkpoint: Any = None  # a path, or a list of paths (eval compares several checkpoints)
    out: Optional[str] = None
    # Settings of mode=eval/play (tailwarp.eval's EvalSettings), e.g. +eval.grid_step_Ns=25.
    eval: Dict[str, Any] = field(default_factory=dict)
    bench: BenchConfig = field(default_factory=BenchConfig)
    robot: Any = None
    task: Any = None
    stage: StageConfig = field(default_factory=StageConfig)
    curriculum: Any = None
    agent: AgentConfig = field(default_factory=AgentConfig)
    sim: Any = None


def register_schema() -> None:
    """Register :class:`TailwarpConfig` in Hydra's ConfigStore (idempotent)."""
    ConfigStore.instance().store(name=SCHEMA_NAME, node=TailwarpConfig)


register_schema()


# --------------------------------------------------------------------------------------------------
# Command-line overrides
# --------------------------------------------------------------------------------------------------
_STAGE_OVERRIDE_RE = re.compile(r"^(?P<prefix>~|\+\+|\+)?stage=(?P<value>.*)$")
_INT_LIST_RE = re.compile(r"^\s*\d+\s*(,\s*\d+\s*)*$")


def normalize_overrides(overrides: list[str]) -> list[str]:
    """Make the command line a researcher types into one Hydra accepts.

    Hydra rejects a config-group choice that parses as a number (``stage=2`` gives "Config group override
    must be a string or a list. Got int"), so ``stage=2`` becomes ``stage='2'`` and the sweep ``stage=1,2``
    becomes ``stage='1','2'``. Everything else passes through unchanged. The same function serves the
    command line (``python -m tailwarp``) and Hydra's compose API (tests).
    """
    out = []
    for arg in overrides:
        m = _STAGE_OVERRIDE_RE.match(arg)
        if m and _INT_LIST_RE.match(m.group("value")):
            values = ",".join(f"'{v.strip()}'" for v in m.group("value").split(","))
            arg = f"{m.group('prefix') or ''}stage={values}"
        out.append(arg)
    return out


# --------------------------------------------------------------------------------------------------
# Validation
# --------------------------------------------------------------------------------------------------
def _suggest(word: str, options) -> str:
    close = difflib.get_close_matches(str(word), [str(o) for o in options], n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""


def _check_known_keys(node: DictConfig, schema: type, path: str) -> None:
    """Reject keys a dataclass schema does not declare (Hydra lets ``+key=value`` add them)."""
    names = [f.name for f in fields(schema)]
    for key in node.keys():
        if key not in names:
            where = f"{path}.{key}" if path else str(key)
            raise ConfigError(f"unknown config key '{where}'{_suggest(key, names)}")
    for f in fields(schema):
        sub = node.get(f.name) if f.name in node else None
        sub_type = f.type if isinstance(f.type, type) else None
        if isinstance(sub, DictConfig) and sub_type is not None and is_dataclass(sub_type):
            _check_known_keys(sub, sub_type, f"{path}.{f.name}" if path else f.name)


# Keys rsl_rl reads from a class's config before calling the constructor (PPO.construct_algorithm pops it).
_PRE_CONSTRUCTOR_KEYS = {"share_cnn_encoders"}


def _check_class_kwargs(node: Any, path: str) -> None:
    """Check ``node``'s keys against the constructor of ``node.class_name`` (rsl_rl's ``resolve_callable``)."""
    if not isinstance(node, (DictConfig, dict)) or "class_name" not in node:
        return
    from rsl_rl.utils import resolve_callable

    try:
        cls = resolve_callable(node["class_name"])
    except Exception as e:  # noqa: BLE001 - any failure here means the name is wrong
        raise ConfigError(f"{path}.class_name: cannot resolve '{node['class_name']}' ({e})") from None
    try:
        params = inspect.signature(cls.__init__ if inspect.isclass(cls) else cls).parameters
    except (TypeError, ValueError):
        return
    if any(p.kind == inspect.Parameter.VAR_KEYWORD for p in params.values()):
        return
    allowed = [n for n in params if n != "self"]
    for key in node.keys():
        if key == "class_name" or key in _PRE_CONSTRUCTOR_KEYS:
            continue
        if key not in allowed:
            raise ConfigError(
                f"{path}.{key}: not a parameter of {getattr(cls, '__name__', cls)}{_suggest(key, allowed)}"
            )


def available_stages(task_name: str, conf_dir: Path = CONF_DIR) -> list[int]:
    """The stages a task has: one ``conf/curriculum/<task>_stage<k>.yaml`` per stage (the defaults list
    picks ``curriculum: ${task}_stage${stage}``)."""
    stages = []
    for p in (conf_dir / "curriculum").glob(f"{task_name}_stage*.yaml"):
        m = re.fullmatch(rf"{re.escape(task_name)}_stage(\d+)", p.stem)
        if m:
            stages.append(int(m.group(1)))
    return sorted(stages)


def group_choice(cfg: DictConfig, group: str) -> str | None:
    """The option chosen for a config group: ``cfg.<group>.name`` if the option declares one, else
    Hydra's record of the choice (``HydraConfig.runtime.choices``), else None."""
    node = cfg.get(group) if group in cfg else None
    if isinstance(node, DictConfig) and node.get("name") is not None:
        return str(node.get("name"))
    try:
        from hydra.core.hydra_config import HydraConfig

        if HydraConfig.initialized():
            choice = HydraConfig.get().runtime.choices.get(group)
            if choice is not None:
                return str(choice)
    except Exception:  # noqa: BLE001
        pass
    return None


def task_name(cfg: DictConfig) -> str:
    name = group_choice(cfg, "task")
    if name is None:
        raise ConfigError("task: no task selected (use task=turn|aerial|balance)")
    return name


def robot_label(cfg: DictConfig) -> str:
    """The robot part of a run folder's path: the robot's name, ``-locked`` appended for the locked-arm
    variant (``robot.arm_locked: true``), which is trained and compared as a robot of its own."""
    name = group_choice(cfg, "robot")
    if name is None:
        raise ConfigError("robot: no robot selected (use robot=none|widowx|viperx)")
    node = cfg.get("robot")
    if isinstance(node, DictConfig) and bool(node.get("arm_locked", False)):
        name += "-locked"
    return name


def stage_index(cfg: DictConfig) -> int:
    return int(cfg.stage.index)


def validate_config(cfg: DictConfig) -> None:
    """Check the composed config before anything is built; raise :class:`ConfigError` (one line)."""
    _check_known_keys(cfg, TailwarpConfig, "")

    mode = cfg.mode
    if mode not in MODES:
        raise ConfigError(f"mode: '{mode}' is not one of {', '.join(MODES)}{_suggest(mode, MODES)}")
    if not isinstance(cfg.device, str) or not _DEVICE_RE.match(cfg.device):
        raise ConfigError(f"device: '{cfg.device}' is not auto, cpu, cuda or cuda:N")
    if cfg.num_envs < 1:
        raise ConfigError(f"num_envs: must be at least 1, got {cfg.num_envs}")
    if cfg.max_iterations is not None and cfg.max_iterations < 1:
        raise ConfigError(f"max_iterations: must be at least 1 (or null for the task default), got {cfg.max_iterations}")
    if cfg.seed < 0:
        raise ConfigError(f"seed: must be non-negative, got {cfg.seed}")
    resume = cfg.resume
    if not (isinstance(resume, bool) or (isinstance(resume, str) and resume.strip())) and resume is not None:
        raise ConfigError(f"resume: must be true, false or a run folder / checkpoint path, got {resume!r}")
    if resume not in (False, None) and cfg.init_from is not None:
        raise ConfigError("init_from: cannot be combined with resume (resume continues a run with its own weights)")
    cap = cfg.get("arm_std_max")
    if cap is not None and not (isinstance(cap, (int, float)) and not isinstance(cap, bool) and cap > 0):
        raise ConfigError(f"arm_std_max: must be a positive number or null, got {cap!r}")
    init_curriculum = cfg.get("init_curriculum", "fresh")
    if init_curriculum not in INIT_CURRICULUM_CHOICES:
        raise ConfigError(f"init_curriculum: must be one of {', '.join(INIT_CURRICULUM_CHOICES)}, got {init_curriculum!r}")
    for key in ("init_from", "out", "run_root"):
        value = cfg.get(key)
        if value is not None and not isinstance(value, str):
            raise ConfigError(f"{key}: must be a path, got {value!r}")
    ckpt = cfg.get("checkpoint")
    if ckpt is not None and not isinstance(ckpt, str) and not (
        isinstance(ckpt, ListConfig) and len(ckpt) > 0 and all(isinstance(c, str) for c in ckpt)
    ):
        raise ConfigError(f"checkpoint: must be a path or a list of paths, got {ckpt!r}")

    # Every group must have been selected (a group set to null or missing fails here, not mid-run).
    for group in ("robot", "task", "sim"):
        if cfg.get(group) is None:
            raise ConfigError(f"{group}: no {group} config selected")
    task = task_name(cfg)
    stage = stage_index(cfg)
    declared = cfg.task.get("stages") if isinstance(cfg.task, DictConfig) else None
    stages = [int(s) for s in declared] if declared is not None else available_stages(task)
    if stages and stage not in stages:
        only = ", ".join(str(s) for s in stages)
        raise ConfigError(
            f"stage: task '{task}' has no stage {stage} (its stages: {only}); "
            f"drop stage={stage} or pick task=turn"
        )
    if cfg.get("curriculum") is None:
        raise ConfigError(
            f"curriculum: no conf/curriculum/{task}_stage{stage}.yaml for task '{task}' stage {stage}; "
            "pick one with curriculum=NAME"
        )
    if cfg.stage.init_from not in (None, "previous_stage"):
        raise ConfigError(f"stage.init_from: must be null or previous_stage, got {cfg.stage.init_from!r}")
    if cfg.stage.init_from == "previous_stage" and stage < 2:
        raise ConfigError("stage.init_from: previous_stage needs stage.index >= 2")

    agent = cfg.agent
    if agent.num_steps_per_env < 1:
        raise ConfigError(f"agent.num_steps_per_env: must be at least 1, got {agent.num_steps_per_env}")
    if agent.save_interval < 1:
        raise ConfigError(f"agent.save_interval: must be at least 1, got {agent.save_interval}")
    for set_name in ("actor", "critic"):
        if set_name not in agent.obs_groups or not agent.obs_groups[set_name]:
            raise ConfigError(f"agent.obs_groups.{set_name}: must list at least one observation group")
    _check_class_kwargs(agent.algorithm, "agent.algorithm")
    _check_class_kwargs(agent.actor, "agent.actor")
    _check_class_kwargs(agent.critic, "agent.critic")
    if agent.actor.distribution_cfg is None:
        raise ConfigError("agent.actor.distribution_cfg: the actor needs an action distribution (GaussianDistribution)")
    _check_class_kwargs(agent.actor.distribution_cfg, "agent.actor.distribution_cfg")


# --------------------------------------------------------------------------------------------------
# Resolution shared by every mode
# --------------------------------------------------------------------------------------------------
def original_cwd() -> Path:
    """The directory ``python -m tailwarp`` was started in (Hydra 1.3 does not chdir; this also holds
    when a config sets ``hydra.job.chdir=true``)."""
    try:
        from hydra.core.hydra_config import HydraConfig
        from hydra.utils import get_original_cwd

        if HydraConfig.initialized():
            return Path(get_original_cwd())
    except Exception:  # noqa: BLE001
        pass
    return Path(os.getcwd())


def resolve_path(value: str | os.PathLike | None) -> Path | None:
    """A user path: ``~`` expanded, relative paths taken from the original working directory."""
    if value is None:
        return None
    p = Path(os.path.expanduser(str(value)))
    return p if p.is_absolute() else (original_cwd() / p).resolve()


@dataclass
class DistInfo:
    """torch.distributed placement from the variables ``torchrun`` sets."""

    rank: int = 0
    local_rank: int = 0
    world_size: int = 1

    @property
    def is_distributed(self) -> bool:
        return self.world_size > 1

    @property
    def is_main(self) -> bool:
        return self.rank == 0

    @classmethod
    def from_env(cls) -> "DistInfo":
        return cls(
            rank=int(os.environ.get("RANK", "0")),
            local_rank=int(os.environ.get("LOCAL_RANK", "0")),
            world_size=int(os.environ.get("WORLD_SIZE", "1")),
        )


def resolve_device(device: str, dist: DistInfo | None = None) -> str:
    """``auto`` → ``cuda`` when a GPU is visible, else ``cpu``; under torchrun every rank gets
    ``cuda:LOCAL_RANK`` (what rsl_rl's multi-GPU code requires)."""
    import torch

    dist = dist or DistInfo.from_env()
    if dist.is_distributed:
        if device not in ("auto", "cuda") and device != f"cuda:{dist.local_rank}":
            raise ConfigError(
                f"device: under torchrun each rank uses cuda:LOCAL_RANK; leave device=auto (got {device})"
            )
        if not torch.cuda.is_available():
            raise ConfigError("device: torchrun training needs CUDA GPUs, none is visible")
        return f"cuda:{dist.local_rank}"
    if device == "auto":
        return "cuda" if torch.cuda.is_available() else "cpu"
    if device.startswith("cuda") and not torch.cuda.is_available():
        raise ConfigError(f"device: '{device}' asked for, but no CUDA GPU is visible (use device=cpu or auto)")
    return device


def to_plain(value: Any) -> Any:
    """Plain Python values only (dict/list/str/int/float/bool/None): what a checkpoint's ``infos`` and
    ``manifest.json`` may hold. 0-d tensors and numpy scalars become numbers, tuples and arrays lists."""
    if isinstance(value, (DictConfig, ListConfig)):
        value = OmegaConf.to_container(value, resolve=True)
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, dict):
        return {str(k): to_plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_plain(v) for v in value]
    if isinstance(value, Path):
        return str(value)
    if hasattr(value, "tolist"):  # torch tensors and numpy arrays / scalars
        return to_plain(value.tolist())
    if hasattr(value, "item"):
        return to_plain(value.item())
    raise TypeError(f"not a plain value: {type(value).__name__}")
