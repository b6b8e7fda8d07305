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


def test_run_jobs_runs_every_command_and_reports_a_failure(tmp_path):
    """scripts/lib/run_jobs.sh (eval_zoo.sh's and judge_balance_round.sh's runner): every command runs, two at a
    time, each one's output in LOGS/<its out= path>.log, and one failure fails the whole after all have ended."""
    logs = tmp_path / "logs"
    script = (f". scripts/lib/run_jobs.sh; run_jobs t {logs} 2 'echo one out=a/1' 'echo two; exit 3 # out=a/2' "
              f"'echo three out=a/3'; echo status=$?")
    res = subprocess.run(["bash", "-c", script], cwd=REPO, capture_output=True, text=True)
    assert "status=1" in res.stdout and "[t] a job failed" in res.stdout
    assert sorted(p.name for p in logs.iterdir()) == ["a_1.log", "a_2.log", "a_3.log"]
    assert (logs / "a_3.log").read_text().strip() == "three out=a/3"
    ok = subprocess.run(["bash", "-c", f". scripts/lib/run_jobs.sh; run_jobs t {logs} 2 'true out=b'; echo status=$?"],
                        cwd=REPO, capture_output=True, text=True)
    assert "status=0" in ok.stdout


def test_judge_balance_round_evaluates_each_candidate_under_three_draws_and_pairs_them(tmp_path):
    """scripts/judge_balance_round.sh (DRY_RUN): one evaluation per candidate and seed, the walk profile of all,
    each candidate against the shipped policy of its robot over the three draws (make zoo-eval's folders, which
    exist), and the robots of one training seed against each other; it refuses without candidates or shipped
    evaluations."""
    import shutil

    cands = tmp_path / "s99"
    for robot in ("none", "widowx", "widowx-locked"):
        for k in (0, 1):
            (cands / f"balance-{robot}-seed{k}").mkdir(parents=True)
            shutil.copy(REPO / "runs/zoo" / f"balance-{robot}" / "policy.pt", cands / f"balance-{robot}-seed{k}")
    out = tmp_path / "out"
    res = subprocess.run(["bash", "scripts/judge_balance_round.sh", str(cands), str(out)], cwd=REPO,
                         env={**os.environ, "DRY_RUN": "1"}, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    lines = res.stdout.splitlines()
    evals = [ln for ln in lines if "mode=eval" in ln]
    assert len(evals) == 18 and len({ln.split("out=")[1] for ln in evals}) == 18
    assert sum("balance_walk_profile.py" in ln for ln in lines) == 1
    compares = [ln.split()[2:] for ln in lines if "compare_balance_grids.py" in ln]
    assert len(compares) == 6 + 6  # six against their start; per training seed widowx/none, locked/widowx, locked/none
    outs = {ln.split("out=")[1] for ln in evals}
    for args in compares:
        paths = [a for a in args if a != "--also"]
        assert len(paths) == 6  # three draws, two sides
        for p in paths:
            assert p in outs or (REPO / p / "metrics.json").is_file(), p
    against_start = [a for a in compares if "runs/zoo/compare/balance_walking/widowx-locked" in a]
    assert len(against_start) == 2 and all("runs/zoo/compare/balance_walking_seed2/widowx-locked" in a for a in against_start)
    trunk = subprocess.run(["bash", "scripts/judge_balance_round.sh", str(cands), str(out)], cwd=REPO,
                           env={**os.environ, "DRY_RUN": "1", "FALL_RULE": "trunk", "WALK_PROFILE": "0"},
                           capture_output=True, text=True)
    assert trunk.returncode == 0, trunk.stderr
    trunk_lines = trunk.stdout.splitlines()
    trunk_evals = [ln for ln in trunk_lines if "mode=eval" in ln]
    assert len(trunk_evals) == 18 and all("task.terminations.body_contact.fn=trunk_ground_contact" in ln for ln in trunk_evals)
    assert not any("trunk_ground_contact" in ln for ln in evals)
    assert not any("balance_walk_profile.py" in ln for ln in trunk_lines)  # WALK_PROFILE=0: the walk judged once
    trunk_compares = [ln.split()[2:] for ln in trunk_lines if "compare_balance_grids.py" in ln]
    shipped_sides = {p for args in trunk_compares for p in args if p.startswith("runs/zoo/")}
    assert len(shipped_sides) == 9  # three robots, three draws, all under the trunk rule
    assert all("/balance_walking_trunk_fall" in p and (REPO / p / "metrics.json").is_file() for p in shipped_sides)
    bad = subprocess.run(["bash", "scripts/judge_balance_round.sh", str(cands)], cwd=REPO,
                         env={**os.environ, "DRY_RUN": "1", "FALL_RULE": "thigh"}, capture_output=True, text=True)
    assert bad.returncode == 2 and "FALL_RULE=thigh" in bad.stderr
    empty = tmp_path / "empty"
    empty.mkdir()
    res = subprocess.run(["bash", "scripts/judge_balance_round.sh", str(empty)], cwd=REPO,
                         env={**os.environ, "DRY_RUN": "1"}, capture_output=True, text=True)
    assert res.returncode == 2 and "no balance-*/policy.pt" in res.stderr
    res = subprocess.run(["bash", "scripts/judge_balance_round.sh", str(cands)], cwd=REPO,
                         env={**os.environ, "DRY_RUN": "1", "ZOO": str(tmp_path / "nozoo")}, capture_output=True, text=True)
    assert res.returncode == 2 and "no shipped evaluation" in res.stderr


def test_shipped_comparisons_pairs_every_pulse_over_three_draws_and_against_the_old_walkers():
    """scripts/shipped_comparisons.sh: for each pulse the robots against each other and each robot against its old
    walker, pooled over three draws, then the spread, held and frozen evaluations; run on make zoo-eval's folder
    against itself, every old-against-new test finds no push that only one side survived."""
    compare = "runs/zoo/compare"
    dry = subprocess.run(["bash", "scripts/shipped_comparisons.sh", compare, compare, "old", "new"], cwd=REPO,
                         env={**os.environ, "DRY_RUN": "1"}, capture_output=True, text=True)
    assert dry.returncode == 0, dry.stderr
    cmds = dry.stdout.splitlines()
    assert len(cmds) == 3 * 6 + 2 + 3 + 2
    for cmd in cmds:
        paths = [a for a in cmd.split()[2:] if a != "--also"]
        assert len(paths) in (2, 6), cmd
        for p in paths:
            assert (REPO / p / "metrics.json").is_file(), p
    res = subprocess.run(["bash", "scripts/shipped_comparisons.sh", compare, compare, "old", "new"], cwd=REPO,
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    sections = res.stdout.split("\n### ")[1:]
    assert len(sections) == len(cmds)
    against_old = [s for s in sections if "old shipped (A) against new (B)" in s]
    assert len(against_old) == 9 + 3  # three pulses over three draws; the spread push times, one draw
    for s in against_old:
        whole = next(ln for ln in s.splitlines() if ln.startswith("| whole grid"))
        cells = [c.strip() for c in whole.strip("|").split("|")]
        pushes = "337" if "spread" in s.splitlines()[0] else "1011"
        assert cells[1] == pushes and cells[4] == cells[5] == "0" and cells[2] == cells[3], whole


def test_fall_rule_comparisons_find_no_push_lost_only_under_the_trunk_rule():
    """scripts/fall_rule_comparisons.sh on the shipped walking evaluations: each robot under the task's fall rule
    against the trunk rule over three draws (1011 pushes), then the robots against each other under the trunk rule.
    The trunk rule is narrower and the worlds are the same until a first contact, so no push survived under the
    task's rule is lost under it (only-A = 0); on the shipped walkers B survives more (session 38: +91 to +142)."""
    compare = "runs/zoo/compare"
    dry = subprocess.run(["bash", "scripts/fall_rule_comparisons.sh", compare], cwd=REPO,
                         env={**os.environ, "DRY_RUN": "1"}, capture_output=True, text=True)
    assert dry.returncode == 0, dry.stderr
    cmds = dry.stdout.splitlines()
    assert len(cmds) == 6
    res = subprocess.run(["bash", "scripts/fall_rule_comparisons.sh", compare], cwd=REPO, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    sections = res.stdout.split("\n### ")[1:]
    assert len(sections) == 6
    rule = [s for s in sections if "the task's fall rule (A) against the trunk rule (B)" in s]
    assert len(rule) == 3
    for s in rule:
        whole = next(ln for ln in s.splitlines() if ln.startswith("| whole grid"))
        cells = [c.strip() for c in whole.strip("|").split("|")]
        assert cells[1] == "1011" and cells[4] == "0" and int(cells[3].split()[0]) > int(cells[2].split()[0]), whole
