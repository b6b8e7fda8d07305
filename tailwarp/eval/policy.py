"""Checkpoints for evaluation, play and export: find them, load them safely, rebuild the actor.

The actor is rebuilt from the checkpoint alone (no simulator): rsl_rl's ``MLPModel`` with the
hidden sizes read from the state dict, the activation and distribution from ``cfg.agent.actor``,
and the observation groups and sizes from ``infos["observation_layout"]`` (stored by the runner).
The rebuilt model is the same object rsl_rl's runner returns from ``get_inference_policy``: call it
with a ``TensorDict`` of observation groups; it returns the deterministic action (the mean).
"""

from __future__ import annotations

import re
import warnings
from pathlib import Path
from typing import Any

import torch
from tensordict import TensorDict

# ------------------------------------------------------------------------------- config access
_MISSING = object()


def cfg_get(cfg: Any, dotted: str, default: Any = None) -> Any:
    """``cfg.a.b.c`` for dicts and OmegaConf nodes alike; ``default`` where a key is missing or null."""
    node = cfg
    for key in dotted.split("."):
        if node is None:
            return default
        try:
            node = node[key] if key in node else _MISSING
        except TypeError:
            node = getattr(node, key, _MISSING)
        if node is _MISSING:
            return default
    return default if node is None else node


def to_plain(x: Any) -> Any:
    """OmegaConf containers to plain Python (dict/list); anything else unchanged."""
    try:
        from omegaconf import DictConfig, ListConfig, OmegaConf

        if isinstance(x, (DictConfig, ListConfig)):
            return OmegaConf.to_container(x, resolve=True)
    except ImportError:  # pragma: no cover
        pass
    return x


# ------------------------------------------------------------------------------ finding checkpoints
def _user_path(p) -> Path:
    """``~`` expanded; a relative path taken from where ``python -m tailwarp`` was started."""
    from tailwarp.config import resolve_path

    return resolve_path(p)


def resolve_checkpoints(cfg) -> list[Path]:
    """``cfg.checkpoint`` as a list of checkpoint files.

    null → the checkpoint of the newest finished run of the task, robot and stage under ``run_root``,
    else the shipped policy ``<run_root>/zoo/<task>-<robot>/`` (:func:`tailwarp.runner.resolve_checkpoint`); a file → itself; a run folder → the checkpoint its
    manifest names, else its newest ``model_<k>.pt``; a list → each of those. Missing paths raise
    ``FileNotFoundError`` naming the path looked for.
    """
    from tailwarp.checkpoints import CheckpointError
    from tailwarp.runner import resolve_checkpoint, run_checkpoint

    spec = to_plain(cfg_get(cfg, "checkpoint"))
    if spec is None:
        try:
            return [resolve_checkpoint(cfg)]
        except Exception as e:  # TrainError / CheckpointError: one line naming where it looked
            raise FileNotFoundError(str(e)) from None
    items = list(spec) if isinstance(spec, (list, tuple)) else [spec]
    if not items:
        raise ValueError("checkpoint=[] is empty")
    out = []
    for item in items:
        p = _user_path(str(item))
        if p.is_dir():
            try:
                out.append(run_checkpoint(p))
            except CheckpointError as e:
                raise FileNotFoundError(f"checkpoint={item}: {e}") from None
        elif p.is_file():
            out.append(p)
        else:
            raise FileNotFoundError(f"checkpoint={item}: no checkpoint file or run folder at {p}")
    return out


# ------------------------------------------------------------------------------------------ loading
def load_checkpoint(path: Path) -> dict:
    """Load a checkpoint safely (``torch.load(weights_only=True)``, :func:`tailwarp.runner.load_policy_checkpoint`)."""
    from tailwarp.runner import load_policy_checkpoint

    ckpt = load_policy_checkpoint(path)
    if "actor_state_dict" not in ckpt:
        raise ValueError(f"{path} is not an rsl_rl 5.x checkpoint (no 'actor_state_dict'; keys: {sorted(ckpt)})")
    return ckpt


