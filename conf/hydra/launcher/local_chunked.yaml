# @package hydra.launcher
# The chunked submitit launcher on this machine (submitit's local executor): the Slurm code
# path without a cluster. python run.py -m hydra/launcher=local_chunked ...
defaults:
  - slurm_chunked
executor: local
jobs_per_task: 10
timeout_min: 20
