# Power-off reaction in a turn, constant-radius method after ISO 9816:2018
# (lsd_core/manoeuvres/liftoff.py); +experiment=liftoff sweeps the initial lateral acceleration.
kind: liftoff
radius_m: 40.0                          # the test circle (ISO 9816's constant-radius method)
direction: -1                           # right-hand, as the skid pan: the inner wheel is FR
initial_lateral_acceleration_mps2: 8.0  # sets the speed, sqrt(a_y R); ISO: from 4 m/s^2 up
gear_above_rule: 0                      # 0: clause 8.2's gear (lowest but first, engine <= 80 % of its max-power speed); 1: the gear above
hold_time_s: 3.0                        # steady circular run before the release (t0)
response_times_s: [1.0]                 # tn - t0: ISO 9816 reads the reaction at t0 + 1 s (the summary: the first; the report: each)
observation_period_s: 3.0               # beta_max over t0 .. t0 + 3 s (ISO 9816 Annex B, Fig. B.2's observation period)
run_after_release_s: 3.0                # the run goes on to the observation period's end
max_path_error_m: 0.5                   # off the circle before t0: the start was not steady
