# Fixed-step classical Runge-Kutta (see lsd_core/simulate.py for why the step is stable).
# 2 ms is converged: halving it moves the corner time by < 0.05 ms and the peak lateral
# acceleration by < 0.001 m/s^2, the skid pan limit by < 0.001 m/s^2 (benchmarks/ has the curve).
dt_s: 0.002            # integration step
log_interval_s: 0.01   # time-series rate, 100 Hz: smooth figures, small files
