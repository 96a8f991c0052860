# @package _global_
# Split-friction acceleration (left wheels at 0.3 of the tyre's friction) for the seven
# differentials (7 runs). python run.py -m +experiment=split_mu
defaults:
  - override /manoeuvre: split_mu

hydra:
  sweeper:
    params:
      diff: open,locked,plate,vc,vcp,torsen,active
