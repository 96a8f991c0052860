# Steady-state circular driving, constant radius, continuous slow speed increase, after
# ISO 4138:2021 (lsd_core/manoeuvres/steady_circle.py).
defaults:
  - skidpan
  - _self_
kind: steady_circle
radius_m: 40.0                   # the test circle
initial_speed_mps: 5.0           # 0.6 m/s^2 of lateral acceleration at the start
hold_time_s: 2.0                 # steady start
acceleration_request_g: 0.01     # 0.1 m/s^2: quasi-steady (0.04 m/s^2 of a_y per s at the start)
path_error_limit_m: 0.5          # off the circle: the limit
speed_shortfall_mps: 3.0         # backstop, as the skid pan's
laps: 20.0                       # circle length available (the run covers about 12 laps)
time_limit_s: 400.0              # bound on the run
linear_range_mps2: [1.0, 4.0]    # the understeer gradient's fit: well below the limit
