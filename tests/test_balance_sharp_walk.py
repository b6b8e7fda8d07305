"""experiment=balance_sharp_walk: paper_balance with the linear-velocity kernel's scale 4 (ours)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest
import torch
from conftest import compose
from omegaconf import OmegaConf

from tailwarp.config import validate_config
from tailwarp.terms.rewards import lin_vel_tracking


def test_balance_sharp_walk_changes_only_the_lin_vel_scale():
    base, cfg = compose("experiment=paper_balance"), compose("experiment=balance_sharp_walk")
    validate_config(cfg)
    assert float(base.task.rewards.objective.lin_vel.params.scale) == 1.0  # the paper's
    assert float(cfg.task.rewards.objective.lin_vel.params.scale) == 4.0
    a, b = OmegaConf.to_container(base, resolve=True), OmegaConf.to_container(cfg, resolve=True)
    b["task"]["rewards"]["objective"]["lin_vel"]["params"]["scale"] = 1.0
    assert a == b


def test_the_sharper_kernel_charges_standing_at_half_a_metre_per_second_what_the_paper_charges_at_one():
    def standing(vx_cmd: float, scale: float) -> float:
        env = SimpleNamespace(state=SimpleNamespace(base_lin_vel_w=torch.zeros(1, 3)),
                              commands=SimpleNamespace(vx=torch.tensor([vx_cmd]), vy=torch.zeros(1), heading=torch.zeros(1)))
        return float(lin_vel_tracking(env, scale=scale))

    assert standing(1.0, 1.0) == pytest.approx(math.exp(-1.0)) and standing(0.5, 4.0) == pytest.approx(math.exp(-1.0))
    assert standing(0.5, 1.0) > 0.77 and standing(1.0, 4.0) < 0.02
