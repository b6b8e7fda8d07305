"""The training runner on a simulator-free env (tests/dummy_env.py): run folders, manifest, resume,
stage handoff, layout checks, seeding, progress output, cleanup."""

from __future__ import annotations

import functools
import json
import re
from pathlib import Path

import pytest
import torch
from conftest import compose

import dummy_env
from tailwarp.checkpoints import CheckpointError, list_checkpoints, load_checkpoint
from tailwarp.config import ConfigError, validate_config
from tailwarp.runner import (
    SweepSummary,
    TrainError,
    find_latest_run,
    load_policy_checkpoint,
    make_policy_runner,
    resolve_checkpoint,
    run_checkpoint,
    train,
)

TINY = ["debug=tiny", "agent.num_steps_per_env=8", "agent.save_interval=2", "num_envs=8",
        "agent.actor.hidden_dims=[32,32]", "agent.critic.hidden_dims=[32,32]"]  # small nets: fast on 2 CPU cores


def _train(tmp_path: Path, *overrides: str, env_factory=dummy_env.make_env) -> Path:
    cfg = compose(*TINY, f"run_root={tmp_path}", *overrides)
    return train(cfg, env_factory=env_factory)


def _names(run: Path) -> list[str]:
    return [p.name for _, p in list_checkpoints(run)]


def _manifest(run: Path) -> dict:
    return json.loads((run / "manifest.json").read_text())


def test_run_folder(tmp_path):
    run = _train(tmp_path, "max_iterations=3", "seed=7")
    assert run.parent == tmp_path / "turn" / "widowx" / "stage1"
    assert re.fullmatch(r"\d{8}-\d{6}-seed7", run.name)
    assert _names(run) == ["model_0.pt", "model_2.pt", "model_3.pt"]
    assert list(run.glob("events.out.tfevents.*")), "TensorBoard logs"
    m = _manifest(run)
    assert (m["task"], m["robot"], m["stage"], m["seed"]) == ("turn", "widowx", 1, 7)
    assert m["finished"] is True and m["status"] == "finished"
    assert (m["iterations_done"], m["max_iterations"], m["checkpoint"]) == (3, 3, "model_3.pt")
    assert m["init_from"] is None
    assert m["curriculum_state"] == {"name": "iteration_sigmoid", "iteration": 3, "level": 3, "env_steps": 24,
                                     "vx": pytest.approx(dummy_env.INSTANCES[-1]._vx())}
    assert m["packages"]["torch"] == torch.__version__.split("+")[0] or m["packages"]["torch"].startswith(torch.__version__.split("+")[0])
    assert m["packages"]["rsl-rl-lib"] == "5.5.1"
    assert "commit" in m["git"] and m["timing"]["train_seconds"] > 0 and m["timing"]["env_steps"] == 3 * 8 * 8
    assert m["observation_layout"]["actions"][-1] == "arm_wrist_rotate"
    assert m["choices"]["robot"] == "widowx" and m["choices"]["stage"] == "1"
    # the resolved config: device, seed and max_iterations filled in
    from omegaconf import OmegaConf

    saved = OmegaConf.load(run / "config.yaml")
    assert (saved.device, saved.seed, saved.max_iterations, saved.num_envs) == ("cpu", 7, 3, 8)
    assert saved.run_root == str(tmp_path)
    # checkpoints: rsl_rl's keys, iter = iterations done, plain infos, readable with weights_only=True
    ck = load_checkpoint(run / "model_3.pt")
    assert {"actor_state_dict", "critic_state_dict", "optimizer_state_dict", "iter", "infos"} <= set(ck)
    assert ck["iter"] == 3 and ck["infos"]["iterations_done"] == 3
    assert ck["infos"]["curriculum_state"] == m["curriculum_state"]
    assert ck["infos"]["observation_layout"] == m["observation_layout"]
    assert "obs_normalizer._mean" in ck["actor_state_dict"]
    assert dummy_env.INSTANCES[-1].closed


