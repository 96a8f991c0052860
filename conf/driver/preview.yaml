# Path-following driver ([PAPER] Sec. 3: path preview steering, PI throttle with slip
# saturation): curvature feedforward previewed over a window ahead plus lookahead feedback
# (Kapania and Gerdes, VSD 53 (2015)), tuned to hold the 50 m bend and the 30 m skid pan within
# 0.2 m wherever the car has the grip (tests/test_simulate.py).
path_error_gain_radpm: 0.15            # K_p (Kapania and Gerdes: 0.053 rad/m with x_la 14.2 m)
lookahead_distance_m: 30.0             # x_la: damps the lateral error through the course error
feedforward_window_s: [0.0, 0.25]      # the curvature ahead, averaged over this preview: turn-in ramp
understeer_gradient_degpg: 0.5         # K_ug of the driver's steady-state model (the integral trims)
path_error_integral_gain_radpms: 0.3   # removes the steady offset on long bends and the skid pan (0.15 left 0.03 m wide)
path_error_integral_time_s: 5.0        # leak: the integral forgets a bend within seconds
steer_limit_deg: 25.0                  # road wheel lock of a racing rack
steer_time_constant_s: 0.03            # driver and steering response lag
front_slip_limit_factor: 1.032         # [CAL] front slip up to 1.03 x the peak slip angle at the mean front load
speed_kp_per_mps: 0.3                  # throttle per m/s of speed error
speed_ki_per_m: 0.3                    # throttle per m of integrated speed error
speed_integral_band_mps: 1.0           # the integral moves only this close to the target
slip_saturation_gain: 4.0              # slip saturation PI: throttle scale per unit of kappa / kappa_peak - 1
slip_saturation_rate_per_s: 10.0       # and its integral: holds a spinning tyre at its peak slip
upshift_rpm: 8300.0                    # just under the 8500 rpm limiter
downshift_rpm: 4000.0                  # below the torque band
