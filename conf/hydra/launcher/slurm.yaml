# @package hydra.launcher
# A Slurm cluster through submitit: python run.py -m hydra/launcher=slurm store_dir=/shared/... ...
# Adjust partition and limits to your site; each job is one simulation (~1 s of CPU).
defaults:
  - submitit_slurm
timeout_min: 20
cpus_per_task: 1
mem_gb: 2
tasks_per_node: 1
nodes: 1
array_parallelism: 256
partition: null
