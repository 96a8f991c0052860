# @package _global_
# Lift-off in a turn (ISO 9816, constant radius) for the seven differentials, from 4 m/s^2 of
# initial lateral acceleration to near the limit in 1 m/s^2 steps (clause 8.2), each level in
# clause 8.2's gear and in the gear above: so wherever the next level needs a higher gear,
# the level before it is run in both gears, as the clause asks (154 runs; a level a car
# cannot hold is a failed row). python run.py -m +experiment=liftoff
defaults:
  - override /manoeuvre: liftoff

hydra:
  sweeper:
    params:
      diff: open,locked,plate,vc,vcp,torsen,active
      manoeuvre.initial_lateral_acceleration_mps2: range(4.0,15.0,1.0)
      manoeuvre.gear_above_rule: 0,1
