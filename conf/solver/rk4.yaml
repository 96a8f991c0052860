# Fixed-step classical Runge-Kutta (see lsd_core/simulate.py for the stability argument).
# 2.5 ms is converged: against 0.25 ms the corner time is off by < 0.03 ms and the peak
# lateral acceleration by < 0.001 m/s^2; results are unchanged to 0.1 ms and 0.001 m/s^2
# from 2 to 4 ms and first move at 5 ms (skid pan limit, open diff: -0.04 m/s^2), so the
# default keeps a factor 2 from there (benchmarks/ has the curve).
dt_s: 0.0025           # integration step
log_interval_s: 0.01   # time-series rate, 100 Hz (every 4th step): smooth figures, small files
