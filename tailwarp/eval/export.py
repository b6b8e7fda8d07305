"""``mode=export_policy``: the checkpoint's actor as ONNX and TorchScript, with its observation layout.

Written into ``cfg.out`` (default ``<run>/exported/``):

* ``policy.onnx`` + ``policy.onnx.data`` (weights; ship both) — input ``obs [1, D]``, output
  ``actions [1, A]``, opset 18 (rsl_rl's ONNX exporter);
* ``policy.pt`` — TorchScript, ``forward(obs [B, D]) -> actions [B, A]`` (rsl_rl's JIT exporter);
* ``observation_layout.json`` — ``infos["observation_layout"]`` of the checkpoint, verbatim;
* ``policy_export.json`` — what the flat input is: the actor's observation groups in order, sizes,
  action names, file names, source checkpoint.

Both exports take the actor groups concatenated in ``cfg.agent.obs_groups.actor`` order (the
observation normaliser is inside) and return the deterministic action (the Gaussian mean).
"""

from __future__ import annotations

import contextlib
import json
import logging
import warnings
from pathlib import Path
from types import SimpleNamespace


from .policy import (actor_group_dims, build_actor, checkpoint_infos, cfg_get, load_checkpoint,
                     resolve_checkpoints)


def _runner_shim(actor):
    """rsl_rl's ``OnPolicyRunner.export_policy_to_onnx/jit`` only use ``self.alg.get_policy()``: give
    them that, so the export is exactly rsl_rl's (opset, names, scripting) without building an env."""
    return SimpleNamespace(alg=SimpleNamespace(get_policy=lambda: actor))


@contextlib.contextmanager
def _quiet_loggers(*names: str):
    """The ONNX exporter logs INFO passes and WARNINGs about torchvision ops (visible under Hydra): silence them."""
    loggers = [logging.getLogger(n) for n in names]
    levels = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(logging.ERROR)
    try:
        yield
    finally:
        for lg, lv in zip(loggers, levels):
            lg.setLevel(lv)


def export_actor(actor, out_dir: Path) -> dict[str, Path]:
    """Write ``policy.onnx`` (+ ``.data``) and ``policy.pt`` for an rsl_rl actor; returns the paths."""
    from rsl_rl.runners import OnPolicyRunner

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    shim = _runner_shim(actor)
    with warnings.catch_warnings(), _quiet_loggers("onnx_ir", "onnxscript", "torch.onnx"):
        warnings.simplefilter("ignore")  # torch.jit deprecation notes; torch.onnx's exporter is chatty
        OnPolicyRunner.export_policy_to_jit(shim, str(out_dir), filename="policy.pt")
        OnPolicyRunner.export_policy_to_onnx(shim, str(out_dir), filename="policy.onnx")
    paths = {"onnx": out_dir / "policy.onnx", "jit": out_dir / "policy.pt"}
    if (out_dir / "policy.onnx.data").exists():
        paths["onnx_data"] = out_dir / "policy.onnx.data"
    return paths


def export_policy(cfg) -> Path:
    """Export ``cfg.checkpoint`` (one file or run folder; null: the newest run) to ``cfg.out``."""
    ckpts = resolve_checkpoints(cfg)
    if len(ckpts) != 1:
        raise ValueError(f"export_policy takes one checkpoint, got {len(ckpts)}: {[str(c) for c in ckpts]}")
    path = ckpts[0]
    ckpt = load_checkpoint(path)
    actor, groups = build_actor(ckpt, cfg)
    out = Path(cfg_get(cfg, "out") or path.parent / "exported")
    files = export_actor(actor, out)

    layout = checkpoint_infos(ckpt).get("observation_layout")
    if layout is None:
        warnings.warn(f"{path} has no infos['observation_layout']; observation_layout.json only gives the "
                      "input size")
        layout = {g: [[g, d]] for g, d in actor_group_dims(None, groups, actor.obs_dim).items()}
    (out / "observation_layout.json").write_text(json.dumps(layout, indent=2) + "\n")
    info = {
        "checkpoint": str(path.resolve()),
        "iteration": ckpt.get("iter"),
        "input": {"name": "obs", "groups": groups, "group_dims": actor_group_dims(layout, groups, actor.obs_dim),
                  "dim": actor.obs_dim},
        "output": {"name": "actions", "dim": int(actor.distribution.output_dim), "names": layout.get("actions")},
        "files": {k: v.name for k, v in files.items()},
        "note": "ONNX input shape is fixed to [1, dim]; the TorchScript module takes any batch.",
    }
    (out / "policy_export.json").write_text(json.dumps(info, indent=2) + "\n")
    print(f"[export_policy] {path} -> {out}: " + ", ".join(sorted(v.name for v in files.values())))
    return out
