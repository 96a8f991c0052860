# Electronically controlled clutch differential, lsd_core/differentials/active.py: the plate
# differential's characteristic as the controller's torque map (conf/diff/plate.yaml), plus
# the terms below. Engineering estimates for a front-axle electro-hydraulic clutch unit:
defaults:
  - plate
  - _self_
kind: active
speed_difference_gain_nmsprad: 5.0   # k_omega: +0.5 N m per rpm of wheel speed difference
lateral_gain_nmpmps2: 10.0           # k_ay: +150 N m of locking at 15 m/s^2 (stability on exit)
torque_limit_nm: 1000.0              # T_max: the clutch pack's capacity
actuator_time_constant_s: 0.1        # tau: an electro-hydraulic clutch's response, ~0.1 s
