"""scripts/turn_arm_search.py: open-loop arm plans on a turn policy's legs (cross-entropy search)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import torch
from envtools import load_script

from tailwarp.eval.metrics import sign_test_p

REPO = Path(__file__).resolve().parents[1]
tas = load_script("turn_arm_search")
ZOO = REPO / "runs" / "zoo"


def test_plan_offsets_pass_through_the_knots_and_return_to_zero():
    plans = torch.tensor([[[1.0, -2.0], [3.0, 0.0]]])  # 1 plan, 2 knots, 2 arm joints
    off = tas.plan_offsets(plans, window_steps=8)  # knots at steps 0 and 4, zero at step 8
    assert off.shape == (1, 8, 2)
    assert torch.equal(off[0, 0], plans[0, 0]) and torch.equal(off[0, 4], plans[0, 1])
    assert torch.allclose(off[0, 2], (plans[0, 0] + plans[0, 1]) / 2)  # linear between knots
    assert torch.allclose(off[0, 6], plans[0, 1] / 2) and torch.allclose(off[0, 7], plans[0, 1] / 4)


def test_with_plan_offsets_only_the_arm_columns_inside_each_worlds_window():
    base = torch.zeros(3, 5)
    offsets = torch.arange(1.0, 1 + 3 * 2 * 2).view(3, 2, 2)  # [N=3, W=2, A=2], all non-zero
    act = tas.with_plan(lambda obs: base, torch.tensor([3, 4]), offsets, start=[0, 1, 5])
    a = [act(None) for _ in range(4)]  # calls k = 0..3
    assert all(torch.equal(x[:, :3], torch.zeros(3, 3)) for x in a)  # the legs untouched
    assert torch.equal(a[0][0, 3:], offsets[0, 0]) and torch.equal(a[1][0, 3:], offsets[0, 1])
    assert torch.equal(a[2][0, 3:], torch.zeros(2))  # world 0's window is over
    assert torch.equal(a[0][1, 3:], torch.zeros(2)) and torch.equal(a[1][1, 3:], offsets[1, 0])
    assert all(torch.equal(x[2, 3:], torch.zeros(2)) for x in a)  # world 2 starts at call 5
    assert torch.equal(base, torch.zeros(3, 5))  # the policy's own output is left alone


def test_sign_test_is_exact_and_symmetric():
    assert sign_test_p(0, 5) == pytest.approx(2 / 32)
    assert sign_test_p(1, 4) == pytest.approx(0.625) == sign_test_p(3, 4)
    assert sign_test_p(0, 0) == 1.0 and sign_test_p(2, 4) == 1.0
    with pytest.raises(ValueError, match="0 <= k <= n"):
        sign_test_p(5, 4)


def test_a_policy_without_a_moving_arm_is_refused():
    with pytest.raises(ValueError, match="no moving arm"):
        tas.Turns(str(ZOO / "turn-none"), 4.5, worlds=2, base="policy", after_s=0.5)


@pytest.mark.skipif(not (ZOO / "turn-widowx" / "policy.pt").is_file(), reason="no shipped turn-widowx policy")
def test_a_short_search_writes_its_history_plan_and_holdout(tmp_path):
    out, png = tmp_path / "s.json", tmp_path / "s.png"
    tas.main(["--folder", str(ZOO / "turn-widowx"), "--population", "4", "--phases", "1", "--generations", "2",
              "--knots", "2", "--window-s", "0.4", "--after-s", "0.6", "--holdout", "2", "--base", "frozen",
              "--out", str(out), "--plot", str(png)])
    r = json.loads(out.read_text())
    assert [h["generation"] for h in r["history"]] == [0, 1]
    assert torch.tensor(r["plan"]).shape == (2, 6)  # knots × the WidowX's 6 arm joints
    h = r["holdout"]
    assert h["zero_plan"]["episodes"] == h["best_plan"]["episodes"] == 2
    assert len(h["pushout_m"]["zero_plan"]) == 2 and all(p > 0 for p in h["pushout_m"]["zero_plan"])
    assert png.stat().st_size > 10_000


@pytest.mark.skipif(not (ZOO / "turn-widowx" / "policy.pt").is_file(), reason="no shipped turn-widowx policy")
def test_a_search_goes_on_from_an_earlier_plan_of_the_same_shape(tmp_path):
    earlier = tmp_path / "earlier.json"
    earlier.write_text(json.dumps({"plan": [[0.5] * 6, [-0.5] * 6]}))
    out = tmp_path / "s.json"
    common = ["--folder", str(ZOO / "turn-widowx"), "--population", "4", "--phases", "1", "--generations", "1",
              "--window-s", "0.4", "--after-s", "0.4", "--holdout", "0", "--init-std", "0.0", "--min-std", "0.0"]
    tas.main(common + ["--knots", "2", "--init-plan", str(earlier), "--out", str(out)])
    # with no spread every candidate is the earlier plan, so the elite mean is that plan
    assert torch.allclose(torch.tensor(json.loads(out.read_text())["plan"]), torch.tensor([[0.5] * 6, [-0.5] * 6]))
    with pytest.raises(ValueError, match=r"its plan is \(2, 6\)"):
        tas.main(common + ["--knots", "3", "--init-plan", str(earlier)])
