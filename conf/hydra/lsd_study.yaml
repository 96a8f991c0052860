# @package hydra
# Where runs and sweeps go, and the end-of-sweep summary.
run:
  dir: outputs/runs/${now:%Y-%m-%d_%H-%M-%S}
sweep:
  dir: outputs/multirun/${now:%Y-%m-%d_%H-%M-%S}
  subdir: ${hydra.job.num}
job:
  chdir: false
callbacks:
  sweep_summary:
    _target_: pipeline.jobs.SweepSummary
