# Slurm through hydra-submitit-launcher: every job of a sweep becomes one Slurm job on one GPU.
#   pip install -e '.[slurm]'
#   python -m tailwarp -m hydra/launcher=slurm hydra.launcher.partition=gpu experiment=paper_turn_stage1
# Each job writes its own run folder under run_root (which must be on a filesystem the nodes share);
# submitit's logs go to <run_root>/.multirun/<time>/.submitit/<job id>/.
defaults:
  - submitit_slurm           # the plugin's schema (hydra_plugins.hydra_submitit_launcher)
  - _self_
name: tailwarp
partition: null              # your cluster's GPU partition (hydra.launcher.partition=...)
account: null
qos: null
timeout_min: 720             # the paper's 2000 iterations at 4096 envs fit comfortably on one modern GPU
nodes: 1
tasks_per_node: 1            # one training process per job (for several GPUs per job, see README: torchrun)
gpus_per_node: 1
cpus_per_task: 8
mem_gb: 64
array_parallelism: 64        # at most this many jobs of a sweep run at once
setup: []                    # shell lines run before the job, e.g. ["source /path/to/venv/bin/activate"]
submitit_folder: ${hydra.sweep.dir}/.submitit/%j
