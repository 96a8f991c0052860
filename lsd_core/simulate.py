"""Run a manoeuvre: fixed-step integration of the car, driver and differential.

Scheme: classical 4th-order Runge-Kutta with a fixed step (default 2.5 ms, conf/solver).
Deterministic: the same inputs give the same bits. Per step, in this order:

1. the driver samples the state (path preview, PI throttle with slip saturation on the
   previous step's slip, gear) and its commands are held over the step;
2. the derivative at the step start gives the differential's hold torque and capacity, and
   :func:`lsd_core.differential.next_lock_mode` sets the stick/slip mode for the step (when
   it changes, or the wheel speeds are merged on sticking, the derivative is evaluated again);
3. the four RK4 stages are taken with that mode held, so the mode never chatters inside a step.

Why it is stable: the stiffest modes are the wheel-spin modes, with time constant
J_w V / (K_x R^2) (a few ms at the manoeuvres' speeds for these tyres, shorter at low speed
and high load; near the force peak the slip stiffness, and with it the mode's stiffness,
falls), to be kept inside RK4's stability limit |lambda dt| < 2.78; lock-up is a mode switch,
not a stiff spring, so a locked pair adds no stiff mode; the steering lag (30 ms) and the
load-transfer filters (20 ms) are slow by comparison. Empirically the corner and skid pan
results do not change between 2 and 4 ms and first move at 5 ms; the default 2.5 ms keeps a
factor 2 from there. The tests check step convergence.

Runs end with status ``ok`` (corner finished, skid pan limit reached) or ``failed`` with a
reason (path error exceeded, spin, non-finite state, time limit, path end), never a hang: the
step count is bounded by the time limit.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from lsd_core.compiled import jit
from lsd_core.differential import STUCK, Differential, next_lock_mode
from lsd_core.driver import (
    RADPS_PER_RPM,
    DriverParams,
    preview_steer_rad,
    select_gear,
    starting_gear,
    throttle_update,
)
from lsd_core.manoeuvre import ManoeuvreParams
from lsd_core.params import ParameterError, check_fields
from lsd_core.path import project
from lsd_core.tyre import (
    MagicFormula,
    mf_forces_scalar,
    peak_friction_scalar,
    peak_slip_ratio_scalar,
)
from lsd_core.vehicle import (
    A_ALPHA,
    A_AX,
    A_AY,
    A_ENGINE,
    A_FX,
    A_FY,
    A_FZ,
    A_KAPPA,
    A_MDIFF,
    A_MTOTAL,
    A_TBIAS,
    A_TD,
    A_TLOCK,
    A_TROAD,
    AYF,
    GRAVITY_MPS2,
    N_AUX,
    N_STATE,
    PHI,
    PSI,
    STEER,
    VX,
    VY,
    W_FL,
    W_FR,
    R,
    VehicleParams,
    X,
    Y,
    derivatives,
    engine_torque_nm,
    wheel_loads_n,
)

WHEELS = ("fl", "fr", "rl", "rr")
CHANNELS = (
    "time_s", "x_m", "y_m", "heading_rad", "distance_m", "speed_mps", "target_speed_mps",
    "longitudinal_acceleration_mps2", "lateral_acceleration_mps2", "yaw_rate_radps",
    "sideslip_rad", "roll_rad", "road_wheel_angle_rad", "throttle", "gear",
    "engine_speed_radps", "path_error_m",
    *(f"wheel_speed_{w}_radps" for w in WHEELS), *(f"slip_ratio_{w}" for w in WHEELS),
    *(f"slip_angle_{w}_rad" for w in WHEELS), *(f"fx_{w}_n" for w in WHEELS),
    *(f"fy_{w}_n" for w in WHEELS), *(f"fz_{w}_n" for w in WHEELS),
    "diff_input_torque_nm", "diff_locking_torque_nm", "diff_bias_torque_nm", "diff_locked",
    "diff_yaw_moment_nm", "total_yaw_moment_nm",
    *(f"fx_peak_{w}_n" for w in WHEELS), *(f"fy_peak_{w}_n" for w in WHEELS),
)
N_CHANNELS = len(CHANNELS)

# end reasons of the compiled loop
RUNNING, FINISHED, LIMIT_PATH, LIMIT_SPEED, FAIL_PATH, FAIL_SPIN, FAIL_NAN, FAIL_TIME, \
    FAIL_PATH_END = range(9)
REASONS = {
    FINISHED: "", LIMIT_PATH: "", LIMIT_SPEED: "",
    FAIL_PATH: "path error exceeded", FAIL_SPIN: "spin (sideslip above 30 degrees)",
    FAIL_NAN: "non-finite state", FAIL_TIME: "time limit reached",
    FAIL_PATH_END: "reached the end of the path",
}
# events
EV_LOCK, EV_UNLOCK, EV_GEAR = 1, 2, 3
SPIN_SIDESLIP_RAD = math.radians(30.0)


@dataclass(frozen=True)
class SolverParams:
    """Integration settings."""

    dt_s: float
    log_interval_s: float

    prefix: ClassVar[str] = "solver"

    def __post_init__(self) -> None:
        check_fields(self, self.prefix, {"dt_s": (0.0, 0.01, True, False, "s"),
                                         "log_interval_s": (0.0, 1.0, True, False, "s")})
        ratio = self.log_interval_s / self.dt_s
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ParameterError(f"{self.prefix}.log_interval_s", self.log_interval_s,
                                 f"must be a whole multiple of dt_s={self.dt_s:g}")

    @property
    def log_every(self) -> int:
        return round(self.log_interval_s / self.dt_s)


@dataclass(frozen=True)
class Summary:
    """The run's headline numbers (NaN where a number does not apply)."""

    status: str
    error: str
    manoeuvre_time_s: float
    peak_lateral_acceleration_mps2: float
    lateral_acceleration_limit_mps2: float
    max_path_error_m: float
    sim_wall_time_s: float
    end_time_s: float


