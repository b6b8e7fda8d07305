"""scripts/diagnose_turn_wobble.py: where a shipped turn policy earns its yaw-rate reward."""

from __future__ import annotations

from pathlib import Path

import pytest
from envtools import load_script

REPO = Path(__file__).resolve().parents[1]
tw = load_script("diagnose_turn_wobble")

ZOO = REPO / "runs" / "zoo" / "turn-widowx"


@pytest.mark.skipif(not (ZOO / "policy.pt").is_file(), reason="no shipped turn-widowx policy")
def test_every_world_step_falls_in_one_phase_and_rewards_are_in_range():
    worlds, steps = 16, 150  # 3 s: the run-up (1.5 s) and the first turns
    out = tw.diagnose(str(ZOO), worlds, steps)
    assert sum(v["steps"] for v in out.values()) == worlds * steps
    assert out["run"]["steps"] > 0 and out["turning"]["steps"] + out["reached"]["steps"] > 0
    for v in out.values():
        assert v["steps"] == 0 or 0.0 <= v["k_w_f"] <= 9.0  # k_w · 3 (1 − exp(−0.5 w)) ∈ [0, 9]
    # a wider tolerance counts a heading as reached sooner: never fewer `reached` world-steps
    wide = tw.diagnose(str(ZOO), worlds, steps, reached_deg=45.0)
    assert wide["reached"]["steps"] >= out["reached"]["steps"]
