# @package _global_
# The skid pan of [PAPER] Sec. 4.1 for the five differentials (5 runs).
# python run.py -m +experiment=skidpan
defaults:
  - override /manoeuvre: skidpan

hydra:
  sweeper:
    params:
      diff: open,locked,plate,vc,vcp