def test_progress_is_one_line_per_iteration_not_a_wall_of_text(tmp_path, capsys):
    _train(tmp_path, "max_iterations=3")
    out = capsys.readouterr().out
    lines = [ln for ln in out.splitlines() if " it " in ln]
    assert len(lines) == 3, out
    assert re.search(r"it 3/3\s+[\d,]+ steps/s\s+reward\s+\S+\s+ep len\s+\S+\s+ETA \d+:\d\d:\d\d", lines[-1]), lines[-1]
    # the curriculum's numbers follow (the dummy env's state: vx, env_steps, level): not its name or iteration
    env = dummy_env.INSTANCES[-1]
    m = re.search(r"ETA \d+:\d\d:\d\d  vx (\S+)  env_steps (\S+)  level 3$", lines[-1])
    assert m and float(m.group(1)) == pytest.approx(env._vx(), rel=1e-2), lines[-1]
    assert float(m.group(2)) == pytest.approx(env.step_count, rel=1e-2)
    for noise in ("Learning iteration", "Actor Model", "Resolved observation sets", "Storing git diff", "####"):
        assert noise not in out


def test_resume_3_plus_2_equals_5(tmp_path):
    """rsl_rl's resume pitfall (it re-runs the saved iteration) is handled: same iteration count,
    checkpoint names, curriculum state and optimizer progress as one run of 5."""
    one_go = _train(tmp_path / "a", "max_iterations=5")
    part = _train(tmp_path / "b", "max_iterations=3")
    assert _names(part) == ["model_0.pt", "model_2.pt", "model_3.pt"]
    resumed = _train(tmp_path / "b", f"resume={part}", "max_iterations=5")
    assert resumed == part
    assert _names(resumed) == _names(one_go) == ["model_0.pt", "model_2.pt", "model_4.pt", "model_5.pt"]
    ma, mb = _manifest(one_go), _manifest(resumed)
    assert mb["iterations_done"] == ma["iterations_done"] == 5 and mb["finished"]
    assert mb["curriculum_state"] == ma["curriculum_state"]
    assert [r["at_iteration"] for r in mb["resumes"]] == [3]
    a, b = load_checkpoint(one_go / "model_5.pt"), load_checkpoint(resumed / "model_5.pt")
    assert a["iter"] == b["iter"] == 5 and a["infos"]["curriculum_state"] == b["infos"]["curriculum_state"]
    # the optimizer continued (Adam's step counts add up over both parts)
    step = lambda ck: int(ck["optimizer_state_dict"]["state"][0]["step"])  # noqa: E731
    assert step(a) == step(b) == 5 * 5 * 2  # iterations x epochs x mini-batches
    # TensorBoard continued in the same folder
    assert len(list(resumed.glob("events.out.tfevents.*"))) == 2


def test_resuming_a_run_that_was_killed_says_so(tmp_path, capsys):
    """A process killed without a word (SIGKILL, out of memory, a lost machine) leaves status=running;
    the resume names it, says how old the last checkpoint is, and records the status it found."""
    run = _train(tmp_path, "max_iterations=2")
    m = _manifest(run)
    assert m["timing"]["checkpoint_unix"] >= m["timing"]["created_unix"]  # the heartbeat of every checkpoint
    m["status"], m["finished"] = "running", False  # what a killed process leaves behind
    (run / "manifest.json").write_text(json.dumps(m))
    capsys.readouterr()
    _train(tmp_path, "resume=true", "max_iterations=3")
    err = capsys.readouterr().err
    assert re.search(r"still says status=running.*killed\?.*model_2\.pt, written \d+ s ago", err), err
    _train(tmp_path, "resume=true", "max_iterations=4")
    assert "status=running" not in capsys.readouterr().err
    assert [r["previous_status"] for r in _manifest(run)["resumes"]] == ["running", "finished"]


def test_resume_true_continues_the_newest_run_in_place(tmp_path):
    first = _train(tmp_path, "max_iterations=2")
    again = _train(tmp_path, "resume=true", "max_iterations=3")
    assert again == first and _manifest(first)["iterations_done"] == 3
    with pytest.raises(TrainError, match=r"already has 3 iterations.*max_iterations=N with N > 3"):
        _train(tmp_path, "resume=true", "max_iterations=3")
    with pytest.raises(TrainError, match=r"that run is robot=widowx \(not none\)"):
        _train(tmp_path, "robot=none", f"resume={first}", "max_iterations=9")
    with pytest.raises(TrainError, match=r"resume=true continues the newest run in .*aerial/widowx/stage1"):
        _train(tmp_path, "task=aerial", "resume=true")


