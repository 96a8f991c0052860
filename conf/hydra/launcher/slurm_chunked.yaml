# @package hydra.launcher
# A Slurm cluster through submitit, several jobs per array task (pipeline/launch/launcher.py):
# python run.py -m hydra/launcher=slurm_chunked store_dir=/shared/lsd-store ...
# Each job is one simulation (~0.1 s); 50 jobs make a task of a few seconds.
_target_: hydra_plugins.lsd_study.ChunkedSubmititLauncher
executor: slurm
jobs_per_task: 50
submitit_folder: ${hydra.sweep.dir}/.submitit/%j
timeout_min: 60
cpus_per_task: 1
mem_gb: 2
partition: null
array_parallelism: 256
