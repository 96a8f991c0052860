# @package hydra.callbacks
# The sweep summary at a multirun's end, the failed jobs listed and exit status 1 if any
# (pipeline/launch/jobs.py). The setup optimisation (conf/optimise.yaml) keeps its own records instead.
sweep_summary:
  _target_: pipeline.launch.jobs.SweepSummary
