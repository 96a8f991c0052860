# @package _global_
# VCP differential setup search: the plate's preload and drive ramp with the viscous
# coupling's fluid, against the same objectives as optimise_plate.
# python -m pipeline.optimise -m +experiment=optimise_vcp
defaults:
  - optimise_plate
  - override /diff: vcp
  - _self_

hydra:
  sweep:
    dir: outputs/optimise/vcp
  sweeper:
    study_name: optimise_vcp
    params:   # coupling fluids from 10,000 to 100,000 cSt are offered (conf/diff/vc.yaml)
      diff.ramp_angle_coast_deg: null
      diff.vc_viscosity_zero_shear_mm2ps: interval(10000.0, 100000.0)
