"""scripts/diagnose_landing.py: what touches the floor first in the shipped aerial policies' drops."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tailwarp.eval.protocols import AerialSettings
from envtools import load_script

REPO = Path(__file__).resolve().parents[1]
dl = load_script("diagnose_landing")

ZOO = REPO / "runs" / "zoo" / "aerial-viperx"


@pytest.mark.skipif(not (ZOO / "policy.pt").is_file(), reason="no shipped aerial-viperx policy")
def test_landing_diagnosis_agrees_with_the_evaluation_and_the_what_if_holds_the_arm():
    settings = AerialSettings(heights_m=(1.5,), angles_deg=(90.0, 120.0))
    rows = dl.run(ZOO, None, settings)
    evaluated = json.loads((ZOO / "eval" / "metrics.json").read_text())["grid"]
    by_cell = {(g["height_m"], g["angle_deg"]): g["success"] for g in evaluated}
    assert [(r["height_m"], r["angle_deg"]) for r in rows] == [(1.5, 90.0), (1.5, 120.0)]
    for r in rows:
        assert r["landing"] == by_cell[(r["height_m"], r["angle_deg"])]  # the evaluation's verdict
        assert r["feet_at_s"] is not None and 0.3 < r["feet_at_s"] < 0.8  # a 1.5 m drop lasts ~0.5 s
        if not r["landing"]:  # a failed drop has a first non-foot contact to report
            assert r["nonfoot_at_s"] is not None and r["nonfoot_bodies"]
        assert r["landing"] <= r["landing_arm_may_touch"]  # allowing arm contacts can only help
    held = dl.run(ZOO, 0.25, settings)
    # the what-if (the arm frozen from 0.25 s on) changes every drop, and its rows are as complete.
    # (Whether freezing helps depends on the policy: session 5's ViperX kept more rotation so, session 9's
    # lands both drops as trained and touches down 3° more tilted at 120° with the arm frozen.)
    assert all(abs(h["tilt_at_feet_deg"] - r["tilt_at_feet_deg"]) > 0.1 for h, r in zip(held, rows))
    assert [(h["height_m"], h["angle_deg"]) for h in held] == [(1.5, 90.0), (1.5, 120.0)]
    for h in held:
        assert h["feet_at_s"] is not None and 0.3 < h["feet_at_s"] < 0.8
        assert h["landing"] <= h["landing_arm_may_touch"]
