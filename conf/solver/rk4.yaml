# Fixed-step Runge-Kutta: classical RK4, a wheel's lagging slip by ETDRK4 where its decay is
# faster than RK4 follows (lsd_core/simulate.py). Each manoeuvre's step against the numerics'
# accuracy budget (the same config with the car at 0.25 ms, its driver at 400 Hz: python -m
# pipeline.accuracy; docs/benchmarks.md): the corner's and the lift-off's the largest that
# divides the log interval and keeps every result inside it; the others' 2.5 ms, where eleven
# numbers at the slip saturations' limit cycles are outside it (docs/benchmarks.md).
dt_s: null             # integration step (s); null: the manoeuvre's step from step_s
step_s:                # each manoeuvre kind's step (s); the driver samples every step
  corner: 0.005        # inside the budget to 7.5 ms (at 10 ms not at 28 m/s)
  liftoff: 0.005       # inside it to 7.5 ms (not at 10 ms: at 6 m/s^2)
  skidpan: 0.0025      # finer steps move the limits towards a faster driver's (docs/benchmarks.md)
  split_mu: 0.0025
  steady_circle: 0.0025
  braking: 0.0025      # outside the budget at 5 ms (the split-friction stops: +0.9 m)
  lap: 0.0025          # outside at 5 ms (laps +5 to +15 ms)
log_interval_s: 0.01   # time-series rate, 100 Hz: smooth figures, small files
