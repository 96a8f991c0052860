# Straight-line acceleration on split friction (lsd_core/manoeuvres/split_mu.py).
kind: split_mu
length_m: 100.0               # the test lane
initial_speed_mps: 5.0        # rolling start, first gear
low_friction_scale: 0.3       # left wheels: wet painted line or ice against dry asphalt
acceleration_request_g: 1.5   # beyond traction: full throttle but for the slip saturation
max_path_error_m: 1.5         # out of a 3.5 m lane: the driver lost it
time_limit_s: 30.0            # bound on the run
