# tailwarp's experiment config.  python -m tailwarp [mode=...] [task=...] [robot=...] [stage=...] [key=value ...]
# Every key below is typed by tailwarp/config.py (TailwarpConfig) and validated before anything is built.
defaults:
  - tailwarp_schema                       # the typed schema, registered in Hydra's ConfigStore by tailwarp/config.py
  - robot: widowx                         # none | widowx | viperx (conf/robot/)
  - task: turn                            # turn | aerial | balance (conf/task/)
  - stage: "1"                            # "1" | "2"; `stage=2` on the command line works (tailwarp quotes it for Hydra)
  # The paper's curriculum for this task and stage. `optional`: aerial and balance have no stage 2, and
  # tailwarp reports that as one clear line instead of Hydra's "Could not find 'curriculum/aerial_stage2'".
  - optional curriculum: ${task}_stage${stage}
  - agent: ppo                            # rsl_rl 5.5 train_cfg (conf/agent/ppo.yaml)
  - sim: default                          # timestep, decimation, solver, contact sizes (conf/sim/)
  - _self_
  - experiment: null                      # named presets (conf/experiment/), e.g. experiment=paper_turn_stage1
  - debug: null                           # tiny CPU settings (conf/debug/), e.g. debug=tiny
  - override hydra/job_logging: none      # tailwarp prints its own progress; no Hydra log files

mode: train            # train | eval | play | bench | describe | export | export_policy
device: auto           # auto (cuda when a GPU is visible, else cpu) | cpu | cuda | cuda:N; torchrun: cuda:LOCAL_RANK
num_envs: 4096         # parallel simulated worlds
max_iterations: null   # PPO iterations a training run ends at (its total, also on resume); null = task.max_iterations
time_budget_s: null    # wall-clock seconds of training after which a run stops cleanly at the end of an iteration, saves,
                       # and is marked "paused" (resume=PATH continues it); null = no limit. For job time limits (Slurm, GPU leases).
                       # A SIGTERM or SIGINT pauses the same way (a second one aborts): tailwarp/stop_signals.py
time_deadline_unix: null  # train: a Unix time (s, `date +%s`) at which a run stops as at time_budget_s (the earlier of the
                       # two wins); null = none. For a job whose runs start late by varying compile times: scripts/gpu/train_round.sh
                       # sets it to the round's backstop less a margin, so that a run that started late still pauses cleanly
env_compile: false     # true: torch.compile the env's torch side (state update, observations, rewards, terminations) into
                       # fused kernels; ~30 s of compiling at start. Same numbers (tests/test_env.py); on the CPU it cut
                       # those parts 1.4-3.9x at 1024 worlds. H200, WidowX turn (docs/bench/h200-compile-*.json): env
                       # steps/s +9 % at 4096 worlds (413 -> 449 k), +8 % at 16384; training +4 %. Off by default until a
                       # long GPU training has run with it (only 3-iteration bench trainings so far)
arm_std_max: null      # train (ours): cap of the std the policy samples the arm's actions with, below the preset's cap
                       # for all actions (agent.actor.distribution_cfg.std_range: 0.8 in the turn, 0.5 in balance and
                       # aerial). null: that cap alone. Why: every shipped policy's arm samples at the preset's cap
                       # (scripts/diagnose_action_std.py), white noise of 0.8 x 0.3 rad per 20 ms step on the turn's arm
                       # that the bare robot does not train under. Applied on every start and resume; checkpoints unchanged
spread_episode_starts: false  # train: before the first iteration of a run (and of each resume) move every world's episode
                       # clock to a random step, its turn command and pushes delayed as much, so that time-outs do not
                       # come all at once (rsl_rl's init_at_random_ep_len, in place). Off: every world starts together,
                       # and with ~90 % time-outs the turn runs' 10 s episodes stayed in step (docs/training.md)
seed: 0                # seeds torch, numpy, random and the env (+ rank under torchrun)
run_root: runs         # run folders go to <run_root>/<task>/<robot>/stage<k>/<timestamp>-seed<s>/ (relative: to where you started)
init_from: null        # null = the stage's default (stage 1: fresh; stage 2: newest finished stage-1 run of the
                       # same task and robot); none = fresh; PATH = a run folder (its latest checkpoint) or a checkpoint file
init_curriculum: fresh # with init_from (or a stage handoff): fresh = the curriculum starts from its initial state;
                       # checkpoint = from the starting checkpoint's curriculum state (reward_step, impulse_scale,
                       # drop_scale: a run continued from a shipped policy, runs/zoo/*, whose optimizer state is
                       # not kept). Refused for a curriculum that follows the iteration alone (none, iteration_sigmoid)
resume: false          # true = continue the newest run of this task/robot/stage in place; PATH = that run folder or checkpoint
checkpoint: null       # eval / play / export_policy: null = newest finished run's checkpoint; PATH = a run folder or
                       # file; eval also takes a list: checkpoint=[runs/a,runs/b]
out: null              # where export, export_policy and eval write (mode-specific default when null)
bench:                 # mode=bench (tailwarp/bench.py)
  steps: 200           # timed env steps and physics graph launches
  train_iterations: 5  # timed PPO iterations (collection + update); 0 skips the training figure
  train_logger: none   # none: rsl_rl without a log folder (no logger work); tailwarp: tailwarp's runner and logger
                       # as in training (TensorBoard into a temporary folder); rsl_rl: rsl_rl's own logger (a host
                       # sync per env step), to measure what tailwarp's saves
  profile_iterations: 0  # K > 0 (needs train_iterations > 0): after the timed training, K iterations with each phase
                       # of rsl_rl's loop timed, K more under torch.profiler (GPU busy against wall time) and one in
                       # torch's sync debug mode (where the host waits); tailwarp/bench_profile.py
eval: {}               # mode=eval / play settings (tailwarp.eval, docs/evaluation.md), e.g. +eval.grid_step_Ns=25

hydra:
  run:
    dir: .             # single runs: Hydra writes nothing; the run folder is tailwarp's
  output_subdir: null  # no .hydra/ folders (the run folder holds config.yaml and manifest.json)
  job:
    name: tailwarp
    chdir: false
  sweep:
    # multirun: Hydra's record of the sweep (multirun.yaml) and tailwarp's summary.json of its jobs;
    # each job's run folder still goes to <run_root>/<task>/<robot>/stage<k>/...
    dir: ${run_root}/.multirun/${now:%Y-%m-%d_%H-%M-%S}
    subdir: .
  callbacks:
    sweep_summary:
      _target_: tailwarp.sweep.SweepSummary    # prints which jobs of a multirun failed
