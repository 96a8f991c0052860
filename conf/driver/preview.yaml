# Path-preview steering (Sharp, Casanova & Symonds 2000) and PI throttle with slip saturation
# ([PAPER] Sec. 3). Tuned here to hold the 50 m bend and the 30 m skid pan within 0.2 m below
# the limit (tests/test_simulate.py).
preview_times_s: [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8]             # preview points, s ahead at speed
preview_gains_radpm: [0.040, 0.035, 0.030, 0.025, 0.020, 0.015, 0.010, 0.005]  # gains falling with distance
heading_gain: 0.0                      # heading error is already in the preview offsets
path_error_integral_gain_radpms: 0.15  # removes the steady offset on long bends and the skid pan
path_error_integral_time_s: 5.0        # leak: the integral forgets a bend within seconds
preview_error_limit_m: 5.0             # saturation of each preview offset
minimum_preview_speed_mps: 5.0         # keeps the preview ahead of the car at low speed
steer_limit_deg: 25.0                  # road wheel lock of a racing rack
steer_time_constant_s: 0.03            # driver and steering response lag
speed_kp_per_mps: 0.3                  # throttle per m/s of speed error
speed_ki_per_m: 0.3                    # throttle per m of integrated speed error
slip_saturation_gain: 4.0              # throttle cut per unit slip ratio beyond the peak
upshift_rpm: 8300.0                    # just under the 8500 rpm limiter
downshift_rpm: 4000.0                  # below the torque band
