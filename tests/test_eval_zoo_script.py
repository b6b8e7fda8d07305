"""scripts/eval_zoo.sh (make zoo-eval): it regenerates every shipped evaluation, and only from shipped policies."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
ZOO = REPO / "runs" / "zoo"


def test_eval_zoo_covers_every_shipped_evaluation():
    env = {**os.environ, "DRY_RUN": "1", "PY": sys.executable}
    res = subprocess.run(["bash", "scripts/eval_zoo.sh"], cwd=REPO, env=env, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    lines = res.stdout.splitlines()
    outs = [re.search(r"out=(\S+)$", ln).group(1) for ln in lines]
    assert len(outs) == len(set(outs))  # each evaluation writes its own folder
    shipped = {f"runs/zoo/compare/{p.name}" for p in (ZOO / "compare").iterdir() if p.is_dir()}
    shipped |= {f"runs/zoo/{p.name}/eval" for p in ZOO.iterdir() if p.is_dir() and p.name != "compare"}
    assert shipped == set(outs)  # nothing shipped that the script does not make, and the reverse
    for ln in lines:
        ckpts = re.search(r"checkpoint=\[?([^\] ]+)\]?", ln).group(1).split(",")
        assert all((REPO / c / "policy.pt").is_file() for c in ckpts), ln
        if "task=turn" in ln:
            assert "stage=2" in ln  # the shipped turn policies are of stage 2 (their manifests)


def test_eval_zoo_evaluates_a_candidate_zoo_elsewhere(tmp_path):
    """ZOO=DIR: every evaluation reads and writes under DIR, none under runs/zoo (candidates first)."""
    cand = tmp_path / "zoo_new"
    src = ZOO / "aerial-none"
    (cand / "aerial-none").mkdir(parents=True)
    for name in ("manifest.json", "config.yaml"):
        (cand / "aerial-none" / name).write_bytes((src / name).read_bytes())
    env = {**os.environ, "DRY_RUN": "1", "PY": sys.executable, "ZOO": str(cand)}
    res = subprocess.run(["bash", "scripts/eval_zoo.sh"], cwd=REPO, env=env, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    lines = res.stdout.splitlines()
    assert lines and not any("runs/zoo" in ln for ln in lines)
    assert f"checkpoint={cand}/aerial-none out={cand}/aerial-none/eval" in res.stdout
    assert f"out={cand}/compare/aerial" in res.stdout
    assert f"+eval.aerial.angles_deg=[45,60,75,90] out={cand}/compare/aerial_eased" in res.stdout
    assert f"+eval.aerial.angles_deg=[90,97.5,105,112.5,120] out={cand}/compare/aerial_dense" in res.stdout
