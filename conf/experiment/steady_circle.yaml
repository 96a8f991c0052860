# @package _global_
# Steady-state circular driving (ISO 4138, constant radius) for the seven differentials
# (7 runs). python run.py -m +experiment=steady_circle
defaults:
  - override /manoeuvre: steady_circle

hydra:
  sweeper:
    params:
      diff: open,locked,plate,vc,vcp,torsen,active
