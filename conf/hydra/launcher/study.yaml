# @package hydra.launcher
# The project's launcher (pipeline/launch/launcher.py): Hydra's job semantics, one composition per
# config structure, workers for the whole sweep. hydra/launcher=basic (or joblib_local,
# slurm) brings back Hydra's.
_target_: hydra_plugins.lsd_study.StudyLauncher
n_jobs: -1   # worker processes, as joblib's: -1 every core, 1 in the launching process