@dataclass(frozen=True)
class SimulationResult:
    """Time series (SI units, one array per channel of :data:`CHANNELS`), events, summary."""

    channels: dict[str, np.ndarray]
    events: list[tuple[float, str, int]]
    summary: Summary
    steps: int = 0
    derivative_evaluations: int = 0
    initial_state: np.ndarray = field(default_factory=lambda: np.zeros(0))


@jit
def _log_row(row, tyre, t, state, aux, s, e, target, throttle, gear, mode, spool):
    """One time-series row; the fx_peak/fy_peak channels are each tyre's pure-slip peak forces
    at its current load (its friction limit, for the force-saturation figures)."""
    vx, vy = state[VX], state[VY]
    values = (t, state[X], state[Y], state[PSI], s, math.hypot(vx, vy), target, aux[A_AX],
              aux[A_AY], state[R], math.atan2(vy, max(abs(vx), 1e-9)), state[PHI],
              state[STEER], throttle, gear + 1.0, aux[A_ENGINE], e)
    for k in range(len(values)):
        row[k] = values[k]
    k = len(values)
    for i in range(4):
        row[k + i] = state[W_FL + i]
        row[k + 4 + i] = aux[A_KAPPA + i]
        row[k + 8 + i] = aux[A_ALPHA + i]
        row[k + 12 + i] = aux[A_FX + i]
        row[k + 16 + i] = aux[A_FY + i]
        row[k + 20 + i] = aux[A_FZ + i]
    k += 24
    row[k] = aux[A_TD]
    row[k + 1] = abs(aux[A_TBIAS]) if spool else aux[A_TLOCK]
    row[k + 2] = aux[A_TBIAS]
    row[k + 3] = 1.0 if mode == STUCK else 0.0
    row[k + 4] = aux[A_MDIFF]
    row[k + 5] = aux[A_MTOTAL]
    k += 6
    for i in range(4):
        fz = max(aux[A_FZ + i], 1.0)
        mu_x, mu_y = peak_friction_scalar(tyre, fz)
        row[k + i] = mu_x * max(aux[A_FZ + i], 0.0)
        row[k + 4 + i] = mu_y * max(aux[A_FZ + i], 0.0)


