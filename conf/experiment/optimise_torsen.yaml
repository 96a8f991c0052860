# @package _global_
# Torque-sensing differential setup search: drive and coast torque bias ratios, against the
# same objectives as optimise_plate. python -m pipeline.optimise -m
# +experiment=optimise_torsen
defaults:
  - optimise_plate
  - override /diff: torsen
  - _self_

hydra:
  sweep:
    dir: outputs/optimise/torsen
  sweeper:
    study_name: optimise_torsen
    params:   # helical gear sets give bias ratios of about 1.5 to 4 (conf/diff/torsen.yaml)
      diff.preload_n: null
      diff.ramp_angle_drive_deg: null
      diff.ramp_angle_coast_deg: null
      diff.torque_bias_ratio_drive: interval(1.5, 4.0)
      diff.torque_bias_ratio_coast: interval(1.5, 4.0)