def test_resume_with_a_changed_setting_rewrites_config_yaml_and_records_the_old_value(tmp_path):
    """config.yaml says how the newest checkpoints were trained (eval reads it); the manifest keeps the old value."""
    from omegaconf import OmegaConf

    cap = "agent.actor.distribution_cfg.std_range"
    run = _train(tmp_path, "max_iterations=2")
    assert OmegaConf.load(run / "config.yaml").agent.actor.distribution_cfg.std_range[1] == pytest.approx(1e6)
    _train(tmp_path, "resume=true", "max_iterations=3", f"{cap}=[1e-6,0.5]")
    assert OmegaConf.load(run / "config.yaml").agent.actor.distribution_cfg.std_range[1] == pytest.approx(0.5)
    assert _manifest(run)["resumes"][0]["changed"][cap] == [[1e-6, 1e6], [1e-6, 0.5]]


def test_resume_path_alone_continues_with_the_runs_own_settings(tmp_path):
    """resume=PATH needs no other override: the run's recorded command line (robot, num_envs, seed,
    network sizes, ...) is composed again; max_iterations defaults to the run's own target."""
    run = _train(tmp_path, "robot=none", "seed=4", "num_envs=6", "max_iterations=2")
    m = _manifest(run)
    m["max_iterations"] = 3  # as if the run had been stopped early (a crash): its target is 3
    (run / "manifest.json").write_text(json.dumps(m))
    again = train(compose(f"resume={run}"), env_factory=dummy_env.make_env)
    assert again == run
    env = dummy_env.INSTANCES[-1]
    assert (env.num_envs, env.num_actions, env.cfg.seed) == (6, 12, 4)
    m = _manifest(run)
    assert m["iterations_done"] == 3 and m["finished"] and m["resumes"][0]["changed"] == {}
    with pytest.raises(TrainError, match="already has 3 iterations"):
        train(compose(f"resume={run}"), env_factory=dummy_env.make_env)


def test_resume_overrides():
    from tailwarp.runner import resume_overrides

    assert resume_overrides(
        ["debug=tiny", "robot=none", "num_envs=8", "max_iterations=3", "run_root=/a", "+x.y=1", "init_from=/c"],
        ["resume=/a/run", "num_envs=16", "+x.y=2"],
    ) == ["debug=tiny", "robot=none", "resume=/a/run", "num_envs=16", "+x.y=2"]


def test_stage_2_starts_from_the_newest_finished_stage_1_run(tmp_path):
    _train(tmp_path, "max_iterations=2", "seed=1")
    newest = _train(tmp_path, "max_iterations=3", "seed=2")
    # a newer stage-1 run that did not finish is not a starting point
    with pytest.raises(RuntimeError, match="dummy env failure"):
        _train(tmp_path, "max_iterations=3", "seed=3",
               env_factory=functools.partial(dummy_env.make_env, fail_at_step=12))
    assert _manifest(find_latest_run(tmp_path, "turn", "widowx", 1, finished=False))["status"] == "failed"

    stage2 = _train(tmp_path, "stage=2", "max_iterations=2")
    assert stage2.parent == tmp_path / "turn" / "widowx" / "stage2"
    m = _manifest(stage2)
    assert m["init_from"]["checkpoint"] == str(newest / "model_3.pt")
    assert m["init_from"]["iterations"] == 3 and m["init_from"]["stage"] == 1
    s1, s2 = load_checkpoint(newest / "model_3.pt"), load_checkpoint(stage2 / "model_0.pt")
    for key in ("actor_state_dict", "critic_state_dict"):  # networks and their normalizers
        assert s1[key].keys() == s2[key].keys()
        for name in s1[key]:
            assert torch.equal(s1[key][name], s2[key][name]), (key, name)
    assert s2["iter"] == 0 and s2["optimizer_state_dict"]["state"] == {}  # iteration and optimizer fresh
    assert m["iterations_done"] == 2 and _names(stage2) == ["model_0.pt", "model_2.pt"]


def test_stage_2_without_a_stage_1_run_says_what_it_looked_for(tmp_path):
    n_envs = len(dummy_env.INSTANCES)
    with pytest.raises(TrainError) as e:
        _train(tmp_path, "stage=2")
    msg = str(e.value)
    assert "newest finished stage-1 run of task=turn robot=widowx" in msg
    assert str(tmp_path / "turn" / "widowx" / "stage1") in msg and "init_from=PATH" in msg
    assert len(dummy_env.INSTANCES) == n_envs  # failed before building the env


