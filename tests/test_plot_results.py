"""scripts/plot_results.py: the shipped results beside the paper's, from runs/zoo/compare/*/metrics.json."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from omegaconf import OmegaConf

from tailwarp.eval.metrics import pushout_friction_brackets
from tailwarp.eval.results import PAPER
from envtools import load_script

REPO = Path(__file__).resolve().parents[1]
pr = load_script("plot_results")
COMPARE = REPO / "runs" / "zoo" / "compare"


def test_bars_are_the_shipped_metrics_and_the_papers(tmp_path):
    ps = {p["title"].split(":")[0] + ":" + p["ylabel"]: p.get("bars", p.get("points")) for p in pr.panels(COMPARE)}
    viperx = json.loads((COMPARE / "aerial" / "viperx" / "metrics.json").read_text())
    rot = dict(((g, s), v) for g, s, v in ps["aerial:degrees"])
    assert rot[("viperx", "ours")] == viperx["max_rotation_deg_0_5s"]
    assert rot[("viperx", "paper")] == PAPER["aerial"]["max_rotation_deg_0_5s"]["viperx"]
    sample = json.loads((COMPARE / "balance_sample" / "widowx" / "metrics.json").read_text())
    stand = dict(((g, s), v) for g, s, v in ps["balance, standing policies:%"])
    assert stand[("widowx", "sampled actions")] == pytest.approx(100 * sample["survival_rate"])
    assert not any(s == "paper" for _, s in stand)  # the paper's robots walk: its bar is on the walking panel
    walking = json.loads((COMPARE / "balance_walking" / "none" / "metrics.json").read_text())
    bal = dict(((g, s), v) for g, s, v in ps["balance, walking policies:%"])
    assert bal[("none", "0.1 s pulses (trained), 1 draw")] == pytest.approx(100 * walking["survival_rate"])
    assert bal[("widowx", "paper")] == pytest.approx(100 * PAPER["balance"]["survival_rate"]["widowx"])
    for series, folder in (("0.1 s, 3 draws", "balance_walking"), ("0.1 s, trunk-only fall, 3 draws", "balance_walking_trunk_fall"),
                           ("0.5 s, 3 draws", "balance_walking_pulse_0.5s")):
        rates = [json.loads((COMPARE / f"{folder}{k}" / "widowx" / "metrics.json").read_text())["survival_rate"]
                 for k in ("", "_seed1", "_seed2")]
        assert bal[("widowx", series)] == pytest.approx(100 * sum(rates) / 3), series
        assert len(set(rates)) > 1  # three draws, not one evaluation three times
    # the trunk-only rule ends fewer pushes than the task's: above it, robot by robot
    for r in ("none", "widowx", "widowx-locked"):
        assert bal[(r, "0.1 s, trunk-only fall, 3 draws")] > bal[(r, "0.1 s, 3 draws")]
    turn = json.loads((COMPARE / "turn_repeats" / "none" / "metrics.json").read_text())
    spread = json.loads((COMPARE / "turn_64_spread" / "widowx" / "metrics.json").read_text())
    over_gait = dict(((g, s), v) for g, s, v in ps["turn 135°, command over the gait:push-out (m)"])
    assert over_gait[("widowx", "4.5 m/s")] == spread["repeats"]["4.5"]["pushout_max_m_median_completed"]
    assert over_gait[("none", "paper, 4.5 m/s")] == PAPER["turn"]["pushout_max_m_4.5"]["none"]
    assert ("widowx-locked", "paper, 4.5 m/s") not in over_gait  # the paper has no locked arm
    falls = dict(((g, s), v) for g, s, v in ps["turn 135° (stage 2):falls"])
    assert falls[("none", "3.0 m/s")] == turn["repeats"]["3.0"]["fell"]
    # the shipped scatter: every episode of the bare robot that did not fall, at the speed it ran
    done = sum(r["episodes"] - r["fell"] for r in turn["repeats"].values())
    assert len([p for p in ps["turn 135°, command at 3.0 s:push-out (m)"] if p[0] == "none"]) == done
    # push-out against the speed run: one point per episode without a fall, from the *_each lists
    # (shipped metrics written before these lists existed give no points and no panel)
    rep = {"repeats": {"3.0": {"fell": 1, "speed_at_cmd_mps_each": [3.1, 2.9, None],
                               "pushout_max_m_each": [2.0, 1.5, None], "fell_each": [False, True, True]}}}
    (tmp_path / "t" / "turn_repeats" / "widowx").mkdir(parents=True)
    (tmp_path / "t" / "turn_repeats" / "widowx" / "metrics.json").write_text(json.dumps(rep))
    scatter = [p for p in pr.panels(tmp_path / "t") if "points" in p]
    assert len(scatter) == 1 and scatter[0]["points"] == [("widowx", 3.1, 2.0)]
    assert scatter[0]["paper"]["widowx"] == PAPER["turn"]["pushout_max_m_4.5"]["widowx"]
    # the locked-arm variant gets its own bar, and no paper bar (the paper has no locked-arm figure)
    (tmp_path / "b" / "balance" / "widowx-locked").mkdir(parents=True)
    (tmp_path / "b" / "balance" / "widowx-locked" / "metrics.json").write_text(json.dumps({"survival_rate": 0.25}))
    (bars,) = [p["bars"] for p in pr.panels(tmp_path / "b")]
    assert bars == [("widowx-locked", "mean actions", 25.0)]
    # the walking policies alone still make the panel, with the paper's bar beside them
    (tmp_path / "w" / "balance_walking" / "none").mkdir(parents=True)
    (tmp_path / "w" / "balance_walking" / "none" / "metrics.json").write_text(json.dumps({"survival_rate": 0.4}))
    (bars,) = [p["bars"] for p in pr.panels(tmp_path / "w")]
    assert bars == [("none", "0.1 s pulses (trained), 1 draw", 40.0),
                    ("none", "paper", 100 * PAPER["balance"]["survival_rate"]["none"])]
    # the friction bound drawn under the points uses the floor's friction every policy ran on
    assert scatter[0]["mu"] == OmegaConf.load(REPO / "conf" / "sim" / "default.yaml").floor_friction
    # every shipped episode lies above the bound (a point below it would mean a wrong metric or bound)
    for _, v, d in ps["turn 135°, command at 3.0 s:push-out (m)"]:
        assert d >= pushout_friction_brackets(v, scatter[0]["mu"])[0]
    pr.plot(tmp_path / "t", tmp_path / "t.png")
    out = tmp_path / "fig.png"
    pr.plot(COMPARE, out)
    assert out.stat().st_size > 10_000
    # only the aerial comparison: two panels; none at all: a clear error
    shutil.copytree(COMPARE / "aerial", tmp_path / "c" / "aerial")
    assert [p["ylabel"] for p in pr.panels(tmp_path / "c")] == ["degrees", "drops"]
    with pytest.raises(FileNotFoundError, match="none of aerial, balance, turn_repeats"):
        pr.plot(tmp_path / "empty", out)
