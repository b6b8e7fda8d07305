"""scripts/pushout_bound.py: the friction bound on the turn's push-out for a point mass."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch
from envtools import load_script

from tailwarp.eval.metrics import distance_to_ray, pushout_friction_brackets

pb = load_script("pushout_bound")


def test_distance_matches_the_evaluations_definition():
    gen = torch.Generator().manual_seed(1)
    p = 3 * torch.randn(200, 2, generator=gen, dtype=torch.float64)
    heading = math.radians(135.0)
    ours = pb.distance_to_ray(p, torch.tensor([math.cos(heading), math.sin(heading)], dtype=torch.float64))
    np.testing.assert_allclose(ours.numpy(), distance_to_ray(p.numpy(), (0.0, 0.0), heading), atol=1e-12)


def test_bound_lies_between_its_brackets_and_scales_as_v_squared_over_mu():
    lo, hi = pushout_friction_brackets(3.0, 0.8, 135.0)
    assert lo == pytest.approx(0.5 * hi)  # sin²(135°) = 1/2
    best = pb.min_pushout(3.0, 0.8, restarts=8, iters=400)
    assert lo - 1e-6 <= best <= hi + 0.01, (lo, best, hi)
    assert best < hi - 0.005  # turning while braking beats braking straight
    # the problem is scale-free: push-out ∝ v²/(mu·g)
    assert pb.min_pushout(3.0, 1.6, restarts=8, iters=400) == pytest.approx(best / 2, rel=0.05)
    assert pb.min_pushout(1.5, 0.8, restarts=8, iters=400) == pytest.approx(best / 4, rel=0.08)