def test_layout_mismatch_is_refused_with_what_differs(tmp_path):
    _train(tmp_path, "max_iterations=2")
    with pytest.raises(TrainError) as e:
        _train(tmp_path, "stage=2", env_factory=functools.partial(dummy_env.make_env, extra_policy_obs=5))
    assert "layouts differ" in str(e.value) and "policy: env only extra[5]" in str(e.value)
    assert dummy_env.INSTANCES[-1].closed
    # a legs-only robot from an arm robot's checkpoint: the actions differ
    src = run_checkpoint(find_latest_run(tmp_path, "turn", "widowx", 1))
    with pytest.raises(TrainError) as e:
        _train(tmp_path, "robot=none", f"init_from={src}")
    assert "actions: checkpoint only arm_waist" in str(e.value)


def test_a_locked_arm_run_starts_from_its_arm_robots_policy(tmp_path, capsys):
    # robot.arm_locked: the arm's joints are observed but not actuated. init_from the arm robot's policy
    # keeps its observations and its leg outputs; the arm's output rows and noise entries are dropped.
    src_run = _train(tmp_path, "max_iterations=2")
    src = run_checkpoint(src_run)
    run = _train(tmp_path, "robot.arm_locked=true", f"init_from={src}", "max_iterations=1")
    assert run.parent == tmp_path / "turn" / "widowx-locked" / "stage1"
    m = _manifest(run)
    assert m["init_from_dropped_actions"] == dummy_env.ARM_JOINTS
    assert m["observation_layout"]["actions"] == dummy_env.LEG_JOINTS
    assert "outputs for arm_waist" in capsys.readouterr().out
    a, b = load_checkpoint(src)["actor_state_dict"], load_checkpoint(run / "model_0.pt")["actor_state_dict"]
    legs = len(dummy_env.LEG_JOINTS)
    last = max(k for k in a if k.startswith("mlp.") and k.endswith(".weight"))
    assert b[last].shape[0] == legs and torch.equal(b[last], a[last][:legs])
    assert torch.equal(b["distribution.std_param"], a["distribution.std_param"][:legs])
    assert torch.equal(b["mlp.0.weight"], a["mlp.0.weight"])  # observations as they were
    # without the lock the same start is still refused: a robot's actions are not silently cut
    with pytest.raises(TrainError, match="actions: checkpoint only arm_waist"):
        _train(tmp_path, "robot=none", f"init_from={src}")


def test_init_curriculum_checkpoint_continues_the_starting_policys_curriculum(tmp_path, capsys):
    # A run continued from a shipped policy (runs/zoo/*: actor and critic, no optimizer) with
    # init_curriculum=checkpoint starts its curriculum's counters where that policy left them; the
    # iteration (the runner's) starts at 0. The default, fresh, starts the curriculum afresh.
    src = run_checkpoint(_train(tmp_path, "curriculum=reward_step", "max_iterations=3"))
    run = _train(tmp_path, "curriculum=reward_step", f"init_from={src}", "init_curriculum=checkpoint",
                 "max_iterations=2")
    m = _manifest(run)
    assert m["init_from"]["curriculum"] == "checkpoint"
    assert m["curriculum_state"]["level"] == 3 + 2 and m["curriculum_state"]["iteration"] == 2
    assert "init_curriculum=checkpoint: reward_step starts from" in capsys.readouterr().out
    fresh = _train(tmp_path, "curriculum=reward_step", f"init_from={src}", "max_iterations=2")
    assert _manifest(fresh)["curriculum_state"]["level"] == 2 and _manifest(fresh)["init_from"]["curriculum"] == "fresh"
    # resuming keeps it (the run's own checkpoint carries the counters on)
    resumed = _train(tmp_path, "curriculum=reward_step", f"resume={run}", "init_curriculum=checkpoint",
                     "max_iterations=4")
    assert resumed == run and _manifest(run)["curriculum_state"]["level"] == 3 + 4