@jit
def _run(c, tyre, state, path, driver_arrays, driver_scalars, overall_ratios, spool,
         table_start, table_step, table_step_w, table, engine_speed, engine_full, engine_coast,
         is_corner, target0, accel_request, hold_time, max_path_error, path_limit, shortfall,
         time_limit, dt, log_every, log, events, integral0, gear0):
    """The compiled integration loop; returns end code, counters and headline numbers."""
    x0, y0, h0, seg_len, curv, s0 = path
    preview_times, preview_gains = driver_arrays
    (heading_gain, error_limit, min_speed, steer_limit, kp, ki, sat_gain, upshift,
     downshift, steer_ki, steer_leak_s) = driver_scalars
    total_length = s0[s0.size - 1] + seg_len[seg_len.size - 1]
    k1, k2, k3, k4 = (np.empty(N_STATE), np.empty(N_STATE), np.empty(N_STATE),
                      np.empty(N_STATE))
    tmp = np.empty(N_STATE)
    aux = np.empty(N_AUX)
    scratch = np.empty(N_AUX)
    mode = STUCK
    gear = gear0
    integral = integral0
    error_integral = 0.0
    throttle = 0.0
    s_prev = 0.0
    t_prev = 0.0
    n_log = 0
    n_events = 0
    n_eval = 0
    end = RUNNING
    finish_time = math.nan
    peak_ay = 0.0
    limit_ay = math.nan
    max_error = 0.0
    max_steps = math.ceil(time_limit / dt)
    # slip state for the first throttle sample
    derivatives(c, tyre, state, state[STEER], 0.0, overall_ratios[gear], mode, spool,
                table_start, table_step, table_step_w, table, engine_speed, engine_full,
                engine_coast, k1, aux)
    n_eval += 1
    step = 0
    for step in range(max_steps + 1):
        t = step * dt
        for i in range(N_STATE):
            if not math.isfinite(state[i]):
                end = FAIL_NAN
        if end != RUNNING:
            break
        s, e, path_heading, _ = project(x0, y0, h0, seg_len, curv, s0, state[X], state[Y],
                                        s_prev)
        if is_corner and s >= total_length:
            finish_time = t_prev + dt * (total_length - s_prev) / (s - s_prev)
            end = FINISHED
            break
        if not is_corner and s >= total_length:
            end = FAIL_PATH_END
            break
        if abs(math.atan2(state[VY], max(abs(state[VX]), 1e-9))) > SPIN_SIDESLIP_RAD:
            end = FAIL_SPIN
            break
        if step == max_steps:
            end = FAIL_TIME
            break
        holding = t < hold_time
        if is_corner:
            max_error = max(max_error, abs(e))
            if abs(e) > max_path_error:
                end = FAIL_PATH
                break
        elif not holding:
            if abs(e) > path_limit:
                end = LIMIT_PATH
                break
            max_error = max(max_error, abs(e))
        target = target0 + accel_request * max(0.0, t - hold_time)
        speed = math.hypot(state[VX], state[VY])
        if not is_corner and not holding and target - speed > shortfall:
            end = LIMIT_SPEED
            break
        # driver, sampled at the step start
        steer_cmd = preview_steer_rad(x0, y0, h0, seg_len, curv, s0, state[X], state[Y],
                                      state[PSI], speed, s, path_heading, preview_times,
                                      preview_gains, heading_gain, error_limit, min_speed,
                                      steer_limit, steer_ki, error_integral)
        if abs(steer_cmd) < steer_limit:
            error_integral += (e - error_integral / steer_leak_s) * dt
        slip_over_peak = max(aux[A_KAPPA] / peak_slip_ratio_scalar(tyre, max(aux[A_FZ], 1.0)),
                             aux[A_KAPPA + 1] / peak_slip_ratio_scalar(tyre,
                                                                     max(aux[A_FZ + 1], 1.0)))
        throttle, integral = throttle_update(target - speed, integral, dt, kp, ki,
                                             slip_over_peak, sat_gain)
        new_gear = select_gear(gear, 0.5 * (state[W_FL] + state[W_FR]), overall_ratios,
                               upshift, downshift)
        if new_gear != gear and n_events < events.shape[0]:
            events[n_events, 0], events[n_events, 1], events[n_events, 2] = t, EV_GEAR, \
                new_gear + 1
            n_events += 1
        gear = new_gear
        ratio = overall_ratios[gear]
        # derivative at the step start, and the lock mode for this step
        derivatives(c, tyre, state, steer_cmd, throttle, ratio, mode, spool, table_start,
                    table_step, table_step_w, table, engine_speed, engine_full, engine_coast,
                    k1, aux)
        n_eval += 1
        if not spool:
            new_mode, w_l, w_r = next_lock_mode(mode, state[W_FL], state[W_FR],
                                                aux[A_TROAD], aux[A_TROAD + 1], aux[A_TLOCK])
            if new_mode != mode or w_l != state[W_FL] or w_r != state[W_FR]:
                if (new_mode == STUCK) != (mode == STUCK) and n_events < events.shape[0]:
                    events[n_events, 0] = t
                    events[n_events, 1] = EV_LOCK if new_mode == STUCK else EV_UNLOCK
                    events[n_events, 2] = new_mode
                    n_events += 1
                mode = new_mode
                state[W_FL], state[W_FR] = w_l, w_r
                derivatives(c, tyre, state, steer_cmd, throttle, ratio, mode, spool,
                            table_start, table_step, table_step_w, table, engine_speed,
                            engine_full, engine_coast, k1, aux)
                n_eval += 1
        peak_ay = max(peak_ay, abs(aux[A_AY]))
        if not is_corner and not holding:
            limit_ay = abs(aux[A_AY]) if math.isnan(limit_ay) else max(limit_ay, abs(aux[A_AY]))
        if step % log_every == 0 and n_log < log.shape[0]:
            _log_row(log[n_log], tyre, t, state, aux, s, e, target, throttle, gear, mode, spool)
            n_log += 1
        # RK4 stages with the inputs and the mode held
        for i in range(N_STATE):
            tmp[i] = state[i] + 0.5 * dt * k1[i]
        derivatives(c, tyre, tmp, steer_cmd, throttle, ratio, mode, spool, table_start,
                    table_step, table_step_w, table, engine_speed, engine_full, engine_coast,
                    k2, scratch)
        for i in range(N_STATE):
            tmp[i] = state[i] + 0.5 * dt * k2[i]
        derivatives(c, tyre, tmp, steer_cmd, throttle, ratio, mode, spool, table_start,
                    table_step, table_step_w, table, engine_speed, engine_full, engine_coast,
                    k3, scratch)
        for i in range(N_STATE):
            tmp[i] = state[i] + dt * k3[i]
        derivatives(c, tyre, tmp, steer_cmd, throttle, ratio, mode, spool, table_start,
                    table_step, table_step_w, table, engine_speed, engine_full, engine_coast,
                    k4, scratch)
        n_eval += 3
        for i in range(N_STATE):
            state[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        s_prev = s
        t_prev = t
    return end, step, n_log, n_events, n_eval, finish_time, peak_ay, limit_ay, max_error


def _bisect(f, lo: float, hi: float) -> float:
    """Root of an increasing f on [lo, hi] by bisection to round-off (deterministic)."""
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        if f(mid) < 0.0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _straight_line_start(tyre: MagicFormula, c, speed_mps: float, overall_ratio: float,
                         engine: tuple) -> tuple[np.ndarray, float]:
    """State of steady straight running at ``speed_mps`` and the throttle that holds it."""
    state = np.zeros(N_STATE)
    state[VX] = speed_mps
    loads = np.empty(4)
    wheel_loads_n(c, state, loads)
    radius = c.wheel_radius_m
    drag = c.drag_coefficient_kgpm * speed_mps**2
    rr = c.rolling_resistance_coefficient * loads
    fx_rear = -rr[2:]  # free-rolling rear tyres push back by their rolling resistance
    fx_front = 0.5 * (drag - fx_rear.sum())
    p = tyre.coefficients
    for i in range(4):
        target = fx_front if i < 2 else fx_rear[i - 2]
        kappa = _bisect(lambda k, fz=loads[i], f=target: mf_forces_scalar(
            p, fz, k, 0.0, 0.0, speed_mps)[0] - f, -0.2, 0.2)
        state[W_FL + i] = speed_mps * (1.0 + kappa) / radius
    t_case = 2.0 * (fx_front * radius + rr[0] * radius)
    engine_speed = overall_ratio * state[W_FL]
    t_engine = t_case / (overall_ratio * c.driveline_efficiency)
    full = engine_torque_nm(engine_speed, 1.0, *engine)
    coast = engine_torque_nm(engine_speed, 0.0, *engine)
    return state, (t_engine - coast) / (full - coast)


def simulate(vehicle: VehicleParams, tyre: MagicFormula, diff: Differential,
             driver: DriverParams, manoeuvre: ManoeuvreParams,
             solver: SolverParams) -> SimulationResult:
    """Run one manoeuvre and return its time series, events and summary."""
    wall = time.perf_counter()
    c = vehicle.constants(tyre.unloaded_radius_m, tyre.vx_low_mps,
                          driver.steer_time_constant_s)
    engine = vehicle.engine_table()
    ratios = vehicle.overall_ratios
    path = manoeuvre.path()
    speed = manoeuvre.start_speed_mps
    speed_key = "manoeuvre.speed_mps" if manoeuvre.is_corner else "manoeuvre.initial_speed_mps"
    try:
        gear = starting_gear(speed / c.wheel_radius_m, ratios, driver.upshift_rpm)
    except ValueError as err:
        raise ParameterError(speed_key, speed,
                             f"must be a speed the gearing reaches ({err})") from None
    state, throttle = _straight_line_start(tyre, c, speed, ratios[gear], engine)
    if not manoeuvre.is_corner:
        # start on the circle: kinematic yaw rate and steer, steady roll; the hold settles it
        yaw_rate = manoeuvre.direction * speed / manoeuvre.radius_m
        state[R] = yaw_rate
        state[STEER] = manoeuvre.direction * vehicle.wheelbase_m / manoeuvre.radius_m
        state[AYF] = speed * yaw_rate
        ms_hs = c.sprung_mass_kg * c.sprung_height_above_axis_m
        roll_stiffness = c.roll_stiffness_front_nmprad + c.roll_stiffness_rear_nmprad
        state[PHI] = ms_hs * state[AYF] / (roll_stiffness - ms_hs * GRAVITY_MPS2)
        for i in range(4):
            half_track = 0.5 * (c.track_front_m if i < 2 else c.track_rear_m)
            y_i = half_track if i % 2 == 0 else -half_track
            state[W_FL + i] *= (speed - yaw_rate * y_i) / speed
        state[W_FL] = state[W_FR] = 0.5 * (state[W_FL] + state[W_FR])
    initial = state.copy()
    if not 0.0 <= throttle <= 1.0:
        raise ParameterError(speed_key, speed,
                             f"needs throttle {throttle:.2f} in gear {gear + 1} to hold on a "
                             "straight; must be a speed the engine can hold (throttle 0..1)")
    table = diff.table()
    max_steps = math.ceil(manoeuvre.time_limit_s / solver.dt_s)
    log = np.full((max_steps // solver.log_every + 2, N_CHANNELS), np.nan)
    events = np.zeros((1000, 3))
    driver_scalars = (driver.heading_gain, driver.preview_error_limit_m,
                      driver.minimum_preview_speed_mps, math.radians(driver.steer_limit_deg),
                      driver.speed_kp_per_mps, driver.speed_ki_per_m,
                      driver.slip_saturation_gain, driver.upshift_rpm * RADPS_PER_RPM,
                      driver.downshift_rpm * RADPS_PER_RPM,
                      driver.path_error_integral_gain_radpms,
                      driver.path_error_integral_time_s)
    integral0 = throttle / driver.speed_ki_per_m if driver.speed_ki_per_m > 0 else 0.0
    (end, steps, n_log, n_events, n_eval, finish_time, peak_ay, limit_ay,
     max_error) = _run(
        c, tyre.coefficients, state,
        (path.x0_m, path.y0_m, path.heading0_rad, path.length_m, path.curvature_1pm,
         path.s0_m),
        (np.array(driver.preview_times_s), np.array(driver.preview_gains_radpm)),
        driver_scalars, ratios, table.spool, float(table.t_d_nm[0]),
        float(table.t_d_nm[1] - table.t_d_nm[0]), float(table.omega_d_radps[1]),
        table.t_lock_nm, *engine, manoeuvre.is_corner, speed,
        manoeuvre.acceleration_request_mps2, *manoeuvre.end_conditions,
        manoeuvre.time_limit_s, solver.dt_s, solver.log_every, log, events, integral0, gear)
    wall = time.perf_counter() - wall
    ok = end in (FINISHED, LIMIT_PATH, LIMIT_SPEED)
    names = {EV_LOCK: "lock", EV_UNLOCK: "unlock", EV_GEAR: "gear"}
    summary = Summary(
        status="ok" if ok else "failed", error=REASONS[end],
        manoeuvre_time_s=finish_time if manoeuvre.is_corner and ok else math.nan,
        peak_lateral_acceleration_mps2=peak_ay,
        lateral_acceleration_limit_mps2=math.nan if manoeuvre.is_corner else limit_ay,
        max_path_error_m=max_error, sim_wall_time_s=wall, end_time_s=steps * solver.dt_s)
    channels = {name: log[:n_log, k].copy() for k, name in enumerate(CHANNELS)}
    channels["diff_locked"] = channels["diff_locked"].astype(bool)
    channels["gear"] = channels["gear"].astype(np.int8)
    return SimulationResult(
        channels=channels,
        events=[(float(t), names[int(code)], int(v)) for t, code, v in events[:n_events]],
        summary=summary, steps=steps, derivative_evaluations=n_eval, initial_state=initial)
