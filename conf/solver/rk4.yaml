# Fixed-step classical Runge-Kutta (see lsd_core/simulate.py for why 1 ms is stable and
# converged: halving it moves the corner time < 0.1 ms, benchmarks/ has the curve).
dt_s: 0.001            # integration step
log_interval_s: 0.01   # time-series rate, 100 Hz: smooth figures, small files
