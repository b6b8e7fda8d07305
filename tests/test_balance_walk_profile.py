"""scripts/balance_walk_profile.py: the walked speed per commanded speed, without a push."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "scripts"))
import balance_walk_profile as wp  # noqa: E402


def test_walked_speeds_take_the_half_second_before_each_time_and_drop_a_fallen_world():
    t = np.arange(0, 3.01, 0.02)
    xy = np.stack([1.5 * t, np.zeros_like(t)], axis=1)  # 1.5 m/s straight ahead
    assert wp.walked_speeds(t, xy, None, [1.0, 2.5]) == pytest.approx([1.5, 1.5])
    xy[t > 2.0, 0] = 3.0  # stops at 2 s: over 2.0-2.5 s it walked nothing
    assert wp.walked_speeds(t, xy, None, [2.5])[0] == pytest.approx(0.0, abs=1e-9)
    out = wp.walked_speeds(t, xy, 2.2, [1.0, 2.5])  # fell at 2.2 s: the 2.5 s speed is not a walk
    assert out[0] == pytest.approx(1.5) and np.isnan(out[1])


def test_summarise_reports_medians_over_the_worlds_that_stood_and_counts_the_falls():
    speeds = np.array([[[0.1], [0.3], [np.nan]], [[1.9], [2.1], [2.0]]])  # [S=2, W=3, A=1]
    fell = np.array([[False, False, True], [False, False, False]])
    rows = wp.summarise(speeds, fell, [1.0, 2.0], [2.5])["rows"]
    assert rows[0]["fell"] == 1 and rows[0]["walked_2.5s"]["median"] == pytest.approx(0.2)
    assert rows[1]["fell"] == 0 and rows[1]["walked_2.5s"]["median"] == pytest.approx(2.0)
    assert "| x | 1 | 0.20 | 1 of 3 |" in wp.table([{"at_s": [2.5], "rows": rows}], ["x"])


def test_a_shipped_walking_policy_walks_faster_when_commanded_faster(tmp_path):
    out = tmp_path / "p.json"
    wp.main([str(REPO / "runs/zoo/balance-widowx"), "--speeds", "0.5", "2.0", "--worlds", "2", "--at-s", "1.5",
             "--out", str(out), "--plot", str(tmp_path / "p.png")])
    rows = json.loads(out.read_text())["results"][0]["rows"]
    slow, fast = (r["walked_1.5s"]["median"] for r in rows)
    assert rows[0]["fell"] == rows[1]["fell"] == 0
    assert 0.2 < slow < 0.8 and 1.4 < fast < 2.2  # shipped (session 35's): 0.34 / 1.89 m/s at 0.5 / 2 m/s after 4.5 s (balance_walk_profile.py, 16 worlds)
    assert (tmp_path / "p.png").stat().st_size > 10_000
    wp.main(["--from-json", str(out), "--plot", str(tmp_path / "q.png"), "--panels", "widowx"])  # again from the file
    assert (tmp_path / "q.png").stat().st_size > 10_000
    with pytest.raises(ValueError, match="no profile's label holds it"):
        wp.main(["--from-json", str(out), "--plot", str(tmp_path / "r.png"), "--panels", "viperx"])


def test_a_policy_of_another_task_is_refused():
    with pytest.raises(ValueError, match="not a balance policy"):
        wp.measure(REPO / "runs/zoo/turn-none", [1.0], 1, [1.0])
