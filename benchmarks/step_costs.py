"""Where an integration step's time goes: the compiled parts of a step timed one by one.

Each part is called in a compiled loop at one state, a steady turn on the limit (the 12 m/s^2
lift-off start, VCP): one RHS evaluation (``lsd_core.vehicle.derivatives``; a step makes four),
its four Magic Formula evaluations, the driver, the path projection and a time-series row (at
the lift-off's 5 ms step every second step), and the C library's elementary functions the tyre
model calls (about 25 a tyre and RHS evaluation); and the projection on a circuit's race line
of hundreds of arcs, which searches a window about the car's last distance. Best of five loops
of ``N_CALLS``; part of ``bench.py``.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
from numba import njit

from lsd_core import simulate as sim
from lsd_core.path import project
from lsd_core.track import lap_path, read_circuit
from lsd_core.tyre import road_tyre_forces
from lsd_core.vehicle import A_ALPHA, A_FZ, A_KAPPA, Commands, derivatives

N_CALLS = 20000
TRACKS = Path(__file__).resolve().parent.parent / "conf" / "track" / "tum"


@njit
def _rhs(car, tyre, diff, state, commands, dstate, aux, n):
    acc = 0.0
    for _ in range(n):
        derivatives(car, tyre, diff, state, commands, 0, dstate, aux)
        acc += dstate[0]
    return acc


@njit
def _four_tyres(car, tyre, aux, n):
    acc = 0.0
    for _ in range(n):
        for i in range(4):
            acc += road_tyre_forces(tyre, car.road_friction_scale[i], aux[A_FZ + i],
                                    aux[A_KAPPA + i], aux[A_ALPHA + i], 0.0, 25.0, i % 2 == 1)[1]
    return acc


@njit
def _driver(path, gains, car, tyre, state, aux, n):
    acc = 0.0
    memory = sim.DriverState(2, 0.0, 0.0, 1.0, 1.0, 0.0, math.nan)
    where = project(path, state[sim.X], state[sim.Y], 0.0)
    for _ in range(n):
        task = sim.DriverTask(where, 25.0, math.nan, False, False, False)
        commands, _, _ = sim._driver_step(path, gains, car, tyre, state, aux, task, 0.0025,
                                          memory)
        acc += commands.steer_rad
    return acc


@njit
def _projection(path, x_m, y_m, s_hint_m, n):
    acc = 0.0
    for i in range(n):
        acc += project(path, x_m + i * 1e-9, y_m, s_hint_m)[0]
    return acc


def _on_a_lap(circuit, search_m: float) -> tuple:
    """Arguments of :func:`_projection` on a lap of ``circuit``, 1 m left of the line 1,234 m
    into the lap, the hint 0.1 m behind (a step's travel)."""
    path, line_s_m = lap_path(circuit, 300.0, 200.0, search_m)
    s = line_s_m + 1234.0
    x, y, heading = path.point(s)
    return path, x - math.sin(heading), y + math.cos(heading), s - 0.1


@njit
def _log_row(row, car, tyre, diff, state, aux, n):
    for _ in range(n):
        sim._log_row(row, car, tyre, diff, state, aux,
                     sim.Sample(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2, 0))
    return row[0]


def _libm(function):
    """A loop of ``function`` over arguments spread across [-1.5, 1.5)."""
    @njit
    def loop(n):
        acc = 0.0
        for i in range(n):
            acc += function(-1.5 + 3.0 * i / n)
        return acc
    return loop


def _ns_per_call(loop, args: tuple) -> float:
    """Best of five: ``loop(*args, N_CALLS)`` over N_CALLS, after a compiling call."""
    loop(*args, 10)
    best = math.inf
    for _ in range(5):
        start = time.perf_counter()
        loop(*args, N_CALLS)
        best = min(best, time.perf_counter() - start)
    return best / N_CALLS * 1e9


def step_costs() -> dict:
    """ns per call of each compiled part of a step, and the step they add up to."""
    from pipeline.build import compose_inputs

    inputs = compose_inputs("diff=vcp", "manoeuvre=liftoff")
    car = inputs.vehicle.constants(inputs.tyre.unloaded_radius_m, inputs.tyre.vx_low_mps,
                                   inputs.driver.steer_time_constant_s,
                                   inputs.manoeuvre.road_friction_scale())
    diff, tyre = inputs.diff.model(), inputs.tyre.coefficients
    start = sim._start(car, inputs.tyre, diff, inputs.driver, inputs.manoeuvre,
                       inputs.manoeuvre.model_for(car, inputs.tyre))
    state, path, gains = start.state, inputs.manoeuvre.path(), inputs.driver.gains()
    dstate, aux, row = np.empty(sim.N_STATE), np.empty(sim.N_AUX), np.empty(sim.N_CHANNELS)
    brands_hatch = read_circuit(TRACKS / "BrandsHatch_track.csv",
                                TRACKS / "BrandsHatch_raceline.csv")  # biarcs every 2.5 m
    commands = Commands(state[sim.STEER], 0.3, 0.0, car.overall_ratios[start.gear], math.nan)
    derivatives(car, tyre, diff, state, commands, 0, dstate, aux)  # the slips and loads
    parts = {
        "one RHS evaluation (derivatives)": (_rhs, (car, tyre, diff, state, commands, dstate,
                                                   aux)),
        "  its four Magic Formula evaluations": (_four_tyres, (car, tyre, aux)),
        "driver (path steer, PI throttle, slip saturation, gear)": (
            _driver, (path, gains, car, tyre, state, aux)),
        "path projection": (_projection, (path, state[sim.X], state[sim.Y], 0.0)),
        "  on a circuit (Brands Hatch, 1,554 arcs), 10 m window": (
            _projection, _on_a_lap(brands_hatch, 10.0)),
        "  on a circuit, 50 m window": (_projection, _on_a_lap(brands_hatch, 50.0)),
        "time-series row": (_log_row, (row, car, tyre, diff, state, aux)),
    }
    out = {f"{name}_ns": _ns_per_call(loop, args) for name, (loop, args) in parts.items()}
    every = inputs.solver.log_every
    out[f"step: 4 RHS + driver + projection + row / {every}_ns"] = (
        4 * out["one RHS evaluation (derivatives)_ns"]
        + out["driver (path steer, PI throttle, slip saturation, gear)_ns"]
        + out["path projection_ns"] + out["time-series row_ns"] / every)
    for name in ("atan", "sin", "cos", "tan", "exp"):
        out[f"C library {name}_ns"] = _ns_per_call(_libm(getattr(math, name)), ())
    return out
