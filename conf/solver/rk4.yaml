# Fixed-step classical Runge-Kutta (see lsd_core/simulate.py for the stability argument).
# Against the same configs at 0.25 ms, the driver still sampled every 2.5 ms
# (driver.sample_time_s; python -m pipeline.accuracy, docs/benchmarks.md), 1,403 of the 1,414
# numbers of the paper study, the standard tests and the laps are within the budget at 2.5 ms
# (times 1 ms, lateral accelerations 0.01 m/s^2, characteristic values 0.5 %); outside it: the
# open and plate cars' skid pan and steady circle limits (0.01-0.07 m/s^2: the inner front
# nearly unloaded, spinning), the controlled clutch's split-friction time (2.8 ms) and three
# laps (1.4-4.7 ms: the Torsen at Brands Hatch, the open and VC cars at Oschersleben).
dt_s: 0.0025           # integration step
log_interval_s: 0.01   # time-series rate, 100 Hz (every 4th step): smooth figures, small files
