# Path-following driver ([PAPER] Sec. 3: path preview steering, PI throttle with slip
# saturation): curvature feedforward previewed over a window ahead plus lookahead feedback
# (Kapania and Gerdes, VSD 53 (2015)) and yaw rate feedback, tuned to hold the 50 m bend and the
# 30 m skid pan within 0.2 m wherever the car has the grip (tests/test_simulate.py). No limit
# on the slip angle it steers the front tyres to, as the paper's driver.
path_error_gain_radpm: 0.15            # K_p at the reference speed (Kapania and Gerdes: 0.053 rad/m with x_la 14.2 m)
lookahead_distance_m: 30.0             # x_la at the reference speed (a preview of 1.09 s): damps the lateral error through the course error
feedforward_window_s: [0.0, 0.22]      # the curvature ahead, averaged over this preview (the turn-in ramp): 0.20-0.22 s hold the 27.5 m/s bend closest (0.142-0.144 m; 0.25 s: 0.165, 0.15 s: 0.151), the longest of them for the gentlest turn-in
understeer_gradient_degpg: 0.5         # K_ug of the driver's steady-state model (the integral trims)
yaw_rate_gain_s: 0.3                   # K_r: rad of steer per rad/s of yaw rate beyond the line's (V kappa_ahead): damps the car-driver loop on the limit (0.1 left the locked car swinging by 6.5 deg at 27.5 m/s, 0.5 steers the open car off its line); a yaw rate state feedback, as linear optimal preview drivers have (Sharp, Casanova and Symonds, VSD 33 (2000))
path_error_integral_gain_radpms: 0.1   # at the reference speed; trims the steady offset on long bends and the skid pan; 0.3 adds a slow swing after turn-in
path_error_integral_time_s: 5.0        # leak: the integral forgets a bend within seconds
gain_reference_speed_mps: 27.5         # the three path gains above hold at this speed (the paper's limit corner); elsewhere K_p and K_I scale with (L + K_ug V^2) / V^2 and x_la with V, so a metre of error asks for the same lateral acceleration and decays over the same preview time at every speed (fixed gains at 15 m/s asked a third of it and let the locked car run 0.11 m wide, 3.8 ms slower; 0: fixed)
course_sideslip_model_share: 0.2       # the lookahead's course chi = psi + beta with this share of beta from the path's steady-state sideslip (Kapania and Gerdes' design: 1) and the rest the car's own (0: the car's own alone): the car's sideslip swings with its yaw on the limit and feeds the swing back into the steer, the model's follows the path; 0.2, the least share that holds each biasing car's 27.5 m/s steer within 0.25 deg (0.1: 0.73 deg; 0: 1.4 deg at 1.2 Hz), while the line stays within 0.2 m (0.5: 0.25-0.29 m at 27.5 m/s) (docs/reproduction.md)
steer_limit_deg: 25.0                  # road wheel lock of a racing rack
steer_time_constant_s: 0.03            # driver and steering response lag
front_slip_limit_factor: 0.0           # off: the paper's driver has no slip-angle limit (an option: > 0)
speed_kp_per_mps: 0.3                  # throttle per m/s of speed error
speed_ki_per_m: 0.3                    # throttle per m of integrated speed error
speed_integral_band_mps: 1.0           # the integral moves only this close to the target
slip_saturation_gain: 4.0              # slip saturation PI: throttle scale per unit of kappa / kappa_peak - 1
slip_saturation_rate_per_s: 10.0       # and its integral: holds a spinning tyre at its peak slip
brake_slip_saturation: true            # the same on the brake pedal (threshold braking); false: wheels lock
brake_slip_saturation_gain: 1.0        # a quarter of the throttle's: 3 kN m of brake on a wheel out of gear (1 kg m^2) is a 4x faster loop (4 limit-cycles in neutral, stops 4 % longer)
sample_time_s: 0.0                    # 0: the driver, its slip saturations and a controlled clutch's controller sampled every integration step (200 Hz at the corner's 5 ms step, 400 Hz at 2.5 ms: conf/solver); a time (a whole number of steps) keeps the controller while the step is refined
upshift_rpm: 8300.0                    # just under the 8500 rpm limiter
downshift_rpm: 4000.0                  # below the torque band
