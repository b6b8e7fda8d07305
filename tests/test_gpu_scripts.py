"""The GPU round scripts (scripts/gpu/): packing runs for the trip back, unpacking them on a fresh
machine, and resuming every job whose run folder exists. No GPU: `timeout` (which launches each
training) is replaced by a stub that records its command line."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tarfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def _fake_run(root: Path, task: str, robot: str, stage: int) -> Path:
    run = root / task / robot / f"stage{stage}" / "20260101-000000-seed0"
    run.mkdir(parents=True)
    (run / "manifest.json").write_text(json.dumps({"checkpoint": "model_5.pt", "iterations_done": 5, "status": "paused"}))
    (run / "config.yaml").write_text("seed: 0\n")
    for name in ("model_0.pt", "model_5.pt", "events.out.tfevents.1.host"):
        (run / name).write_bytes(b"x" * 16)
    return run


def _pack(src: Path, out: Path) -> None:
    subprocess.run([sys.executable, str(REPO / "scripts/gpu/pack_runs.py"), str(src), str(out)], check=True,
                   capture_output=True, text=True)


def _round_env(tmp_path: Path) -> dict:
    """The environment of a stubbed round: `timeout` records its command line in calls.txt instead of
    training; RUN_ROOT is tmp_path/runs, UNPACK tmp_path/carried, OUT tmp_path/out."""
    stub = tmp_path / "bin"
    stub.mkdir()
    (stub / "timeout").write_text('#!/usr/bin/env bash\necho "$@" >> "$STUB_LOG"\n')
    (stub / "timeout").chmod(0o755)
    (tmp_path / "runs").mkdir()
    return {**os.environ, "PATH": f"{stub}:{Path(sys.executable).parent}:{os.environ['PATH']}",
            "OUT": str(tmp_path / "out"), "RUN_ROOT": str(tmp_path / "runs"), "UNPACK": str(tmp_path / "carried"),
            "BUDGET": "60", "STARTUP": "30", "NUM_ENVS": "64", "STUB_LOG": str(tmp_path / "calls.txt")}


def test_pack_runs_keeps_what_resume_needs(tmp_path):
    _fake_run(tmp_path / "runs", "turn", "none", 2)
    _pack(tmp_path / "runs", tmp_path / "out")
    with tarfile.open(tmp_path / "out" / "run-turn-none-stage2.tgz") as tar:
        names = {Path(n).name for n in tar.getnames()}
    assert names == {"manifest.json", "config.yaml", "model_5.pt", "events.out.tfevents.1.host"}  # not model_0


def test_train_round_unpacks_resumes_and_packs(tmp_path):
    _fake_run(tmp_path / "src", "turn", "none", 2)
    _pack(tmp_path / "src", tmp_path / "carried")
    env = _round_env(tmp_path)
    res = subprocess.run(["bash", str(REPO / "scripts/gpu/train_round.sh"), "turn:none:2:10",
                          "aerial:viperx:1:10:agent.a=1,agent.c=[1e-6,0.5],agent.b=2,c.g={term:x,min:0.8}"], cwd=REPO, env=env, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert "[round] unpacked" in res.stdout
    assert "turn/none/stage2 iterations=10 resume=true" in res.stdout  # its folder came in the carried tgz
    assert "aerial/viperx/stage1 iterations=10 resume=false" in res.stdout
    calls = (tmp_path / "calls.txt").read_text().splitlines()
    aerial = next(c for c in calls if "task=aerial" in c)
    assert aerial.startswith("-s INT -k 30 90 python -m tailwarp")  # BUDGET + STARTUP backstop, a kill 30 s later
    deadline = int(next(a for a in aerial.split() if a.startswith("time_deadline_unix=")).split("=")[1])
    assert 0 < deadline - time.time() <= 60 + 30 - 40  # BUDGET + STARTUP - MARGIN from the round's start
    assert "time_budget_s=60" in aerial and "agent.a=1 agent.c=[1e-6,0.5] agent.b=2 c.g={term:x,min:0.8}" in aerial and "num_envs=64" in aerial
    out = sorted(p.name for p in (tmp_path / "out").iterdir())
    assert out == ["logs.tgz", "run-turn-none-stage2.tgz"]  # the stub trained nothing new for aerial


def test_train_round_refuses_a_job_split_by_brace_expansion(tmp_path):
    # unquoted, bash turns 'turn:none:2:10:c.g={term:x,min:0.8}' into two jobs for one run folder
    split = subprocess.run(["bash", "-c", "printf '%s\\n' turn:none:2:10:c.g={term:x,min:0.8}"], capture_output=True,
                           text=True).stdout.split()
    assert len(split) == 2
    env = {**os.environ, "OUT": str(tmp_path / "out"), "RUN_ROOT": str(tmp_path / "runs")}
    res = subprocess.run(["bash", str(REPO / "scripts/gpu/train_round.sh"), *split], cwd=REPO, env=env,
                         capture_output=True, text=True)
    assert res.returncode == 2
    assert "two jobs for turn/none/stage2" in res.stderr and "Quote" in res.stderr
    assert not (tmp_path / "runs").exists()  # nothing launched


def test_train_round_runs_a_variant_in_its_own_run_root(tmp_path):
    # two jobs for aerial/viperx/stage1: the plain one in RUN_ROOT, a variant in runs_b next to it
    _fake_run(tmp_path / "src_b", "aerial", "viperx", 1)
    subprocess.run([sys.executable, str(REPO / "scripts/gpu/pack_runs.py"), str(tmp_path / "src_b"), str(tmp_path / "carried"),
                    "--tag", "runs_b"], check=True, capture_output=True, text=True)
    assert (tmp_path / "carried" / "run-aerial-viperx-stage1--runs_b.tgz").is_file()
    env = _round_env(tmp_path)
    res = subprocess.run(["bash", str(REPO / "scripts/gpu/train_round.sh"), "aerial:viperx:1:10:agent.a=1",
                          "aerial:viperx:1:10:run_root=runs_b,experiment=x"], cwd=REPO, env=env, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "runs_b" / "aerial" / "viperx" / "stage1" / "20260101-000000-seed0" / "manifest.json").is_file()
    assert "aerial/viperx/stage1 iterations=10 resume=false" in res.stdout
    assert "aerial/viperx/stage1--runs_b iterations=10 resume=true" in res.stdout
    calls = (tmp_path / "calls.txt").read_text().splitlines()
    variant = next(c for c in calls if "experiment=x" in c)
    assert f"run_root={tmp_path / 'runs_b'} " in variant and "run_root=runs_b" not in variant
    plain = next(c for c in calls if "agent.a=1" in c)
    assert f"run_root={tmp_path / 'runs'} " in plain
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["logs.tgz", "run-aerial-viperx-stage1--runs_b.tgz"]
    # a path is refused before anything runs
    res = subprocess.run(["bash", str(REPO / "scripts/gpu/train_round.sh"), "aerial:viperx:1:10:run_root=a/b"], cwd=REPO,
                         env=env, capture_output=True, text=True)
    assert res.returncode == 2 and "plain folder name" in res.stderr
    # a name the device would not keep between calls is refused too, and runs_* is git-ignored
    res = subprocess.run(["bash", str(REPO / "scripts/gpu/train_round.sh"), "aerial:viperx:1:10:run_root=drop"], cwd=REPO,
                         env=env, capture_output=True, text=True)
    assert res.returncode == 2 and "runs_<something>" in res.stderr
    if (REPO / ".git").exists():
        assert subprocess.run(["git", "check-ignore", "-q", "runs_drop/aerial"], cwd=REPO).returncode == 0


def test_train_round_gives_a_locked_arm_job_its_own_run_folder(tmp_path):
    # robot.arm_locked=true trains in <task>/<robot>-locked/ (tailwarp.config.robot_label): the job must
    # resume that folder, not the arm robot's, and may run beside the arm robot's job in one run root
    _fake_run(tmp_path / "src", "balance", "widowx", 1)
    _fake_run(tmp_path / "src", "balance", "widowx-locked", 1)
    _pack(tmp_path / "src", tmp_path / "carried")
    assert (tmp_path / "carried" / "run-balance-widowx-locked-stage1.tgz").is_file()
    env = _round_env(tmp_path)
    res = subprocess.run(["bash", str(REPO / "scripts/gpu/train_round.sh"), "balance:widowx:1:10:agent.a=1",
                          "balance:widowx:1:10:robot.arm_locked=true,init_from=zoo/b,agent.a=2",
                          "turn:widowx:1:10:robot.arm_locked=True,init_from=zoo/t"],
                         cwd=REPO, env=env, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert "balance/widowx/stage1 iterations=10 resume=true" in res.stdout
    assert "balance/widowx-locked/stage1 iterations=10 resume=true" in res.stdout
    assert "turn/widowx-locked/stage1 iterations=10 resume=false" in res.stdout  # no folder for it yet
    calls = (tmp_path / "calls.txt").read_text().splitlines()
    locked = next(c for c in calls if "agent.a=2" in c)
    assert "robot=widowx " in locked and "robot.arm_locked=true" in locked and "resume=true" in locked
    # the resumed job's init_from is dropped (tailwarp refuses it with resume), the new run's is kept
    assert "init_from" not in locked and "resuming: init_from=zoo/b dropped" in res.stderr
    assert "init_from=zoo/t" in next(c for c in calls if "task=turn" in c)
    logs = {Path(n).name for n in tarfile.open(tmp_path / "out" / "logs.tgz").getnames()}
    assert {"balance-widowx-s1.log", "balance-widowx-locked-s1.log"} <= logs  # one log each
    # a second locked job for the same folder is refused like any other duplicate
    res = subprocess.run(["bash", str(REPO / "scripts/gpu/train_round.sh"), "balance:widowx:1:10:robot.arm_locked=true",
                          "balance:widowx:1:10:robot.arm_locked=true,agent.a=3"], cwd=REPO, env=env, capture_output=True, text=True)
    assert res.returncode == 2 and "two jobs for balance/widowx-locked/stage1" in res.stderr
    # so is a second seed in the same run root (session 26): the error says how to run it beside the first
    res = subprocess.run(["bash", str(REPO / "scripts/gpu/train_round.sh"), "balance:none:1:10:seed=0",
                          "balance:none:1:10:seed=1"], cwd=REPO, env=env, capture_output=True, text=True)
    assert res.returncode == 2 and "two jobs for balance/none/stage1" in res.stderr and "own run_root=runs_<name>" in res.stderr


def test_train_round_bundles_more_than_seven_packs_and_unpacks_the_bundles(tmp_path):
    # $OUT brings back 8 files at most: eight packs and the logs would lose one
    combos = [(t, r, k) for t in ("turn", "balance") for r in ("none", "widowx") for k in (1, 2)]
    env = _round_env(tmp_path)
    for task, robot, stage in combos:
        _fake_run(tmp_path / "runs", task, robot, stage)
    res = subprocess.run(["bash", str(REPO / "scripts/gpu/train_round.sh")], cwd=REPO, env=env, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    out = sorted(p.name for p in (tmp_path / "out").iterdir())
    assert out == ["logs.tgz", "packs_0.tar", "packs_1.tar", "packs_2.tar"]
    # a fresh machine: the bundles unpack into the run root, and the job resumes its run
    fresh = tmp_path / "fresh"
    env2 = {**env, "OUT": str(fresh / "out"), "RUN_ROOT": str(fresh / "runs"), "UNPACK": str(tmp_path / "out")}
    res = subprocess.run(["bash", str(REPO / "scripts/gpu/train_round.sh"), "balance:widowx:2:10"], cwd=REPO, env=env2,
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert res.stdout.count("[round] unpacked") == 8
    assert "balance/widowx/stage2 iterations=10 resume=true" in res.stdout
    assert all((fresh / "runs" / t / r / f"stage{k}").is_dir() for t, r, k in combos)


def test_pack_runs_brings_the_other_checkpoints_as_policies_within_the_size_limit(tmp_path):
    import torch

    from tailwarp.checkpoints import load_checkpoint, save_checkpoint

    run = _fake_run(tmp_path / "runs", "balance", "widowx", 1)
    (run / "model_5.pt").unlink()
    for it in (0, 2, 4, 5):
        save_checkpoint(run / f"model_{it}.pt", {"actor_state_dict": {"w": torch.ones(64, 64) * it},
                                                 "critic_state_dict": {"w": torch.zeros(64, 64)},
                                                 "optimizer_state_dict": {"m": torch.zeros(256, 256)}, "iter": it, "infos": {}})
    (run / "model_3.pt").write_bytes(b"not a checkpoint")  # skipped with a message, the pack still made
    res = subprocess.run([sys.executable, str(REPO / "scripts/gpu/pack_runs.py"), str(tmp_path / "runs"), str(tmp_path / "out"),
                          "--policies"], check=True, capture_output=True, text=True)
    assert "model_3.pt: not packed as a policy" in res.stdout and "2 more checkpoints as policies" in res.stdout
    with tarfile.open(tmp_path / "out" / "run-balance-widowx-stage1.tgz") as tar:
        names = {n.split("seed0/", 1)[1] for n in tar.getnames()}
        tar.extractall(tmp_path / "back", filter="data")
    assert names == {"manifest.json", "config.yaml", "model_5.pt", "events.out.tfevents.1.host",
                     "policies/config.yaml", "policies/model_4.pt", "policies/model_2.pt"}  # not the untrained model_0
    back = tmp_path / "back" / run.relative_to(tmp_path / "runs")
    small = load_checkpoint(back / "policies" / "model_4.pt")
    assert set(small) == {"actor_state_dict", "critic_state_dict", "iter", "infos"} and small["iter"] == 4
    assert torch.equal(small["actor_state_dict"]["w"], torch.full((64, 64), 4.0))
    assert "optimizer_state_dict" in load_checkpoint(back / "model_5.pt")  # the latest stays resumable
    # a limit that leaves room for one policy: the newest comes
    res = subprocess.run([sys.executable, str(REPO / "scripts/gpu/pack_runs.py"), str(tmp_path / "runs"), str(tmp_path / "out2"),
                          "--policies"], check=True, capture_output=True, text=True, env={**os.environ, "MAX_MB": "0.33"})
    with tarfile.open(tmp_path / "out2" / "run-balance-widowx-stage1.tgz") as tar:
        assert {n.rsplit("/", 1)[1] for n in tar.getnames() if "/policies/model_" in n} == {"model_4.pt"}


def test_train_round_shares_the_64_mib_trip_back_between_its_packs(tmp_path):
    """Each pack's policies fill it up to an equal share of 60 MB (at most 15): six packs of ~13 MB were
    76 MB in session 19, over the 64 MiB that $OUT brings back, and one pack stayed on the machine."""
    env = _round_env(tmp_path)
    for robot in ("none", "widowx"):
        for task in ("turn", "balance", "aerial"):
            _fake_run(tmp_path / "runs", task, robot, 2)
    res = subprocess.run(["bash", str(REPO / "scripts/gpu/train_round.sh")], cwd=REPO, env=env, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert "[round] packing 6 run folders, each pack up to 10.0 MB" in res.stdout
    few = tmp_path / "few"
    few.mkdir()
    env2 = {**_round_env(few)}
    _fake_run(few / "runs", "turn", "none", 2)
    res = subprocess.run(["bash", str(REPO / "scripts/gpu/train_round.sh")], cwd=REPO, env=env2, capture_output=True, text=True)
    assert "[round] packing 1 run folders, each pack up to 15.0 MB" in res.stdout, res.stdout


def test_balance_sharp_round_starts_six_runs_from_the_shipped_policies(tmp_path, compose_cfg):
    # scripts/gpu/rounds/balance_sharp.sh is the Plan's next round, tracked so a new checkout has it: its
    # jobs must name starts that ship in runs/zoo, give each seed its own run root, and compose as configs
    import tailwarp.config as tc

    env = _round_env(tmp_path)
    res = subprocess.run(["bash", str(REPO / "scripts/gpu/rounds/balance_sharp.sh")], cwd=REPO, env=env,
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    calls = (tmp_path / "calls.txt").read_text().splitlines()
    assert len(calls) == 6
    seen = set()
    for call in calls:
        args = call.split()[call.split().index("tailwarp") + 1:]
        opts = dict(a.split("=", 1) for a in args)
        assert opts["experiment"] == "balance_sharp_walk" and opts["init_curriculum"] == "checkpoint"
        assert (REPO / opts["init_from"] / "policy.pt").is_file() and opts["resume"] == "false"
        root = Path(opts["run_root"]).name
        assert root == {"0": "runs_balsharp", "1": "runs_balsharp_b"}[opts["seed"]]
        seen.add((opts["robot"], opts.get("robot.arm_locked", "false"), opts["seed"]))
        keep = [a for a in args if not a.startswith(("run_root=", "time_deadline_unix=", "resume=", "device="))]
        tc.validate_config(compose_cfg(*keep))  # every override is a real key with a valid value
    assert seen == {("none", "false", "0"), ("widowx", "false", "0"), ("widowx", "true", "0"),
                    ("none", "false", "1"), ("widowx", "false", "1"), ("widowx", "true", "1")}
    # without its starts the round refuses before anything runs
    env["STUB_LOG"] = str(tmp_path / "calls2.txt")
    res = subprocess.run(["bash", str(REPO / "scripts/gpu/rounds/balance_sharp.sh")], cwd=REPO,
                         env={**env, "ZOO": str(tmp_path / "nozoo")}, capture_output=True, text=True)
    assert res.returncode == 2 and "shipped policy (ZOO=" in res.stderr and "balance-none" in res.stderr
    assert not (tmp_path / "calls2.txt").exists()
    # EXTRA adds overrides to every job
    env["STUB_LOG"] = str(tmp_path / "calls3.txt")
    extra = "agent=ppo_fast,agent.algorithm.learning_rate=0.0005"  # the Plan's preset, a group, with a key after it
    res = subprocess.run(["bash", str(REPO / "scripts/gpu/rounds/balance_sharp.sh")], cwd=REPO,
                         env={**env, "EXTRA": extra}, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    calls = (tmp_path / "calls3.txt").read_text().splitlines()
    assert len(calls) == 6
    for call in calls:
        args = call.split()[call.split().index("tailwarp") + 1:]
        assert set(extra.split(",")) <= set(args)
        keep = [a for a in args if not a.startswith(("run_root=", "time_deadline_unix=", "resume=", "device="))]
        cfg = compose_cfg(*keep)
        tc.validate_config(cfg)
        assert cfg.agent.algorithm.class_name == "tailwarp.ppo_graphed:GraphedPPO"  # the experiment keeps the preset
        assert cfg.agent.actor.distribution_cfg.class_name == "tailwarp.distributions:SyncFreeGaussian"
        assert cfg.agent.algorithm.learning_rate == 0.0005
    # CANDIDATES: each seed trains on from its own candidate of an earlier round (keep_round.py's folder names)
    cands = tmp_path / "cands"
    for r in ("none", "widowx", "widowx-locked"):
        for k in (0, 1):
            (cands / f"balance-{r}-seed{k}").mkdir(parents=True)
            (cands / f"balance-{r}-seed{k}" / "manifest.json").write_text("{}")
    env["STUB_LOG"] = str(tmp_path / "calls4.txt")
    res = subprocess.run(["bash", str(REPO / "scripts/gpu/rounds/balance_sharp.sh")], cwd=REPO,
                         env={**env, "CANDIDATES": str(cands)}, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    starts = set()
    for call in (tmp_path / "calls4.txt").read_text().splitlines():
        opts = dict(a.split("=", 1) for a in call.split()[call.split().index("tailwarp") + 1:])
        robot = opts["robot"] + ("-locked" if opts.get("robot.arm_locked") == "true" else "")
        assert opts["init_from"] == str(cands / f"balance-{robot}-seed{opts['seed']}")
        starts.add(opts["init_from"])
    assert len(starts) == 6
    # CANDIDATES_<robot>: that robot's seeds start from another round's folder, the others from CANDIDATES
    other = tmp_path / "other"
    for k in (0, 1):
        (other / f"balance-none-seed{k}").mkdir(parents=True)
        (other / f"balance-none-seed{k}" / "manifest.json").write_text("{}")
    env["STUB_LOG"] = str(tmp_path / "calls6.txt")
    res = subprocess.run(["bash", str(REPO / "scripts/gpu/rounds/balance_sharp.sh")], cwd=REPO,
                         env={**env, "CANDIDATES": str(cands), "CANDIDATES_none": str(other)}, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    for call in (tmp_path / "calls6.txt").read_text().splitlines():
        opts = dict(a.split("=", 1) for a in call.split()[call.split().index("tailwarp") + 1:])
        robot = opts["robot"] + ("-locked" if opts.get("robot.arm_locked") == "true" else "")
        assert opts["init_from"] == str((other if robot == "none" else cands) / f"balance-{robot}-seed{opts['seed']}")
    env["STUB_LOG"] = str(tmp_path / "calls7.txt")
    res = subprocess.run(["bash", str(REPO / "scripts/gpu/rounds/balance_sharp.sh")], cwd=REPO,
                         env={**env, "CANDIDATES": str(cands), "CANDIDATES_widowx_locked": str(other)},
                         capture_output=True, text=True)
    assert res.returncode == 2 and "CANDIDATES_widowx_locked=" in res.stderr and "balance-widowx-locked-seed0" in res.stderr
    assert not (tmp_path / "calls7.txt").exists()
    # SEEDS=0: the three seed-0 jobs alone, in seed 0's run root; a seed other than 0 or 1 is refused
    env["STUB_LOG"] = str(tmp_path / "calls8.txt")
    res = subprocess.run(["bash", str(REPO / "scripts/gpu/rounds/balance_sharp.sh")], cwd=REPO,
                         env={**env, "CANDIDATES": str(cands), "SEEDS": "0"}, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    calls = (tmp_path / "calls8.txt").read_text().splitlines()
    robots = set()
    for call in calls:
        opts = dict(a.split("=", 1) for a in call.split()[call.split().index("tailwarp") + 1:])
        assert opts["seed"] == "0" and Path(opts["run_root"]).name == "runs_balsharp"
        robots.add(opts["robot"] + ("-locked" if opts.get("robot.arm_locked") == "true" else ""))
    assert len(calls) == 3 and robots == {"none", "widowx", "widowx-locked"}
    env["STUB_LOG"] = str(tmp_path / "calls9.txt")
    res = subprocess.run(["bash", str(REPO / "scripts/gpu/rounds/balance_sharp.sh")], cwd=REPO,
                         env={**env, "CANDIDATES": str(cands), "SEEDS": "0 2"}, capture_output=True, text=True)
    assert res.returncode == 2 and "SEEDS takes 0 and/or 1" in res.stderr and "'2'" in res.stderr
    assert not (tmp_path / "calls9.txt").exists()
    # a round missing one candidate refuses before anything runs
    (cands / "balance-widowx-seed1" / "manifest.json").unlink()
    env["STUB_LOG"] = str(tmp_path / "calls5.txt")
    res = subprocess.run(["bash", str(REPO / "scripts/gpu/rounds/balance_sharp.sh")], cwd=REPO,
                         env={**env, "CANDIDATES": str(cands)}, capture_output=True, text=True)
    assert res.returncode == 2 and "balance-widowx-seed1" in res.stderr and "candidate (CANDIDATES=" in res.stderr
    assert not (tmp_path / "calls5.txt").exists()


def _bench_stub_env(tmp_path):
    """An environment for scripts/gpu/bench_physics_options.sh whose `python -m` records its command line
    and writes a bench result (physics/s = 1000 × the call's number), without a simulator."""
    stub = tmp_path / "bin"
    stub.mkdir()
    (stub / "python").write_text(
        '#!/usr/bin/env bash\nif [ "$1" = "-m" ]; then echo "$@" >> "$STUB_LOG"; out=""\n'
        'for a in "$@"; do case $a in out=*) out=${a#out=};; esac; done\n'
        'n=$(wc -l < "$STUB_LOG")\n'
        'echo "{\\"physics_steps_per_s\\": $((n * 1000)), \\"env_steps_per_s\\": 10, \\"env_step_ms\\": 2.0,'
        ' \\"step_breakdown_ms\\": {\\"physics\\": 1.5}, \\"train_steps_per_s\\": $((n * 100)),'
        ' \\"train_iteration_s\\": {\\"collect_s\\": 0.3, \\"learn_s\\": 0.1}}" > "$out"; else exec ' + sys.executable + ' "$@"; fi\n')
    (stub / "python").chmod(0o755)
    return {**os.environ, "PATH": f"{stub}:{os.environ['PATH']}", "OUT": str(tmp_path / "out"),
            "STUB_LOG": str(tmp_path / "calls.txt"), "DEVICE": "cpu", "NUM_ENVS": "8"}


def test_bench_physics_options_benches_each_option_on_a_model_that_has_it(tmp_path, compose_cfg):
    # scripts/gpu/bench_physics_options.sh: one `mode=bench` per physics option; `python` is stubbed to record
    # its command line and write a result, so the table it prints is checked without a simulator. Each job's
    # overrides must compose and change the built model as named (a wrong key would bench the defaults).
    import numpy as np

    import tailwarp.config as tc
    from tailwarp.robots import build_robot

    env = {**_bench_stub_env(tmp_path), "JOBS": "base pyramidal nofriction pyramidal_nofriction cg caps10 base_again"}
    res = subprocess.run(["bash", str(REPO / "scripts/gpu/bench_physics_options.sh")], cwd=REPO, env=env,
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    calls = (tmp_path / "calls.txt").read_text().splitlines()
    assert len(calls) == 7
    table = res.stdout.splitlines()[-7:]
    assert [row.split()[0] for row in table] == env["JOBS"].split()  # in the order run, baseline first and last
    assert table[0].split()[1] == "1000" and table[-1].split()[1] == "7000"
    for call, name in zip(calls, env["JOBS"].split()):
        args = call.split()[2:]
        keep = [a for a in args if not a.startswith(("out=", "device="))]
        cfg = compose_cfg(*keep)
        tc.validate_config(cfg)
        m = build_robot(cfg.robot, cfg.sim).mjm
        assert (m.opt.cone == 0) == ("pyramidal" in name)  # mjCONE_PYRAMIDAL = 0
        assert (np.all(m.dof_frictionloss == 0)) == ("nofriction" in name)
        assert (m.opt.solver == 1) == (name == "cg")  # mjSOL_CG = 1
        assert m.opt.iterations == (10 if name == "caps10" else 20)
    # an unknown option is refused before anything runs
    res = subprocess.run(["bash", str(REPO / "scripts/gpu/bench_physics_options.sh")], cwd=REPO,
                         env={**env, "JOBS": "pyramidl", "STUB_LOG": str(tmp_path / "calls2.txt")},
                         capture_output=True, text=True)
    assert res.returncode == 2 and "unknown job 'pyramidl'" in res.stderr and not (tmp_path / "calls2.txt").exists()


def test_bench_physics_options_times_the_training_options(tmp_path, compose_cfg):
    # the jobs that change the training side (check_for_nan, SyncFreePPO) compose, validate and set what
    # they name; the table gains the training columns
    import tailwarp.config as tc

    jobs = "base nonan syncfree syncfree_nonan graphed graphed_nonan gauss fast fast_nofriction base_again"
    env = {**_bench_stub_env(tmp_path), "JOBS": jobs, "TRAIN_ITERS": "10", "TRAIN_LOGGER": "tailwarp", "PROFILE_ITERS": "3"}
    res = subprocess.run(["bash", str(REPO / "scripts/gpu/bench_physics_options.sh")], cwd=REPO, env=env,
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    table = res.stdout.splitlines()[-10:]
    assert [row.split()[0] for row in table] == jobs.split()
    assert [row.split()[5] for row in table] == [str(100 * k) for k in range(1, 11)]  # train/s column
    for call, name in zip((tmp_path / "calls.txt").read_text().splitlines(), jobs.split()):
        args = call.split()[2:]
        assert "bench.train_iterations=10" in args and "bench.train_logger=tailwarp" in args and "bench.profile_iterations=3" in args
        cfg = compose_cfg(*[a for a in args if not a.startswith(("out=", "device="))])
        tc.validate_config(cfg)
        fast = name.startswith("fast")
        assert cfg.agent.check_for_nan == ("nonan" not in name and not fast)
        assert (cfg.agent.algorithm.class_name == "tailwarp.ppo:SyncFreePPO") == ("syncfree" in name)
        assert (cfg.agent.algorithm.class_name == "tailwarp.ppo_graphed:GraphedPPO") == (
            "graphed" in name or fast)
        assert (cfg.agent.actor.distribution_cfg.class_name == "tailwarp.distributions:SyncFreeGaussian") == (
            name == "gauss" or fast)
        frictionless = (cfg.robot.legs.frictionloss == 0 and cfg.robot.arm.frictionloss == 0)
        assert frictionless == (name == "fast_nofriction")


def test_check_graphed_ppo_runs_on_the_cpu(tmp_path):
    # the GPU check of GraphedPPO, at a tiny size on the CPU: no graph here, every variant agrees with PPO
    import json

    out = tmp_path / "g.json"
    res = subprocess.run([sys.executable, str(REPO / "scripts/gpu/check_graphed_ppo.py"), "--device", "cpu",
                          "--num-envs", "16", "--steps", "8", "--updates", "2", "--out", str(out)],
                         cwd=REPO, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    d = json.loads(out.read_text())
    assert set(d["algorithms"]) == {"PPO", "SyncFreePPO", "GraphedPPO", "GraphedPPO+SyncFreeGaussian"}
    for name, a in d["algorithms"].items():
        assert len(a["update_ms_all"]) == 2 and a["act_ms_per_step_median"] > 0 and not a["graphed"]
        if name != "PPO":
            assert max(a["max_param_diff_vs_ppo"]) < 1e-5 and max(a["max_loss_rel_diff_vs_ppo"]) < 1e-4
