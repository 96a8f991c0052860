# Defaults list of a study run: the schemas first, then one option per group.
defaults:
  - schema/vehicle@vehicle: vehicle
  - schema/tyre@tyre: tyre
  - schema/diff@diff: diff
  - schema/manoeuvre@manoeuvre: manoeuvre
  - schema/driver@driver: driver
  - schema/solver@solver: solver
  - vehicle: touring_car
  - tyre: slick
  - diff: plate
  - manoeuvre: corner
  - driver: preview
  - solver: rk4
  - hydra: lsd_study
  - override hydra/sweeper: covering   # validates a covering subset (pipeline/launch/sweeper.py)
  - override hydra/launcher: study     # one composition per structure (pipeline/launch/launcher.py)
  - override hydra/help: lsd_study     # python run.py --help (pipeline/launch/cli.py)
  - override hydra/callbacks: sweep_summary  # summary.parquet at a sweep end (pipeline/launch/jobs.py)
  - _self_

# Result store shared by all runs (content-addressed by run id); point it at shared storage
# on a cluster, e.g. store_dir=/scratch/$USER/lsd-store. Relative paths are from the launch
# directory.
store_dir: outputs/store
# Re-simulate even when the run id is already stored.
force: false
