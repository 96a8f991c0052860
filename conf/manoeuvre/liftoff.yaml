# Power-off reaction in a turn, constant-radius method after ISO 9816:2018
# (lsd_core/manoeuvres/liftoff.py); +experiment=liftoff sweeps the initial lateral acceleration.
kind: liftoff
radius_m: 40.0                          # the test circle (ISO 9816's constant-radius method)
direction: -1                           # right-hand, as the skid pan: the inner wheel is FR
initial_lateral_acceleration_mps2: 8.0  # sets the speed, sqrt(a_y R); ISO: from 4 m/s^2 up
hold_time_s: 3.0                        # steady circular run before the release (t0)
response_time_s: 1.0                    # ISO 9816 reads the reaction at t0 + 1 s
run_after_release_s: 2.0                # the run goes on to t0 + 2 s
max_path_error_m: 0.5                   # off the circle before t0: the start was not steady
