"""scripts/diagnose_action_std.py: the action noise a policy samples, per joint group, against its cap."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch
import yaml
from envtools import load_script

from tailwarp.checkpoints import save_checkpoint

REPO = Path(__file__).resolve().parents[1]
ds = load_script("diagnose_action_std")
LEGS = [f"{leg}_{j}" for leg in ("FR", "FL", "HR", "HL") for j in ("hip_abad", "hip", "knee")]
ARM = ["arm_waist", "arm_shoulder"]


def _policy(folder: Path, std: list[float], actions: list[str], cap: float = 0.5, arm_cap=None) -> Path:
    folder.mkdir(parents=True)
    save_checkpoint(folder / "policy.pt", {
        "actor_state_dict": {"distribution.std_param": torch.tensor(std)}, "critic_state_dict": {}, "iter": 7,
        "infos": {"observation_layout": {"actions": actions}}})
    (folder / "manifest.json").write_text('{"checkpoint": "policy.pt"}')
    (folder / "config.yaml").write_text(yaml.safe_dump(
        {"agent": {"actor": {"distribution_cfg": {"init_std": 1.0, "std_range": [1e-6, cap]}}},
         "arm_std_max": arm_cap}))
    return folder


def test_groups_are_clamped_by_the_runs_cap_and_counted_at_it(tmp_path, capsys):
    # front legs 0.2 / 0.3 (below the cap), hind legs 0.9 raw (sampled at the cap 0.5), arm 0.4 and 2.0
    std = [0.2, 0.3, 0.2, 0.3, 0.2, 0.3] + [0.9] * 6 + [0.4, 2.0]
    folder = _policy(tmp_path / "turn-widowx", std, LEGS + ARM)
    rows = ds.main([str(folder)])
    g = rows[0]["groups"]
    assert g["front legs"] == {"mean": pytest.approx(0.25), "at_cap": 0, "n": 6}
    assert g["hind legs"] == {"mean": pytest.approx(0.5), "at_cap": 6, "n": 6}
    assert g["arm"] == {"mean": pytest.approx(0.45), "at_cap": 1, "n": 2}
    assert rows[0]["iterations"] == 7 and rows[0]["cap"] == 0.5
    out = capsys.readouterr().out
    assert "turn-widowx" in out and "0.50 (6/6)" in out and "0.45 (1/2)" in out
    # a run with arm_std_max samples its arm at that cap
    capped = _policy(tmp_path / "capped", std, LEGS + ARM, arm_cap=0.1)
    assert ds.main([str(capped)])[0]["groups"]["arm"] == {"mean": pytest.approx(0.1), "at_cap": 2, "n": 2}
    # a legs-only robot has no arm column
    bare = _policy(tmp_path / "turn-none", [0.3] * 12, LEGS)
    assert "arm" not in ds.main([str(bare)])[0]["groups"]


def test_the_figure_is_written_and_bad_policies_are_named(tmp_path):
    folder = _policy(tmp_path / "a", [0.3] * 12 + [0.5, 0.5], LEGS + ARM)
    ds.main([str(folder), "--figure", str(tmp_path / "std.png")])
    assert (tmp_path / "std.png").stat().st_size > 10_000
    wrong = _policy(tmp_path / "b", [0.3] * 12, LEGS + ARM)  # 12 stds, 14 names
    with pytest.raises(ValueError, match="12 action stds but 14 action names"):
        ds.main([str(wrong)])


def test_the_shipped_turn_policies_use_their_front_legs_and_sample_the_rest_at_the_cap():
    # what the docs say of the shipped zoo (scripts/diagnose_action_std.py, session 12)
    rows = {r["name"]: r for r in ds.main(["--zoo", str(REPO / "runs" / "zoo")])}
    assert {"turn-widowx", "turn-none", "balance-widowx", "aerial-viperx"} <= set(rows)
    wx = rows["turn-widowx"]["groups"]
    assert wx["front legs"]["at_cap"] == 0 and wx["front legs"]["mean"] < 0.6
    assert wx["arm"]["at_cap"] == wx["arm"]["n"] and wx["hind legs"]["at_cap"] == wx["hind legs"]["n"]