def test_init_curriculum_checkpoint_is_refused_where_there_is_nothing_to_carry(tmp_path):
    src = run_checkpoint(_train(tmp_path, "curriculum=reward_step", "max_iterations=2"))
    n_envs = len(dummy_env.INSTANCES)
    with pytest.raises(TrainError, match="needs init_from=PATH"):  # a fresh policy
        _train(tmp_path, "init_curriculum=checkpoint")
    with pytest.raises(TrainError, match="iteration_sigmoid follows the iteration alone"):
        _train(tmp_path, f"init_from={src}", "init_curriculum=checkpoint")
    with pytest.raises(TrainError, match="trained with curriculum reward_step, this run uses impulse_scale"):
        _train(tmp_path, "curriculum=impulse_scale", f"init_from={src}", "init_curriculum=checkpoint")
    assert len(dummy_env.INSTANCES) == n_envs  # every refusal came before an env was built
    with pytest.raises(ConfigError, match="init_curriculum: must be one of fresh, checkpoint, got 'yes'"):
        validate_config(compose(*TINY, f"init_from={src}", "init_curriculum=yes"))


def test_arm_std_max_samples_the_arms_actions_with_less_noise(tmp_path, capsys):
    # init_std 1.0 for every action; arm_std_max=0.02 caps the arm's, on the first rollout already
    wide = ["agent.actor.distribution_cfg.init_std=1.0", "num_envs=64"]
    run = _train(tmp_path, *wide, "arm_std_max=0.02", "max_iterations=1")
    acts = dummy_env.INSTANCES[-1].last_actions
    legs = len(dummy_env.LEG_JOINTS)
    assert acts[:, :legs].std(0).mean() > 0.6 and acts[:, legs:].std(0).max() < 0.2
    assert "arm_std_max=0.02: 6 arm actions sampled with a std of at most that" in capsys.readouterr().out
    # on resume it applies again (not saved in the checkpoint; the run's config carries it)
    _train(tmp_path, *wide, f"resume={run}", "max_iterations=2")
    assert dummy_env.INSTANCES[-1].last_actions[:, legs:].std(0).max() < 0.2
    # without it the arm is as noisy as the legs; a legs-only robot is told there is nothing to cap
    _train(tmp_path, *wide, "max_iterations=1")
    assert dummy_env.INSTANCES[-1].last_actions[:, legs:].std(0).mean() > 0.6
    _train(tmp_path, *wide, "robot=none", "arm_std_max=0.02", "max_iterations=1")
    assert "drives no arm joint, nothing to cap" in capsys.readouterr().out
    with pytest.raises(ConfigError, match="arm_std_max: must be a positive number or null, got -1"):
        validate_config(compose(*TINY, "arm_std_max=-1"))


def test_init_from_a_checkpoint_with_pickled_objects_is_refused_before_anything_runs(tmp_path):
    marker = tmp_path / "PWNED"

    class Payload:
        def __reduce__(self):
            return (open, (str(marker), "w"))

    torch.save({"actor_state_dict": {}, "critic_state_dict": {}, "iter": 1, "infos": {"x": Payload()}},
               tmp_path / "evil.pt")
    n_envs = len(dummy_env.INSTANCES)
    with pytest.raises(CheckpointError, match="refused"):
        _train(tmp_path, f"init_from={tmp_path / 'evil.pt'}")
    assert not marker.exists() and len(dummy_env.INSTANCES) == n_envs


def test_seeding(tmp_path):
    def weights(run):
        return load_checkpoint(run / "model_1.pt")["actor_state_dict"]["mlp.0.weight"]

    a = _train(tmp_path / "a", "max_iterations=1", "seed=3")
    b = _train(tmp_path / "b", "max_iterations=1", "seed=3")
    c = _train(tmp_path / "c", "max_iterations=1", "seed=4")
    assert torch.equal(weights(a), weights(b))
    assert not torch.equal(weights(a), weights(c))


def test_a_failing_run_is_marked_and_its_env_released(tmp_path):
    with pytest.raises(RuntimeError, match="dummy env failure") as e:
        _train(tmp_path, "max_iterations=3", env_factory=functools.partial(dummy_env.make_env, fail_at_step=10))
    env = dummy_env.INSTANCES[-1]
    assert env.closed
    run = Path(e.value.tailwarp_run_dir)
    m = _manifest(run)
    assert (m["finished"], m["status"]) == (False, "failed") and "dummy env failure" in m["error"]
    assert find_latest_run(tmp_path, "turn", "widowx", 1, finished=True) is None


