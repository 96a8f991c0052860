# @package _global_
# Plate differential setup search on a flying lap of Brands Hatch GP (track=oschersleben for
# the other circuit): preload and ramp angles against the lap time and the tyres' frictional
# work over the lap. python -m pipeline.optimise -m +experiment=optimise_plate_lap
defaults:
  - override /diff: plate

optimise:
  manoeuvres:
    lap: [manoeuvre=lap]
  objectives:
    lap_time_s: {manoeuvre: lap, direction: minimize}
    lap_tyre_work_j: {manoeuvre: lap, direction: minimize}
  # the setups the best are shown beside (conf/diff): no differential and the paper's three
  references:
    open: {label: "open", overrides: [diff=open]}
    plate: {label: "paper's plate", overrides: [diff=plate]}
    vc: {label: "paper's VC", overrides: [diff=vc]}
    vcp: {label: "paper's VCP", overrides: [diff=vcp]}

hydra:
  sweep:
    dir: outputs/optimise/plate_lap
  sweeper:
    study_name: optimise_plate_lap
    n_trials: 100     # a lap is about half a second of simulation on one core
    n_jobs: 20        # a generation of NSGA-II asked and launched at a time
    params:   # the ranges racing plate differentials offer (conf/diff/plate.yaml)
      diff.preload_n: interval(0.0, 5000.0)
      diff.ramp_angle_drive_deg: interval(30.0, 80.0)
      diff.ramp_angle_coast_deg: interval(30.0, 80.0)
