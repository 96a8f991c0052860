# @package hydra.launcher
# Local parallel runs: python run.py -m hydra/launcher=joblib_local hydra.launcher.n_jobs=2 ...
defaults:
  - joblib
n_jobs: 2        # one worker per core on the 2-core reference machine
