"""scripts/compare_balance_grids.py: two balance evaluations compared push by push (McNemar)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from envtools import load_script

REPO = Path(__file__).resolve().parents[1]
cg = load_script("compare_balance_grids")
COMPARE = REPO / "runs" / "zoo" / "compare"


def _write(folder: Path, impulses, survived, task="balance") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    grid = [{"impulse_Ns": list(map(float, j)), "survived": bool(s)} for j, s in zip(impulses, survived)]
    (folder / "metrics.json").write_text(json.dumps({"task": task, "grid": grid}))
    return folder


def test_counts_the_pushes_only_one_survived_per_subset(tmp_path):
    J = [[0, 60, 0], [0, -70, 0], [0, 0, 80], [0, 20, 0], [90, 0, 0]]  # level, level, up, small, level (fore-aft)
    a = cg.load_grid(_write(tmp_path / "a", J, [True, True, True, False, True]))
    b = cg.load_grid(_write(tmp_path / "b", J, [False, True, False, True, False]) / "metrics.json")
    whole, region, level = cg.compare(a, b)
    assert (whole["pushes"], whole["a"], whole["b"], whole["only_a"], whole["only_b"]) == (5, 4, 2, 3, 1)
    assert whole["p"] == pytest.approx(0.625)  # 2·P(X ≤ 1), X ~ Bin(4, 1/2)
    assert (region["pushes"], region["only_a"], region["only_b"]) == (4, 3, 0)  # 50-100 N·s: not the 20 N·s one
    assert (level["pushes"], level["a"], level["b"]) == (3, 3, 1)  # not the vertical one
    assert [r["subset"] for r in cg.compare(a, b, region_only=True)][0].startswith("training region")


def test_bad_inputs_name_what_is_wrong(tmp_path):
    J = [[0, 60, 0]]
    multi = tmp_path / "multi"
    _write(multi / "widowx", J, [True])
    with pytest.raises(FileNotFoundError, match="its checkpoints: widowx"):
        cg.load_grid(multi)
    with pytest.raises(ValueError, match="not a balance evaluation"):
        cg.load_grid(_write(tmp_path / "turn", J, [True], task="turn"))
    other = cg.load_grid(_write(tmp_path / "o", [[0, 70, 0]], [True]))
    with pytest.raises(ValueError, match="different grids"):
        cg.compare(cg.load_grid(multi / "widowx"), other)
    with pytest.raises(SystemExit, match="no metrics.json"):
        cg.main([str(tmp_path / "missing"), str(multi / "widowx")])


def test_the_shipped_walking_widowx_loses_pushes_with_its_arm_frozen(capsys):
    a, b = COMPARE / "balance_walking" / "widowx", COMPARE / "balance_walking_frozen_arm"
    whole = cg.compare(cg.load_grid(a), cg.load_grid(b))[0]
    assert whole["pushes"] == 337 and whole["a"] > whole["b"] and whole["only_a"] > whole["only_b"]
    assert np.isclose(whole["a"] / 337, 0.490, atol=0.001)  # README: 49.0 % (session 35's walker, shipped in session 37)
    cg.main([str(a), str(b)])
    assert "| whole grid | 337 |" in capsys.readouterr().out


def test_also_pools_pairs_push_by_push_and_names_a_mismatched_pair(tmp_path, capsys):
    J = [[0, 60, 0], [0, -70, 0], [0, 20, 0]]
    a0, b0 = _write(tmp_path / "a0", J, [True, False, True]), _write(tmp_path / "b0", J, [False, False, True])
    a1, b1 = _write(tmp_path / "a1", J, [True, True, True]), _write(tmp_path / "b1", J, [False, True, False])
    pooled = cg.compare(cg.pool([cg.load_grid(a0), cg.load_grid(a1)]), cg.pool([cg.load_grid(b0), cg.load_grid(b1)]))[0]
    assert (pooled["pushes"], pooled["a"], pooled["b"], pooled["only_a"], pooled["only_b"]) == (6, 5, 2, 3, 0)
    assert pooled["p"] == pytest.approx(0.25)  # 2·P(X = 0), X ~ Bin(3, 1/2)
    cg.main([str(a0), str(b0), "--also", str(a1), str(b1)])
    out = capsys.readouterr().out
    assert "(2 pairs pooled push by push)" in out and "| whole grid | 6 | 5 (83.3%) | 2 (33.3%) | 3 | 0 | 0.2500 |" in out
    other = _write(tmp_path / "other", [[0, 60, 0], [0, -70, 0], [0, 30, 0]], [True, True, True])
    with pytest.raises(SystemExit, match=r"a1 against .*other: the two evaluations cover different grids"):
        cg.main([str(a0), str(b0), "--also", str(a1), str(other)])
