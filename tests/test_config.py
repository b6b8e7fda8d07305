"""The config schema and its validation (in-process, Hydra's compose API; no simulator)."""

from __future__ import annotations

import importlib.util

import pytest
from conftest import compose

from tailwarp.__main__ import concise_error, preflight
from tailwarp.config import (
    ConfigError,
    DistInfo,
    available_stages,
    normalize_overrides,
    resolve_device,
    robot_label,
    task_name,
    to_plain,
    validate_config,
)


@pytest.mark.parametrize(
    "given, expected",
    [
        (["stage=2"], ["stage='2'"]),
        (["stage=1,2"], ["stage='1','2'"]),
        (["stage= 1 , 2"], ["stage='1','2'"]),
        (["+stage=2"], ["+stage='2'"]),
        (["stage='2'"], ["stage='2'"]),  # already quoted: untouched
        (["stage=glob(*)"], ["stage=glob(*)"]),
        (["task=turn", "seed=2", "stage.init_from=none", "max_iterations=2"],
         ["task=turn", "seed=2", "stage.init_from=none", "max_iterations=2"]),  # only the group choice changes
        (["-m", "robot=none,widowx"], ["-m", "robot=none,widowx"]),
    ],
)
def test_normalize_overrides(given, expected):
    assert normalize_overrides(given) == expected


def test_default_config_validates():
    cfg = compose()
    validate_config(cfg)
    assert (cfg.mode, cfg.device, cfg.run_root) == ("train", "auto", "runs")
    assert task_name(cfg) == "turn" and robot_label(cfg) == "widowx" and cfg.stage.index == 1
    assert cfg.agent.actor.hidden_dims == [512, 256, 128] and cfg.agent.critic.hidden_dims == [512, 256, 128]


def test_stage_2_as_typed_on_the_command_line():
    cfg = compose("task=turn", "robot=widowx", "stage=2")
    validate_config(cfg)
    assert cfg.stage.index == 2 and cfg.stage.init_from == "previous_stage"
    assert cfg.curriculum == compose("stage='2'", "curriculum=turn_stage2").curriculum


@pytest.mark.parametrize("task", ["aerial", "balance"])
def test_single_stage_tasks_reject_stage_2(task):
    assert 2 not in available_stages(task)
    cfg = compose(f"task={task}", "stage=2")
    with pytest.raises(ConfigError, match=rf"task '{task}' has no stage 2"):
        validate_config(cfg)


@pytest.mark.parametrize(
    "overrides, key",
    [
        (["+num_env=8"], "num_env"),  # a key added with + that the schema does not know
        (["+agent.algorithm.learnin_rate=0.1"], "agent.algorithm.learnin_rate"),
        (["mode=trian"], "mode"),
        (["device=gpu"], "device"),
        (["num_envs=0"], "num_envs"),
        (["max_iterations=0"], "max_iterations"),
        (["resume=true", "init_from=/tmp/x"], "init_from"),
    ],
)
def test_validation_errors_name_the_key(overrides, key):
    with pytest.raises(ConfigError) as e:
        validate_config(compose(*overrides))
    msg = str(e.value)
    assert key in msg and "\n" not in msg


def test_suggestions():
    with pytest.raises(ConfigError, match=r"did you mean 'num_envs'"):
        validate_config(compose("+num_env=8"))
    with pytest.raises(ConfigError, match=r"did you mean 'train'"):
        validate_config(compose("mode=trian"))


@pytest.mark.parametrize(
    "overrides, expected",
    [
        (["num_env=8"], "unknown config key 'num_env' (did you mean 'num_envs'?)"),
        (["agent.algorithm.learnin_rate=0.1"], "did you mean 'agent.algorithm.learning_rate'"),
        (["num_envs=abc"], "num_envs"),
        (["seed=x"], "seed"),
        (["robot=widowz"], "robot=widowz: no such option (did you mean 'widowx'?)"),
        (["seed=0,1"], "seed=0,1"),  # a sweep without -m
    ],
)
def test_preflight_gives_one_line_naming_the_key(overrides, expected):
    with pytest.raises(ConfigError) as e:
        preflight(normalize_overrides(overrides))
    msg = str(e.value)
    assert expected in msg and "\n" not in msg, msg


def test_concise_error_of_an_unexpected_exception():
    assert concise_error(RuntimeError("first line\n\nSet the environment variable HYDRA_FULL_ERROR=1")) == "first line"