def checkpoint_infos(ckpt: dict) -> dict:
    return ckpt.get("infos") or {}


def checkpoint_robot(path: Path, ckpt: dict, default: str | None) -> str | None:
    """Robot a checkpoint was trained for: ``infos["robot"]`` or the run's ``manifest.json``, else ``default``."""
    infos = checkpoint_infos(ckpt)
    for key in ("robot", "robot_name"):
        if isinstance(infos.get(key), str):
            return infos[key]
    manifest = Path(path).parent / "manifest.json"
    if manifest.is_file():
        import json

        try:
            m = json.loads(manifest.read_text())
        except json.JSONDecodeError:
            m = {}
        r = m.get("robot")
        if isinstance(r, dict):
            r = r.get("name")
        if isinstance(r, str):
            return r
        r = cfg_get(m, "config.robot.name") or cfg_get(m, "cfg.robot.name")
        if isinstance(r, str):
            return r
    return default


# ------------------------------------------------------------------------------- rebuilding the actor
def _linear_layers(sd: dict) -> list[tuple[int, torch.Tensor]]:
    layers = []
    for k, v in sd.items():
        m = re.fullmatch(r"mlp\.(\d+)\.weight", k)
        if m:
            layers.append((int(m.group(1)), v))
    if not layers:
        raise ValueError("actor_state_dict has no 'mlp.<i>.weight': only rsl_rl MLPModel actors are supported")
    return sorted(layers)


def actor_group_dims(layout: dict | None, actor_groups: list[str], obs_dim: int) -> dict[str, int]:
    """Size of each actor observation group from the observation layout; checked against the MLP input."""
    if not layout:
        if len(actor_groups) != 1:
            raise ValueError("the checkpoint has no infos['observation_layout'] and the actor uses several "
                             f"observation groups {actor_groups}: their sizes are unknown")
        return {actor_groups[0]: obs_dim}
    dims = {}
    for g in actor_groups:
        if g not in layout:
            raise KeyError(f"observation group {g!r} of the actor is not in the checkpoint's observation layout "
                           f"(groups: {[k for k in layout if k != 'actions']})")
        dims[g] = int(sum(int(d) for _, d in layout[g]))
    if sum(dims.values()) != obs_dim:
        raise ValueError(f"the observation layout gives {dims} = {sum(dims.values())} inputs but the actor "
                         f"network takes {obs_dim}")
    return dims


def build_actor(ckpt: dict, cfg=None, obs: TensorDict | None = None):
    """Rebuild the checkpoint's actor (``rsl_rl.models.MLPModel``) in eval mode on the CPU.

    ``obs``: a TensorDict of observation groups (e.g. from the env) to size the model; without it the
    sizes come from the checkpoint's observation layout. Returns ``(actor, actor_groups)``.
    """
    from rsl_rl.models import MLPModel

    sd = ckpt["actor_state_dict"]
    actor_cfg = to_plain(cfg_get(cfg, "agent.actor", {})) or {}
    cls = str(actor_cfg.get("class_name", "MLPModel"))
    if cls.split(".")[-1].split(":")[-1] != "MLPModel":
        raise ValueError(f"only MLPModel actors can be rebuilt from a checkpoint, got {cls}")
    actor_groups = list(to_plain(cfg_get(cfg, "agent.obs_groups.actor", ["policy"])))
    layers = _linear_layers(sd)
    obs_dim = int(layers[0][1].shape[1])
    hidden = [int(w.shape[0]) for _, w in layers[:-1]]
    layout = checkpoint_infos(ckpt).get("observation_layout")
    if "distribution.std_param" in sd:
        std_type, n_act = "scalar", int(sd["distribution.std_param"].numel())
    elif "distribution.log_std_param" in sd:
        std_type, n_act = "log", int(sd["distribution.log_std_param"].numel())
    else:
        std_type, n_act = None, int(layers[-1][1].shape[0])
    if layout and layout.get("actions"):
        n_act = len(layout["actions"])
    dist_cfg = actor_cfg.get("distribution_cfg")
    if dist_cfg is None:
        dist_cfg = {"class_name": "GaussianDistribution"}
        if std_type is None:
            warnings.warn("no distribution in the actor and none in cfg.agent.actor: assuming Gaussian")
    dist_cfg = dict(dist_cfg)
    if std_type is not None and dist_cfg.get("class_name", "").endswith("GaussianDistribution"):
        dist_cfg["std_type"] = std_type
    if obs is None:
        dims = actor_group_dims(layout, actor_groups, obs_dim)
        obs = TensorDict({g: torch.zeros(1, d) for g, d in dims.items()}, batch_size=[1])
    actor = MLPModel(obs, {"actor": actor_groups}, "actor", n_act, hidden_dims=hidden,
                     activation=actor_cfg.get("activation", "elu"),
                     obs_normalization=any(k.startswith("obs_normalizer.") for k in sd),
                     distribution_cfg=dist_cfg)
    actor.load_state_dict(sd, strict=True)
    actor.eval()
    return actor, actor_groups


