# Primary config of the setup optimisation (python -m pipeline.optimise -m
# +experiment=optimise_plate): the study run's config (conf/config.yaml) with the project's
# Optuna sweeper, and no sweep-summary callback: a study keeps its own records (trials.parquet,
# references.parquet, optimization_results.yaml). It changes only the hydra node, so a trial's
# task config, and its run ids, are those run.py gives the same setup.
defaults:
  - config
  - override hydra/sweeper: optuna_study
  - override hydra/callbacks: null
  - _self_