def test_policy_helpers_for_eval(tmp_path):
    run = _train(tmp_path, "max_iterations=2")
    cfg = compose(*TINY, f"run_root={tmp_path}")
    assert find_latest_run(tmp_path, "turn", "widowx", 1) == run
    assert resolve_checkpoint(cfg) == run / "model_2.pt"
    assert resolve_checkpoint(compose(*TINY, f"checkpoint={run}")) == run / "model_2.pt"
    ck = load_policy_checkpoint(run)
    assert ck["infos"]["path"] == str(run / "model_2.pt")
    env = dummy_env.make_env(cfg)
    runner, data = make_policy_runner(cfg, env)
    policy = runner.get_inference_policy("cpu")
    actions = policy(env.get_observations())
    assert actions.shape == (env.num_envs, env.num_actions)
    assert torch.equal(runner.alg._raw_actor.state_dict()["mlp.0.weight"], data["actor_state_dict"]["mlp.0.weight"])
    with pytest.raises(TrainError, match="found neither"):
        resolve_checkpoint(compose(*TINY, f"run_root={tmp_path}", "robot=none"))
    # a shipped policy of the other stage: the error says which stage to ask for
    zoo = tmp_path / "zoo" / "turn-none"
    zoo.mkdir(parents=True)
    (zoo / "manifest.json").write_text(json.dumps({"task": "turn", "robot": "none", "stage": 2}))
    with pytest.raises(TrainError, match="shipped policy there is of stage 2: pass stage=2"):
        resolve_checkpoint(compose(*TINY, f"run_root={tmp_path}", "robot=none"))


def test_sweep_summary_reports_failed_jobs(tmp_path, capsys):
    from hydra.core.utils import JobReturn, JobStatus
    from omegaconf import OmegaConf

    s = SweepSummary()
    s.on_multirun_start(OmegaConf.create({"hydra": {"sweep": {"dir": str(tmp_path)}}}))
    ok = JobReturn(overrides=["seed=0"], status=JobStatus.COMPLETED, _return_value=str(tmp_path / "r0"))
    err = RuntimeError("boom\nmore")
    err.tailwarp_run_dir = str(tmp_path / "r1")
    bad = JobReturn(overrides=["seed=1"], status=JobStatus.FAILED, _return_value=err)
    s.on_job_end(None, ok)
    s.on_job_end(None, bad)
    s.report()
    out = capsys.readouterr()
    assert "1 of 2 jobs finished, 1 failed" in out.err and "FAILED seed=1" in out.err and "RuntimeError: boom" in out.err
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert [j["status"] for j in summary] == ["ok", "failed"] and summary[1]["run_dir"] == str(tmp_path / "r1")


def test_torchrun_ranks_other_than_0_write_nothing(tmp_path, monkeypatch):
    """Under torchrun only rank 0 writes the run folder; every rank seeds with seed + RANK. (rsl_rl's
    own multi-GPU part needs NCCL and CUDA; here the rank is simulated, rsl_rl runs single-process.)"""
    import tailwarp.runner as runner_mod
    from tailwarp.config import DistInfo

    monkeypatch.setattr(runner_mod.DistInfo, "from_env", classmethod(lambda cls: DistInfo(rank=1, local_rank=1, world_size=2)))
    monkeypatch.setattr(runner_mod, "resolve_device", lambda device, dist=None: "cpu")
    seen = {}

    def factory(cfg):
        seen["seed"] = cfg.seed
        return dummy_env.make_env(cfg)

    assert _train(tmp_path, "max_iterations=2", "seed=5", env_factory=factory) is None
    assert seen["seed"] == 6
    assert list(tmp_path.iterdir()) == []
    assert dummy_env.INSTANCES[-1].closed


def test_progress_on_a_terminal_is_a_live_bar():
    import io

    from tailwarp.progress import TrainingProgress

    class Tty(io.StringIO):
        def isatty(self):
            return True

    out = Tty()
    p = TrainingProgress("[x]", 0, 3, stream=out)
    for it in (1, 2, 3):
        p.update(it, 1234.0, 0.5 * it, 10.0)
    p.close()
    text = out.getvalue()
    assert "it 3/3" in text and "1,234 steps/s" in text and "reward" in text and "ETA" in text
    assert "[x] 3 iterations in" in text