def policy_fn(actor, stochastic: bool = False):
    """``obs TensorDict -> actions`` without gradients: the mean action, or with ``stochastic`` a sample
    of the actor's distribution (torch's global generator: seed it for reproducible samples)."""

    @torch.no_grad()
    def act(obs: TensorDict) -> torch.Tensor:
        return actor(obs, stochastic_output=stochastic)

    return act


def folder_policy(folder, cfg, env, stochastic: bool = False):
    """The policy (``obs -> actions``, :func:`policy_fn`) of a run or zoo folder's checkpoint, sized to
    ``env``'s observations."""
    from tailwarp.runs import load_policy_checkpoint

    actor, _ = build_actor(load_policy_checkpoint(folder), cfg, env.get_observations())
    return policy_fn(actor, stochastic)


def arm_action_columns(env) -> torch.Tensor:
    """The arm joints' indices in the env's action vector (empty for the robot without an arm, or with
    ``robot.arm_locked``, whose actions are the legs' only)."""
    return torch.nonzero(torch.isin(env.action_ids, env.arm_ids)).flatten()


def arm_held(policy, arm_columns: torch.Tensor):
    """``policy`` with the arm's actions set to 0: the arm held at its nominal pose by its PD while the
    legs act as the policy says (``eval.hold_arm``). ``arm_columns``: the arm's indices in the action
    vector (empty: ``policy`` unchanged). A what-if, off the legs' training distribution."""
    if arm_columns.numel() == 0:
        return policy

    def act(obs: TensorDict) -> torch.Tensor:
        a = policy(obs).clone()
        a[:, arm_columns.to(a.device)] = 0.0
        return a

    return act


def arm_frozen_from(policy, arm_columns: torch.Tensor, at):
    """``policy`` (called once per control step, from step 0) whose arm actions in world ``i`` stay, from
    step ``at[i]`` (``[N]``) on, at those it chose in step ``at[i]``: the arm stops answering what comes
    then (a push, a turn command) and its servos hold it at a pose of the policy's own gait, nearer the
    legs' training than ``arm_held``'s nominal pose. ``arm_columns`` as ``arm_held``'s (empty: ``policy``
    unchanged). A what-if too: the arm's observed joint velocities then read ~0."""
    if arm_columns.numel() == 0:
        return policy
    at_t, state = torch.as_tensor(at, dtype=torch.long).unsqueeze(1), {"k": 0, "held": None}

    def act(obs: TensorDict) -> torch.Tensor:  # batched, no host sync
        a = policy(obs).clone()
        cols, at_d, k = arm_columns.to(a.device), at_t.to(a.device), state["k"]
        arm = a[:, cols]
        held = torch.where(at_d == k, arm, arm if state["held"] is None else state["held"])
        a[:, cols] = torch.where(at_d < k, held, arm)
        state["held"], state["k"] = held, k + 1
        return a

    return act
