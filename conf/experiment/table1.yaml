# @package _global_
# Table 1 of [PAPER]: the constant-velocity corner for the five differentials at the paper's
# three speeds (15 runs). python run.py -m +experiment=table1
defaults:
  - override /manoeuvre: corner

hydra:
  sweeper:
    params:
      diff: open,locked,plate,vc,vcp
      manoeuvre.speed_mps: 15.0,27.5,28.0