def test_time_budget_pauses_cleanly_and_resume_finishes(tmp_path):
    run = _train(tmp_path, "max_iterations=4", "time_budget_s=0")  # spent at once: stops after iteration 1
    m = _manifest(run)
    assert (m["status"], m["finished"], m["iterations_done"], m["checkpoint"]) == ("paused", False, 1, "model_1.pt")
    assert load_checkpoint(run / "model_1.pt")["iter"] == 1
    assert _train(tmp_path, f"resume={run}") == run  # the run's own budget applies again: one more chunk
    assert (_manifest(run)["status"], _manifest(run)["iterations_done"]) == ("paused", 2)
    assert _train(tmp_path, f"resume={run}", "time_budget_s=null") == run
    m = _manifest(run)
    assert (m["status"], m["finished"], m["iterations_done"]) == ("finished", True, 4)
    assert _names(run)[-1] == "model_4.pt"


def test_time_deadline_pauses_like_the_budget_and_a_later_one_lets_it_run(tmp_path, capsys):
    import time

    run = _train(tmp_path, "max_iterations=3", "time_deadline_unix=1")  # 1970: passed at once
    m = _manifest(run)
    assert (m["status"], m["iterations_done"], m["checkpoint"]) == ("paused", 1, "model_1.pt")
    assert "time_deadline_unix=1 passed after iteration 1: paused" in capsys.readouterr().out
    later = int(time.time()) + 3600  # an hour away: only max_iterations ends the run
    assert _train(tmp_path, f"resume={run}", f"time_deadline_unix={later}") == run
    assert (_manifest(run)["status"], _manifest(run)["iterations_done"]) == ("finished", 3)


def _signalling_env(signals_at: dict[int, list]):
    """A dummy env that sends itself the given signals at the given env steps (8 steps per iteration)."""
    import os

    class Env(dummy_env.DummyEnv):
        def step(self, actions):
            for sig in signals_at.get(self.step_count, []):
                os.kill(os.getpid(), sig)
            return super().step(actions)

    return lambda cfg, **kw: Env(cfg, **kw)


def test_a_stop_signal_pauses_at_the_end_of_the_iteration_and_resume_finishes(tmp_path, capsys):
    import signal

    before = signal.getsignal(signal.SIGTERM)
    run = _train(tmp_path, "max_iterations=5", env_factory=_signalling_env({11: [signal.SIGTERM]}))  # in iteration 2
    m = _manifest(run)
    assert (m["status"], m["finished"], m["iterations_done"], m["checkpoint"]) == ("paused", False, 2, "model_2.pt")
    assert load_checkpoint(run / "model_2.pt")["iter"] == 2
    out = capsys.readouterr().out
    assert "SIGTERM: pausing at the end of this iteration" in out and "SIGTERM received after iteration 2: paused" in out
    assert signal.getsignal(signal.SIGTERM) is before  # the handlers are the caller's again
    # a multirun sweep's next job in the same process does not start, and writes nothing
    with pytest.raises(KeyboardInterrupt, match=r"SIGTERM received earlier in this process: \[turn/widowx/stage1 seed0\] not started"):
        _train(tmp_path / "next", "max_iterations=5")
    assert not (tmp_path / "next").exists()
    from tailwarp import stop_signals

    stop_signals.reset()  # a new process would start clean
    assert _train(tmp_path, f"resume={run}") == run
    assert (_manifest(run)["status"], _manifest(run)["iterations_done"]) == ("finished", 5)


def test_a_second_stop_signal_aborts_at_once_and_marks_the_run_interrupted(tmp_path):
    import signal

    before = signal.getsignal(signal.SIGINT)  # default_int_handler, or SIG_IGN where the tests run in the background
    with pytest.raises(KeyboardInterrupt, match="second stop signal"):
        _train(tmp_path, "max_iterations=5", env_factory=_signalling_env({11: [signal.SIGINT], 12: [signal.SIGINT]}))
    (run,) = (tmp_path / "turn" / "widowx" / "stage1").iterdir()
    m = _manifest(run)
    assert m["status"] == "interrupted" and "second stop signal (SIGINT)" in m["error"]
    assert signal.getsignal(signal.SIGINT) is before  # the caller's handler again


