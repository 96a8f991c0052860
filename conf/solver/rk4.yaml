# Fixed-step Runge-Kutta: classical RK4, a wheel's lagging slip by ETDRK4 where its decay is
# faster than RK4 follows (lsd_core/simulate.py). Each manoeuvre's step against the numerics'
# accuracy budget (the same config with the car at 0.25 ms, its driver at 400 Hz: python -m
# pipeline.accuracy; docs/benchmarks.md): the corner's, the lift-off's and the steady circle's
# the largest that divides the log interval and keeps every result inside it with a margin;
# the others' 2.5 ms, where five times at the slip saturations' cycles are still outside it
# (split friction, laps) and the skid pan's open car at 5 ms (docs/benchmarks.md).
dt_s: null             # integration step (s); null: the manoeuvre's step from step_s
step_s:                # each manoeuvre kind's step (s); the driver samples every step
  corner: 0.005        # inside the budget to 7.5 ms (at 10 ms not at 28 m/s)
  liftoff: 0.005       # inside it to 7.5 ms (not at 10 ms: at 6 m/s^2)
  skidpan: 0.0025      # at 5 ms the open car's limit is outside the budget (+0.026 m/s^2)
  split_mu: 0.0025
  steady_circle: 0.005  # inside the budget to 10 ms (its limit the 0.1 s mean)
  braking: 0.0025      # outside the budget at 5 ms (the split-friction stops: +0.9 m)
  lap: 0.0025          # outside at 5 ms (laps +5 to +15 ms)
log_interval_s: 0.01   # time-series rate, 100 Hz: smooth figures, small files
