# @package hydra.sweeper
# Hydra's basic sweeper (same options), composing a covering subset of the jobs to validate
# the sweep instead of every job: see pipeline/launch/sweeper.py. `hydra/sweeper=basic` restores
# Hydra's own.
_target_: hydra_plugins.lsd_study.CoveringSweeper
max_batch_size: null   # jobs per batch; null: all jobs in one batch
params: null           # sweep parameters, as for the basic sweeper