@pytest.mark.parametrize("name", ["paper_turn_stage1", "paper_turn_stage2", "paper_aerial", "paper_balance"])
def test_experiment_presets_compose_and_validate(name):
    cfg = compose(f"experiment={name}")
    validate_config(cfg)
    expected = {"paper_turn_stage1": ("turn", 1), "paper_turn_stage2": ("turn", 2),
                "paper_aerial": ("aerial", 1), "paper_balance": ("balance", 1)}[name]
    assert (task_name(cfg), cfg.stage.index) == expected
    assert cfg.num_envs == 4096
    if name == "paper_aerial":  # exploration kept under the smoothness termination (docs/training.md)
        dist = cfg.agent.actor.distribution_cfg
        assert dist.init_std == 0.5 and list(dist.std_range) == [1.0e-6, 0.5]


@pytest.mark.parametrize("name", ["tiny", "short"])
def test_debug_presets(name):
    cfg = compose(f"debug={name}", "task=aerial")
    validate_config(cfg)
    assert cfg.device == "cpu" and cfg.num_envs <= 64 and cfg.max_iterations <= 10


def test_agent_is_rsl_rl_train_cfg():
    """conf/agent/ppo.yaml builds rsl_rl's PPO and MLP models as they are (no unknown kwargs)."""
    from omegaconf import OmegaConf
    from rsl_rl.utils import resolve_class

    agent = OmegaConf.to_container(compose().agent, resolve=True)
    alg_cls, alg_kwargs = resolve_class(agent["algorithm"])
    alg_kwargs.pop("share_cnn_encoders")
    import inspect

    assert set(alg_kwargs) <= set(inspect.signature(alg_cls.__init__).parameters)
    assert agent["obs_groups"] == {"actor": ["policy"], "critic": ["critic"]}
    assert agent["actor"]["distribution_cfg"]["class_name"] == "GaussianDistribution"
    assert agent["actor"]["distribution_cfg"]["init_std"] == 1.0
    assert agent["actor"]["obs_normalization"] and agent["critic"]["obs_normalization"]
    assert (agent["num_steps_per_env"], agent["save_interval"]) == (24, 50)


def _has_submitit_plugin() -> bool:
    try:
        return importlib.util.find_spec("hydra_plugins.hydra_submitit_launcher") is not None
    except ModuleNotFoundError:
        return False


@pytest.mark.skipif(not _has_submitit_plugin(),
                    reason="hydra-submitit-launcher not installed (pip install -e '.[slurm]')")
def test_slurm_launcher_preset_composes():
    cfg = compose("hydra/launcher=slurm", "hydra.launcher.partition=gpu", hydra_config=True)
    from hydra.core.hydra_config import HydraConfig

    launcher = HydraConfig.get().launcher
    assert "SlurmLauncher" in launcher._target_ and launcher.gpus_per_node == 1 and launcher.partition == "gpu"
    validate_config(cfg)


def test_device_resolution(monkeypatch):
    import torch

    monkeypatch.setattr(torch.cuda, "is_available", lambda: False)
    assert resolve_device("auto", DistInfo()) == "cpu"
    assert resolve_device("cpu", DistInfo()) == "cpu"
    with pytest.raises(ConfigError, match="no CUDA GPU"):
        resolve_device("cuda", DistInfo())
    # torchrun: rank r uses cuda:LOCAL_RANK (what rsl_rl's multi-GPU code requires)
    monkeypatch.setattr(torch.cuda, "is_available", lambda: True)
    assert resolve_device("auto", DistInfo(rank=3, local_rank=1, world_size=4)) == "cuda:1"
    with pytest.raises(ConfigError, match="LOCAL_RANK"):
        resolve_device("cuda:0", DistInfo(rank=3, local_rank=1, world_size=4))
    monkeypatch.setenv("RANK", "3")
    monkeypatch.setenv("LOCAL_RANK", "1")
    monkeypatch.setenv("WORLD_SIZE", "4")
    d = DistInfo.from_env()
    assert (d.rank, d.local_rank, d.world_size, d.is_main, d.is_distributed) == (3, 1, 4, False, True)


def test_to_plain():
    import numpy as np
    import torch

    assert to_plain({"a": (1, 2), "b": np.float64(0.5), "c": torch.tensor(3), "d": [torch.ones(2)]}) == \
        {"a": [1, 2], "b": 0.5, "c": 3, "d": [[1.0, 1.0]]}
    with pytest.raises(TypeError):
        to_plain({"x": object()})


def test_max_iterations_defaults_come_from_the_task_per_stage():
    from tailwarp.runner import resolve_max_iterations

    assert resolve_max_iterations(compose("task=turn", "stage=1")) == 2000  # the paper: stage 1 until iteration 2000
    assert resolve_max_iterations(compose("task=turn", "stage=2", "max_iterations=7")) == 7
    for task in ("aerial", "balance"):
        assert resolve_max_iterations(compose(f"task={task}")) >= 1
