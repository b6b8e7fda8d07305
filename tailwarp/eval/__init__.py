"""Evaluation: the paper's protocols and metrics, figures, play videos and policy export.

Entry points, each taking the full composed Hydra config (``cfg.task``, ``cfg.robot``,
``cfg.checkpoint`` (null, a path or a list of paths), ``cfg.out``, ``cfg.device``, ``cfg.seed``):

* :func:`run_eval` — ``mode=eval``: protocols, ``metrics.json``, CSVs, figures, ``results.md``;
* :func:`run_play` — ``mode=play``: an off-screen rendered rollout video;
* :func:`export_policy` — ``mode=export_policy``: ONNX + TorchScript + observation layout.

The heavy modules (the env, matplotlib, the renderer) are imported only when an entry point runs.
See ``docs/evaluation.md``.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["run_eval", "run_play", "export_policy"]


def run_eval(cfg, settings=None) -> Path:
    """``mode=eval`` (see :func:`tailwarp.eval.evaluate.run_eval`)."""
    from .evaluate import run_eval as _run_eval

    return _run_eval(cfg, settings)


def run_play(cfg, **kwargs) -> Path:
    """``mode=play`` (see :func:`tailwarp.eval.play.run_play`)."""
    from .play import run_play as _run_play

    return _run_play(cfg, **kwargs)


def export_policy(cfg) -> Path:
    """``mode=export_policy`` (see :func:`tailwarp.eval.export.export_policy`)."""
    from .export import export_policy as _export_policy

    return _export_policy(cfg)
