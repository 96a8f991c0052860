# @package _global_
# Plate differential setup search: preload and ramp angles against the corner time at 28 m/s,
# the skid pan limit, the lift-off reaction at 12 m/s^2 and the tyres' frictional work.
# python -m pipeline.optimise -m +experiment=optimise_plate
defaults:
  - override /diff: plate

# The manoeuvres each setup runs (overrides onto the composed config) and the objectives: a
# summary number of one of those runs each, and whether less or more is better.
optimise:
  manoeuvres:
    corner: [manoeuvre=corner, manoeuvre.speed_mps=28.0]
    skidpan: [manoeuvre=skidpan]
    liftoff: [manoeuvre=liftoff, manoeuvre.initial_lateral_acceleration_mps2=12.0]
  objectives:
    manoeuvre_time_s: {manoeuvre: corner, direction: minimize}
    lateral_acceleration_limit_mps2: {manoeuvre: skidpan, direction: maximize}
    liftoff_yaw_velocity_ratio: {manoeuvre: liftoff, direction: minimize}   # > 1: tuck-in
    tyre_work_total_j: {manoeuvre: corner, direction: minimize}
  # The setups the best are shown beside, run once per study on the same manoeuvres: each its
  # label in the report and its overrides onto the composed config. Here the paper's plate, VC
  # and VCP differentials (conf/diff).
  references:
    plate: {label: "paper's plate", overrides: [diff=plate]}
    vc: {label: "paper's VC", overrides: [diff=vc]}
    vcp: {label: "paper's VCP", overrides: [diff=vcp]}

hydra:
  sweep:
    dir: outputs/optimise/plate
  sweeper:
    study_name: optimise_plate
    n_trials: 200
    n_jobs: 20        # a generation of NSGA-II asked and launched at a time
    params:   # the ranges racing plate differentials offer (conf/diff/plate.yaml)
      diff.preload_n: interval(0.0, 5000.0)
      diff.ramp_angle_drive_deg: interval(30.0, 80.0)
      diff.ramp_angle_coast_deg: interval(30.0, 80.0)
