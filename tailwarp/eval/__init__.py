"""Evaluation: the paper's protocols and metrics, figures, play videos and policy export.

Entry points, each taking the full composed Hydra config:

* :func:`run_eval` — ``mode=eval``: protocols, ``metrics.json``, CSVs, figures, ``results.md``;
* :func:`run_play` — ``mode=play``: an off-screen rendered rollout video;
* :func:`export_policy` — ``mode=export_policy``: ONNX + TorchScript + observation layout.

See ``docs/evaluation.md``.
"""

from .export import export_policy

__all__ = ["export_policy"]
