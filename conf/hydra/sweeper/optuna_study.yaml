# @package hydra.sweeper
# The project's Optuna study (pipeline/optimise.py): ask-and-tell on current Optuna, the study
# kept in SQLite under the sweep folder (resumable). Names as Hydra's Optuna sweeper's.
_target_: hydra_plugins.lsd_study.OptunaStudySweeper
n_trials: 20          # trials in all (a rerun continues to this many)
n_jobs: 2             # trials asked and launched at a time (the launcher's workers run them)
study_name: lsd-study
storage: null         # null: sqlite:///<sweep dir>/optuna.db; or a database URL to share
sampler:
  name: nsga2         # NSGA-II (several objectives; Deb et al. 2002) or tpe
  seed: 1             # fixed: the same seed gives the same trials
  population_size: 20 # NSGA-II generation size
  crossover: sbx      # NSGA-II: sbx (simulated binary, Deb et al. 2002) or uniform (twice
                      # the repeated setups: pipeline/optimise.py)
params: {}            # search space: key: interval(a, b) | int(interval(a, b)) | choice(...);
                      # null drops a key a preset inherited; a sweep on the command line adds one
