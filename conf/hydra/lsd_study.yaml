# @package hydra
# Where runs and sweeps go.
run:
  dir: outputs/runs/${now:%Y-%m-%d_%H-%M-%S}
sweep:
  dir: outputs/multirun/${now:%Y-%m-%d_%H-%M-%S}
  subdir: ${hydra.job.num}
job:
  chdir: false
