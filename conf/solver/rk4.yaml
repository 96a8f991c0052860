# Fixed-step Runge-Kutta: classical RK4, a wheel's lagging slip by ETDRK4 where its decay is
# faster than RK4 follows (lsd_core/simulate.py). Each manoeuvre's step against the numerics'
# accuracy budget (the same config with the car at 0.25 ms, its driver at 400 Hz: python -m
# pipeline.accuracy; docs/benchmarks.md): the largest that divides the log interval and keeps
# every result inside it, with a margin of 2 in step where the budget holds at 10 ms.
dt_s: null             # integration step (s); null: the manoeuvre's step from step_s
step_s:                # each manoeuvre kind's step (s); the driver samples every step
  corner: 0.005        # inside the budget to 10 ms
  liftoff: 0.005       # inside it to 7.5 ms (not at 10 ms: path deviation at 6 m/s^2)
  skidpan: 0.0025      # outside it at 5 ms (the open car's limit +0.0104 m/s^2: its slip saturation's cycle, which ends its run, at 200 Hz)
  split_mu: 0.0025     # outside it at 5 ms (times +1.1 to +3.1 ms)
  steady_circle: 0.005  # inside it to 10 ms
  braking: 0.005       # inside it to 10 ms
  lap: 0.0025          # outside it at 5 ms (laps +4 to +12 ms)
log_interval_s: 0.01   # time-series rate, 100 Hz: smooth figures, small files