def test_logger_without_per_step_sync_keeps_rsl_rls_episode_buffers():
    """TailwarpLogger defers rsl_rl's per-step nonzero()/cpu() to once per iteration: the same returns
    and lengths reach rewbuffer/lenbuffer, in the same order, and the running sums match."""
    from rsl_rl.utils.logger import Logger

    from tailwarp.ppo_runner import TailwarpLogger

    kw = dict(log_dir=None, cfg={"algorithm": {}}, env_cfg={}, num_envs=5, is_distributed=False,
              gpu_world_size=1, gpu_global_rank=0, device="cpu")
    ours, theirs = TailwarpLogger(**kw), Logger(**kw)
    ours.writer = theirs.writer = object()  # logging on (process_env_step is a no-op without a writer)
    g = torch.Generator().manual_seed(0)
    for step in range(40):
        rewards = torch.randn(5, generator=g)
        dones = torch.rand(5, generator=g) < 0.2
        extras = {"log": {"x": step}} if step % 8 == 7 else {}
        ours.process_env_step(rewards, dones, extras)
        theirs.process_env_step(rewards, dones, extras)
        if step % 8 == 7:  # an iteration's end: log() flushes
            ours.flush_finished_episodes()
            assert list(ours.rewbuffer) == pytest.approx(list(theirs.rewbuffer))
            assert list(ours.lenbuffer) == list(theirs.lenbuffer)
    assert len(theirs.rewbuffer) > 10
    assert torch.allclose(ours.cur_reward_sum, theirs.cur_reward_sum)
    assert torch.equal(ours.cur_episode_length, theirs.cur_episode_length)
    assert ours.ep_extras == theirs.ep_extras


@pytest.mark.parametrize("std_type", ["scalar", "log"])
def test_cap_action_std_clamps_only_the_named_actions(std_type):
    from types import SimpleNamespace

    from rsl_rl.modules.distribution import GaussianDistribution

    from tailwarp.ppo_runner import cap_action_std

    dist = GaussianDistribution(4, init_std=0.9, std_range=(1e-6, 0.8), std_type=std_type)
    runner = SimpleNamespace(alg=SimpleNamespace(actor=SimpleNamespace(distribution=dist)))
    names = ["FR_hip", "FR_knee", "arm_waist", "arm_elbow"]
    assert cap_action_std(runner, names, "arm_", 0.25) == ["arm_waist", "arm_elbow"]
    dist.update(torch.zeros(3, 4))
    assert torch.allclose(dist.std, torch.tensor([0.8, 0.8, 0.25, 0.25]).expand(3, 4))  # legs at the preset's 0.8
    with pytest.raises(ValueError, match="4 action stds, 3 action names"):
        cap_action_std(runner, names[:3], "arm_", 0.25)


def _budget_rank(rank: int, port: int, stops: list[str], out) -> None:
    import time
    from types import SimpleNamespace

    import torch.distributed as tdist

    from tailwarp.ppo_runner import TailwarpRunner

    tdist.init_process_group("gloo", init_method=f"tcp://127.0.0.1:{port}", rank=rank, world_size=2)
    try:
        me = SimpleNamespace(is_distributed=True, device="cpu", stop_requested=stops[rank], time_budget_s=None,
                             deadline_unix=None, _budget_t0=time.monotonic())
        out.put((rank, TailwarpRunner._budget_spent(me)))
    finally:
        tdist.destroy_process_group()


@pytest.mark.parametrize("stops", [["", "SIGTERM received"], ["", ""]])
def test_distributed_ranks_agree_on_a_stop_that_only_one_rank_saw(stops):
    """torch.distributed on gloo, two processes: a signal seen by rank 1 alone stops rank 0 at the same
    iteration too (else rank 0 would wait in the next collective forever); without one neither stops."""
    import socket

    import torch.multiprocessing as mp

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    ctx = mp.get_context("spawn")
    out = ctx.Queue()
    procs = [ctx.Process(target=_budget_rank, args=(r, port, stops, out)) for r in range(2)]
    for p in procs:
        p.start()
    answers = dict(out.get(timeout=120) for _ in procs)
    for p in procs:
        p.join(timeout=60)
        assert p.exitcode == 0
    if stops[1]:
        assert answers == {0: "another rank's stop (signal or time budget)", 1: "SIGTERM received"}
    else:
        assert answers == {0: "", 1: ""}
