"""Run a manoeuvre: fixed-step integration of the car, driver and differential.

Scheme: 4th-order Runge-Kutta with a fixed step (each manoeuvre's, conf/solver): classical
RK4, but a lagging slip whose decay is too fast for it is stepped by its exponential on the
same stages (ETDRK4, :func:`_rk4_step`). Deterministic: the same inputs give the same bits.
Per step, in this order:

1. the tyres' loads, slips and forces at the step start (they depend on the state alone);
2. at a driver sample, the driver reads them with the state (path preview, PI throttle with
   slip saturation on the slips of this instant, gear), as a controlled clutch's controller
   does, and its commands are held until the next sample: what a controller sees does not
   lag by a step, which would make its loop depend on the step at first order;
3. the rest of the derivative at the step start gives the differential's hold torque and
   capacity, and :func:`lsd_core.differential.next_lock_mode` sets the stick/slip mode for
   the step (when it changes, or the wheel speeds are merged on sticking, the derivative is
   evaluated again);
4. the four RK4 stages are taken with that mode held, so the mode never chatters inside a step.

Why it is stable: the stiffest modes are the lagging slips' decay, rate |Vcx| / sigma (120 1/s
at 28 m/s on a loaded slick, 560 1/s on a wheel near lift-off, where the relaxation length
is at its floor), and the wheel-spin modes, time constant J_w V / (K_x R^2), to be kept
inside RK4's stability limit |lambda dt| < 2.78. A decay past r dt = 2 is integrated exactly
(its exponential), so it does not bound the step; lock-up is a mode switch, not a stiff spring,
so a locked pair adds no stiff mode; the steering lag (30 ms) and the load-transfer filters
(20 ms) are slow by comparison. Classical RK4 alone went unstable on the lifted wheel's lag
above 5 ms at 28 m/s; now the corner's results stay within the accuracy budget to 7.5 ms and
the default 5 ms keeps a margin from there (pipeline.accuracy holds every manoeuvre's step to
the budget). The tests check step convergence.

Runs end with status ``ok`` (corner finished, skid pan limit reached) or ``failed`` with a
reason (path error exceeded, spin, non-finite state, time limit, path end), never a hang: the
step count is bounded by the time limit.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterable
from dataclasses import MISSING, dataclass, field, fields, make_dataclass
from typing import Any, ClassVar, NamedTuple

import numpy as np

from lsd_core.channels import (
    C_ALPHA,
    C_AX,
    C_AY,
    C_BRAKE,
    C_BRAKE_WORK,
    C_DISTANCE,
    C_ENERGY,
    C_ENGINE,
    C_FX,
    C_FX_PEAK,
    C_FY,
    C_FY_PEAK,
    C_FZ,
    C_GEAR,
    C_HEADING,
    C_KAPPA,
    C_LOCKED,
    C_MDIFF,
    C_MTOTAL,
    C_PATH_ERROR,
    C_ROLL,
    C_SIDESLIP,
    C_SPEED,
    C_STEER,
    C_TARGET,
    C_TBIAS,
    C_TD,
    C_THROTTLE,
    C_THROTTLE_CUT,
    C_TIME,
    C_TLOCK,
    C_TYRE_WORK,
    C_WHEEL_SPEED,
    C_X,
    C_Y,
    C_YAW_RATE,
    CHANNELS,
    N_CHANNELS,
    WHEELS,
)
from lsd_core.compiled import compiled_or_cached, jit, jit_inline
from lsd_core.differential import (
    LEFT_FASTER,
    RIGHT_FASTER,
    STUCK,
    Differential,
    DiffModel,
    clutch_actuator_torque_nm,
    clutch_torque_command_nm,
    next_lock_mode,
)
from lsd_core.driver import (
    DriverGains,
    DriverParams,
    feedback_course_rad,
    front_slip_limited_steer_rad,
    judges_wheel,
    path_steer_rad,
    pedal_feedforward,
    scheduled_path_gains,
    select_gear,
    slip_saturation_scale,
    starting_gear,
    steady_state_sideslip_rad,
    throttle_update,
)
from lsd_core.manoeuvre import Manoeuvre, ManoeuvreModel, Measure
from lsd_core.manoeuvres import MANOEUVRES
from lsd_core.params import ParameterError, check_fields
from lsd_core.path import Path, mean_curvature_1pm, project
from lsd_core.tyre import (
    MagicFormula,
    peak_friction_scalar,
    peak_slip_angle_scalar,
    peak_slip_ratio_scalar,
)
from lsd_core.vehicle import (
    A_ALPHA,
    A_AX,
    A_AXLES_LIFTED,
    A_AY,
    A_FX,
    A_FY,
    A_FZ,
    A_KAPPA,
    A_LAG_RATE,
    A_MDIFF,
    A_MTOTAL,
    A_TBIAS,
    A_TD,
    A_TLOCK,
    A_TROAD,
    BRAKE_WORK,
    ENGINE_WORK,
    KAPPA_FL,
    N_AUX,
    N_STATE,
    PHI,
    PSI,
    STEER,
    TW_FL,
    VX,
    VY,
    W_FL,
    W_FR,
    Commands,
    R,
    VehicleConstants,
    VehicleParams,
    X,
    Y,
    derivatives,
    driveline_derivatives,
    steady_straight_state,
    tyre_forces,
    wheel_loads_n,
)

# end reasons of the compiled loop
RUNNING, FINISHED, LIMIT_PATH, LIMIT_SPEED, FAIL_PATH, FAIL_SPIN, FAIL_NAN, FAIL_TIME, \
    FAIL_PATH_END, END_TIME, FAIL_TWO_WHEELS, STOPPED, FAIL_TRACK = range(13)
OK_ENDS = (FINISHED, LIMIT_PATH, LIMIT_SPEED, END_TIME, STOPPED)
#: Why a run ended: a run that ended well (those of OK_ENDS) or a failure.
REASONS = {
    FINISHED: "finished the path", LIMIT_PATH: "path error limit reached",
    LIMIT_SPEED: "speed shortfall backstop reached", END_TIME: "observation time over",
    FAIL_PATH: "path error exceeded", FAIL_SPIN: "spin (sideslip above 30 degrees, "
    "lsd_core.simulate.SPIN_SIDESLIP_RAD)",
    FAIL_NAN: "non-finite state", FAIL_TIME: "time limit reached",
    FAIL_PATH_END: "reached the end of the path",
    FAIL_TWO_WHEELS: "on two wheels (both axles' inner wheels off the ground)",
    STOPPED: "slowed below",
    FAIL_TRACK: "left the track (an axle's two wheels beyond an edge)",
}
#: The manoeuvre key (and unit) whose limit an end reason is, where the manoeuvre has it.
LIMIT_KEYS = {FAIL_PATH: ("max_path_error_m", "m"), FAIL_TIME: ("time_limit_s", "s"),
              LIMIT_PATH: ("path_error_limit_m", "m"), LIMIT_SPEED: ("speed_shortfall_mps", "m/s"),
              STOPPED: ("end_speed_mps", "m/s")}
# events
EV_LOCK, EV_UNLOCK, EV_GEAR = 1, 2, 3
EVENT_NAMES = {EV_LOCK: "lock", EV_UNLOCK: "unlock", EV_GEAR: "gear"}
SPIN_SIDESLIP_RAD = math.radians(30.0)
MAX_EVENTS = 1000
#: The lateral acceleration limit of a test that runs to one (the skid pan, the steady circle)
#: is the highest mean |a_y| over any LIMIT_WINDOW_S past the hold, the limit the car sustains.
#: ISO 15037-1 (5.3.1) bounds the frequency range of a passenger car's horizontal dynamics at
#: 5 Hz: a 0.1 s mean passes it (-3 dB at 4.4 Hz) and takes out the 10 Hz cycle of a slip
#: saturation on the limit, whose top moves with the step where the mean converges
#: (docs/benchmarks.md, "The numerics' accuracy budget").
LIMIT_WINDOW_S = 0.1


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

    @property
    def limit_window_steps(self) -> int:
        """Steps in the limit's mean (:data:`LIMIT_WINDOW_S`), at least one."""
        return max(1, round(LIMIT_WINDOW_S / self.dt_s))


def _field(name: str, kind: type, unit: str, description: str, measured: bool = False,
           default=MISSING) -> tuple[str, type, Any]:
    """A :class:`Summary` field: its SI unit and what it is; ``measured`` marks a number of
    the machine (wall time), not of the physics, which a re-simulation need not reproduce."""
    return name, kind, field(default=default, metadata={
        "unit": unit, "description": description, "measured": measured})


def _number(name: str, unit: str, description: str) -> tuple[str, type, Any]:
    return _field(name, float, unit, description, default=math.nan)


def measures_of(manoeuvres: Iterable[type[Manoeuvre]]) -> list[Measure]:
    """The manoeuvres' own numbers, once each, in their order; a name two manoeuvres measure
    (a subclass's) must have one unit, else TypeError."""
    seen: dict[str, Measure] = {}
    for manoeuvre in manoeuvres:
        for measure in manoeuvre.measured:
            if seen.setdefault(measure.name, measure).unit != measure.unit:
                raise TypeError(f"{manoeuvre.__name__} measures {measure.name} in "
                                f"{measure.unit!r}, another manoeuvre in "
                                f"{seen[measure.name].unit!r}")
    return list(seen.values())


Summary = make_dataclass("Summary", [
    _field("status", str, "", "ok or failed"),
    _field("error", str, "", "why a failed run failed"),
    # also when it ended well (a skid pan on its path error limit, or on the speed shortfall
    # backstop): lsd_core.simulate.end_reason
    _field("end_reason", str, "", "why the run ended"),
    _number("manoeuvre_time_s", "s", "manoeuvre time (a timed manoeuvre)"),
    _number("peak_lateral_acceleration_mps2", "m/s^2", "peak lateral acceleration"),
    _number("lateral_acceleration_limit_mps2", "m/s^2",
            "lateral acceleration limit, the highest 0.1 s mean (a test that runs to one)"),
    _number("max_path_error_m", "m", "largest path error"),
    _number("end_time_s", "s", "simulated time"),
    *(_number(m.name, m.unit, m.description) for m in measures_of(MANOEUVRES.values())),
    # each tyre's frictional work over the run, and the four together: the tyre-wear proxy
    # (lsd_core.tyre.friction_power_w)
    *(_number(f"tyre_work_{wheel}_j", "J", f"frictional work of the {wheel.upper()} tyre")
      for wheel in WHEELS),
    _number("tyre_work_total_j", "J", "frictional work of the four tyres"),
    _number("brake_work_j", "J", "work of the four brakes"),
    _field("sim_wall_time_s", float, "s", "wall time of the simulation", measured=True,
           default=math.nan),
], frozen=True, namespace={"__module__": __name__, "__doc__": (
    "The run's headline numbers (NaN where a number does not apply): the one result schema of "
    "a run, from which the stored result, the job rows and verify's comparison come. Its "
    "fields are the numbers every run has, then each registered manoeuvre's own "
    "(lsd_core.manoeuvre.Manoeuvre.measured), then each tyre's work; each field's metadata "
    "holds its unit and description.")})


#: The physics numbers of :class:`Summary` (what a re-simulation must reproduce).
SUMMARY_NUMBERS = tuple(f.name for f in fields(Summary)
                        if f.type in ("float", float) and not f.metadata["measured"])
#: The numbers every run sets, whatever its manoeuvre.
EVERY_RUN_NUMBERS = ("peak_lateral_acceleration_mps2", "max_path_error_m", "end_time_s",
                     *(f"tyre_work_{wheel}_j" for wheel in WHEELS), "tyre_work_total_j",
                     "brake_work_j")


def summary_numbers(manoeuvre: Manoeuvre) -> tuple[str, ...]:
    """The :class:`Summary` numbers a finished run of ``manoeuvre`` sets; the others stay NaN.

    A timed manoeuvre (one that finishes at the path's end) gives its manoeuvre time; a test
    that runs to a limit (a finite ``end_path_error_m``: the skid pan, the steady circle) its
    lateral acceleration limit; a standard test adds its own (:attr:`Manoeuvre.measured`).
    """
    man = manoeuvre.model()
    return (*EVERY_RUN_NUMBERS,
            *(("manoeuvre_time_s",) if man.finishes_at_path_end else ()),
            *(("lateral_acceleration_limit_mps2",) if math.isfinite(man.end_path_error_m)
              else ()),
            *(m.name for m in manoeuvre.measured))


@dataclass(frozen=True)
class SimulationResult:
    """Time series (SI units, one array per channel of :data:`CHANNELS`), events, summary."""

    channels: dict[str, np.ndarray]
    events: list[tuple[float, str, int]]
    summary: Summary
    steps: int = 0
    derivative_evaluations: int = 0


# --------------------------------------------------------------------------------------------
# Kernel records and the compiled loop
# --------------------------------------------------------------------------------------------


class Stepping(NamedTuple):
    """Fixed step, logging, the driver's sampling (every ``driver_every`` steps) and the
    steps of the lateral acceleration limit's mean (:data:`LIMIT_WINDOW_S`) of the compiled
    loop."""

    dt_s: float
    log_every: int
    max_steps: int
    driver_every: int
    limit_window_steps: int


class Start(NamedTuple):
    """The start: state (changed in place as the run goes), gear index, and the driver's
    integrals (speed error, m; path error, m s) that hold it (a bumpless start)."""

    state: np.ndarray
    gear: int
    speed_integral_m: float
    error_integral_ms: float


class Recorder(NamedTuple):
    """Output buffers: the time-series rows and the (time, code, value) events."""

    log: np.ndarray
    events: np.ndarray


class Workspace(NamedTuple):
    """Scratch arrays of the RK4 stages."""

    k1: np.ndarray
    k2: np.ndarray
    k3: np.ndarray
    k4: np.ndarray
    stage: np.ndarray
    aux: np.ndarray
    stage_aux: np.ndarray
    lag: np.ndarray  # the four lagging slips' step coefficients (rows L_RATE..L_STAGE2)


class DriverState(NamedTuple):
    """The driver's memory between steps."""

    gear: int
    speed_integral_m: float
    error_integral_ms: float
    slip_saturation_integral: float  # 1: no cut
    brake_saturation_integral: float  # 1: no cut
    shift_left_s: float  # time left of the gear shift under way (0: a gear engaged)
    held_steer_rad: float  # the steer held from the throttle release on (NaN before)


class Sample(NamedTuple):
    """What a log row needs beyond the state and the aux outputs."""

    t_s: float
    distance_m: float
    path_error_m: float
    target_mps: float
    throttle: float
    throttle_cut: float
    brake: float
    gear: int
    mode: int


@jit
def _log_row(row, car: VehicleConstants, tyre, diff: DiffModel, state, aux,
             sample: Sample) -> None:
    """One time-series row; the fx_peak/fy_peak channels are each tyre's pure-slip peak forces
    at its current load on its road (its friction limit, for the force-saturation figures)."""
    vx, vy = state[VX], state[VY]
    row[C_TIME], row[C_X], row[C_Y], row[C_HEADING] = sample.t_s, state[X], state[Y], state[PSI]
    row[C_DISTANCE], row[C_SPEED], row[C_TARGET] = (sample.distance_m, math.hypot(vx, vy),
                                                    sample.target_mps)
    row[C_AX], row[C_AY], row[C_YAW_RATE] = aux[A_AX], aux[A_AY], state[R]
    row[C_SIDESLIP] = math.atan2(vy, max(abs(vx), 1e-9))
    row[C_ROLL], row[C_STEER], row[C_THROTTLE] = state[PHI], state[STEER], sample.throttle
    row[C_THROTTLE_CUT] = sample.throttle_cut
    row[C_BRAKE], row[C_BRAKE_WORK] = sample.brake, state[BRAKE_WORK]
    # the engine speed of the gear engaged or being engaged (matched to it at the engagement)
    row[C_GEAR] = sample.gear + 1.0
    row[C_ENGINE] = car.overall_ratios[sample.gear] * 0.5 * (state[W_FL] + state[W_FR])
    row[C_PATH_ERROR] = sample.path_error_m
    for i in range(4):
        row[C_WHEEL_SPEED + i] = state[W_FL + i]
        row[C_KAPPA + i] = aux[A_KAPPA + i]
        row[C_ALPHA + i] = aux[A_ALPHA + i]
        row[C_FX + i] = aux[A_FX + i]
        row[C_FY + i] = aux[A_FY + i]
        row[C_FZ + i] = aux[A_FZ + i]
        mu_x, mu_y = peak_friction_scalar(tyre, max(aux[A_FZ + i], 1.0))
        road = car.road_friction_scale[i]
        row[C_FX_PEAK + i] = road * mu_x * max(aux[A_FZ + i], 0.0)
        row[C_FY_PEAK + i] = road * mu_y * max(aux[A_FZ + i], 0.0)
        row[C_TYRE_WORK + i] = state[TW_FL + i]
        row[C_ENERGY + i] = state[ENGINE_WORK + i]
    row[C_TD] = aux[A_TD]
    row[C_TLOCK] = abs(aux[A_TBIAS]) if diff.spool else aux[A_TLOCK]
    row[C_TBIAS] = aux[A_TBIAS]
    row[C_LOCKED] = 1.0 if sample.mode == STUCK else 0.0
    row[C_MDIFF], row[C_MTOTAL] = aux[A_MDIFF], aux[A_MTOTAL]


@jit_inline
def _record(events: np.ndarray, n_events: int, t_s: float, code: int, value: int) -> int:
    """Append an event if there is room; returns the new count."""
    if n_events < events.shape[0]:
        events[n_events, 0], events[n_events, 1], events[n_events, 2] = t_s, code, value
        return n_events + 1
    return n_events


@jit_inline
def _window_mean(window: np.ndarray, tally: np.ndarray, value: float) -> float:
    """Push ``value`` into the ring ``window`` (its running sum and count in ``tally``):
    the mean of the last ``window.size`` values, NaN until there are that many."""
    n = window.size
    count = int(tally[1])
    k = count % n
    if count >= n:
        tally[0] -= window[k]
    window[k] = value
    tally[0] += value
    tally[1] = count + 1
    return tally[0] / n if count + 1 >= n else math.nan


@jit_inline
def _finite(state: np.ndarray) -> bool:
    """Whether every state variable is finite (a loop: no temporary array in the hot loop)."""
    finite = True
    for i in range(state.size):
        finite = finite and math.isfinite(state[i])
    return finite


@jit_inline
def _end_reason(man: ManoeuvreModel, state: np.ndarray, s_m: float, total_length_m: float,
                at_time_limit: bool) -> int:
    """The end by the path end, a spin, the end speed or the time limit (in that order), else
    RUNNING."""
    if s_m >= total_length_m:
        return FINISHED if man.finishes_at_path_end else FAIL_PATH_END
    if abs(math.atan2(state[VY], max(abs(state[VX]), 1e-9))) > SPIN_SIDESLIP_RAD:
        return FAIL_SPIN
    if math.hypot(state[VX], state[VY]) < man.end_speed_mps:
        return STOPPED
    if at_time_limit:
        return FAIL_TIME
    return RUNNING


@jit_inline
def _table_target(man: ManoeuvreModel, s_m: float) -> tuple[float, float]:
    """The speed table's speed at ``s_m`` (linear between its points) and its acceleration
    there, v dv/ds = (v_k+1^2 - v_k^2) / (2 (s_k+1 - s_k)) over the interval (0 beyond its
    ends)."""
    table_s, table_v = man.speed_table_s_m, man.speed_table_mps
    k = np.searchsorted(table_s, s_m, side="right") - 1
    if k < 0 or k >= table_s.size - 1:
        return np.interp(s_m, table_s, table_v), 0.0
    f = (s_m - table_s[k]) / (table_s[k + 1] - table_s[k])
    rate = (table_v[k + 1] ** 2 - table_v[k] ** 2) / (2.0 * (table_s[k + 1] - table_s[k]))
    return table_v[k] + f * (table_v[k + 1] - table_v[k]), rate


@jit_inline
def _off_track(man: ManoeuvreModel, car: VehicleConstants, s_m: float, e_m: float,
               heading_error_rad: float) -> bool:
    """Whether an axle's two wheels are beyond the same track edge: the axle's centre, at
    e + x sin(psi - psi_path) from the path (x its distance ahead of the CG, e the CG's
    lateral error, left positive), further than half its track beyond the edge's room there
    (linear in the edge table; a motorsport track limit's all wheels beyond the line, per
    axle)."""
    left = np.interp(s_m, man.edge_table_s_m, man.left_room_m)
    right = np.interp(s_m, man.edge_table_s_m, man.right_room_m)
    lean = math.sin(heading_error_rad)
    for arm, track in ((car.cg_to_front_m, car.track_front_m),
                       (-car.cg_to_rear_m, car.track_rear_m)):
        offset = e_m + arm * lean
        if offset - 0.5 * track > left or -offset - 0.5 * track > right:
            return True
    return False


@jit_inline
def _clutch_command_nm(diff: DiffModel, state, aux) -> float:
    """A controlled differential's clutch command, its controller sampled with the driver (at
    a driver sample: the input torque and lateral acceleration of the state under the held
    commands, ``aux``, and the wheel speeds), held until the next sample; NaN for a passive
    differential."""
    if not diff.controlled:
        return math.nan
    return clutch_torque_command_nm(diff, aux[A_TD], state[W_FL] - state[W_FR], aux[A_AY])


@jit_inline
def _clutch_step(diff: DiffModel, clutch_nm: float, command_nm: float, dt_s: float) -> float:
    """A controlled differential's clutch torque for the next step: its actuator's response to
    the held command; NaN for a passive differential."""
    if not diff.controlled:
        return math.nan
    if math.isnan(clutch_nm):  # the start: the actuator has settled on the command
        return command_nm
    return clutch_actuator_torque_nm(clutch_nm, command_nm, diff.actuator_time_constant_s,
                                     dt_s)


@jit_inline
def _slip_over_peak(car: VehicleConstants, tyre, aux, wheel: int) -> float:
    """kappa / kappa_peak of a tyre on its road (the peak at its load, times the road's
    friction scale: :func:`lsd_core.tyre.road_tyre_forces`)."""
    return aux[A_KAPPA + wheel] / (car.road_friction_scale[wheel] * peak_slip_ratio_scalar(
        tyre, max(aux[A_FZ + wheel], 1.0)))


class DriverTask(NamedTuple):
    """What the driver is asked at a step: the car's own projection on the path ``where``
    (s, lateral error, path heading, curvature), the target speed and its rate along the
    path (the pedal's feedforward), whether the throttle has been released, whether the gear
    is held (the lift-off tests) and whether the driver brakes to the target."""

    where: tuple[float, float, float, float]
    target_mps: float
    target_acceleration_mps2: float  # along a speed table (NaN: a held or timed target)
    released: bool
    holds_gear: bool
    brakes: bool


@jit
def _course_rad(path: Path, gains: DriverGains, car: VehicleConstants, tyre, state: np.ndarray,
                fz_rear_left_n: float, fz_rear_right_n: float, s_m: float) -> float:
    """The course the driver's lookahead feedback uses (:func:`feedback_course_rad`), its
    steady-state sideslip on the curvature the feedforward steers (the mean over its window
    ahead of ``s_m``) with the rear tyres at these loads; with no share of the model, the
    car's own course."""
    sideslip = math.atan2(state[VY], state[VX])
    if gains.course_sideslip_model_share == 0.0:
        return state[PSI] + sideslip
    speed = math.hypot(state[VX], state[VY])
    near_s, far_s = gains.feedforward_window_s
    curvature = mean_curvature_1pm(path, s_m + speed * near_s, s_m + speed * far_s)
    model = steady_state_sideslip_rad(car, tyre, curvature, speed, fz_rear_left_n,
                                      fz_rear_right_n)
    return feedback_course_rad(gains, state[PSI], sideslip, model)


@jit_inline
def _driver_step(path: Path, gains: DriverGains, car: VehicleConstants, tyre, state, aux,
                 task: DriverTask, dt_s: float,
                 memory: DriverState) -> tuple[Commands, DriverState, float]:
    """The driver sampled at the step start: path steering, PI throttle and brake with their
    slip saturations (on the slips and loads of the state, ``aux``), gear. A shift takes the
    gearbox's shift time, in neutral (no engine torque at the differential, the engine's
    inertia off it: a sequential gearbox's ignition cut), with the new gear engaged after it.
    Once ``task.released``, the throttle is closed and the steer (as it was at the release)
    and the gear are held.
    Returns the commands (no clutch command: NaN), the driver's memory and the throttle the
    slip saturation cut."""
    if task.released:
        held = state[STEER] if math.isnan(memory.held_steer_rad) else memory.held_steer_rad
        return (Commands(held, 0.0, 0.0, car.overall_ratios[memory.gear], math.nan),
                DriverState(memory.gear, memory.speed_integral_m, memory.error_integral_ms,
                            memory.slip_saturation_integral, memory.brake_saturation_integral,
                            0.0, held), 0.0)
    s, e, _, _ = task.where
    speed = math.hypot(state[VX], state[VY])
    course = _course_rad(path, gains, car, tyre, state, aux[A_FZ + 2], aux[A_FZ + 3], s)
    steer_cmd = path_steer_rad(path, gains, car.wheelbase_m, speed, course, state[R], s, e,
                               memory.error_integral_ms)
    limited = steer_cmd
    if gains.front_slip_limit_factor > 0.0:  # the option that is not the paper's driver
        front_load = max(0.5 * (aux[A_FZ] + aux[A_FZ + 1]), 1.0)
        limited = front_slip_limited_steer_rad(
            steer_cmd, math.atan2(state[VY] + car.cg_to_front_m * state[R], state[VX]),
            peak_slip_angle_scalar(tyre, front_load), gains.front_slip_limit_factor)
    error_integral = memory.error_integral_ms
    if abs(steer_cmd) < gains.steer_limit_rad and limited == steer_cmd:
        error_integral += (e - error_integral / gains.path_error_integral_time_s) * dt_s
    steer_cmd = limited
    over_left, over_right = _slip_over_peak(car, tyre, aux, 0), _slip_over_peak(car, tyre, aux, 1)
    # the loop gain from throttle to kappa / kappa_peak grows as 1 / mu^2 on a slippery road
    # (the drive torque beyond traction relative to it, and kappa_peak ~ mu): the saturation's
    # gains scale with the square of the friction under the wheel it acts on, as a traction
    # control adapts its gains to the road (on split friction unscaled gains limit-cycle)
    road = car.road_friction_scale[0 if over_left >= over_right else 1] ** 2
    saturation, scale = slip_saturation_scale(memory.slip_saturation_integral,
                                              max(over_left, over_right),
                                              road * gains.slip_saturation_gain,
                                              road * gains.slip_saturation_rate_per_s, dt_s)
    brake_saturation, brake_scale = memory.brake_saturation_integral, 1.0
    if task.brakes and gains.brake_slip_saturation:
        # the wheels that carry their share of their axle's load: in a turn the inner front,
        # with the same brake torque on less load, reaches its peak first and sets the pedal
        # (a racing driver does not lock it); a wheel in the air is not judged
        worst, braking = 0, 0.0
        for i in range(4):
            pair = aux[A_FZ + (i & 2)] + aux[A_FZ + (i & 2) + 1]
            slip = -_slip_over_peak(car, tyre, aux, i)
            if judges_wheel(aux[A_FZ + i], pair) and slip > braking:
                worst, braking = i, slip
        road = car.road_friction_scale[worst] ** 2
        brake_saturation, brake_scale = slip_saturation_scale(
            brake_saturation, braking, road * gains.brake_slip_saturation_gain,
            road * gains.slip_saturation_rate_per_s, dt_s)
    feedforward = 0.0 if math.isnan(task.target_acceleration_mps2) else pedal_feedforward(
        car, speed, 0.0 if memory.shift_left_s > 0.0 else car.overall_ratios[memory.gear],
        task.target_acceleration_mps2)
    throttle, brake, integral, cut = throttle_update(
        task.target_mps - speed, memory.speed_integral_m, dt_s, gains.speed_kp_per_mps,
        gains.speed_ki_per_m, gains.speed_integral_band_mps, scale, task.brakes, brake_scale,
        feedforward)
    gear, shift_left = memory.gear, max(memory.shift_left_s - dt_s, 0.0)
    if not task.holds_gear and shift_left == 0.0:
        gear = select_gear(memory.gear, 0.5 * (state[W_FL] + state[W_FR]), car.overall_ratios,
                           gains.upshift_radps, gains.downshift_radps)
        if gear != memory.gear:
            shift_left = car.shift_time_s
    ratio = 0.0 if shift_left > 0.0 else car.overall_ratios[gear]
    return (Commands(steer_cmd, throttle, brake, ratio, math.nan),
            DriverState(gear, integral, error_integral, saturation, brake_saturation,
                        shift_left, math.nan), cut)


@jit_inline
def _lock_step(car: VehicleConstants, tyre, diff: DiffModel, state, commands: Commands,
               mode: int, body_forces: tuple[float, float, float],
               work: Workspace) -> tuple[int, int]:
    """Derivative at the step start, its tyres' part already in ``work`` (``body_forces``:
    :func:`lsd_core.vehicle.tyre_forces` at the state, before the driver's sample), and the
    lock mode for the step (the lock-up rule of :func:`lsd_core.differential.next_lock_mode`;
    on a change, or wheel speeds merged on sticking, the derivative again). Returns (mode,
    derivative evaluations)."""
    k1, aux = work.k1, work.aux
    driveline_derivatives(car, diff, state, commands, mode, body_forces, k1, aux)
    if diff.spool:
        return mode, 1
    new_mode, w_l, w_r = next_lock_mode(mode, state[W_FL], state[W_FR], aux[A_TROAD],
                                        aux[A_TROAD + 1], aux[A_TLOCK])
    if new_mode == mode and w_l == state[W_FL] and w_r == state[W_FR]:
        return mode, 1
    state[W_FL], state[W_FR] = w_l, w_r
    driveline_derivatives(car, diff, state, commands, new_mode,
                          tyre_forces(car, tyre, state, aux, k1), k1, aux)
    return new_mode, 2


#: r dt above which a lagging slip's decay is integrated exactly (:func:`_lag_coefficients`);
#: at and below it classical RK4, stable to 2.78 and more accurate there, as it has no
#: exponentials whose differences cancel.
LAG_FACTOR_FROM = 2.0
# rows of the lagging slips' step coefficients (Workspace.lag)
L_RATE, L_E2, L_E, L_Q, L_F1, L_F2, L_F3, L_STAGE2 = range(8)


@jit_inline
def _lag_coefficients(lag: np.ndarray, rate_per_s: float, j: int, dt_s: float) -> None:
    """The step's coefficients of lagging slip ``j`` of decay rate r (1/s) into column j of
    ``lag``: those of ETDRK4 (S. M. Cox and P. C. Matthews, "Exponential time differencing for
    stiff systems", J. Comput. Phys. 176, 2002, Eqs. 26-29) with L = -r, classical RK4's when r
    dt is at most :data:`LAG_FACTOR_FROM` (r = 0: E = 1, Q = dt/2, f1 = f2 = f3 = dt/6)."""
    z = -rate_per_s * dt_s
    if -z <= LAG_FACTOR_FROM:
        lag[L_RATE, j], lag[L_E2, j], lag[L_E, j], lag[L_Q, j] = 0.0, 1.0, 1.0, 0.5 * dt_s
        lag[L_F1, j] = lag[L_F2, j] = lag[L_F3, j] = dt_s / 6.0
        return
    e2 = math.exp(0.5 * z)
    e = e2 * e2
    scale = dt_s / (z * z * z)
    lag[L_RATE, j], lag[L_E2, j], lag[L_E, j] = rate_per_s, e2, e
    lag[L_Q, j] = (e2 - 1.0) / -rate_per_s
    lag[L_F1, j] = scale * (-4.0 - z + e * (4.0 - 3.0 * z + z * z))
    lag[L_F2, j] = scale * (2.0 + z + e * (z - 2.0))
    lag[L_F3, j] = scale * (-4.0 - 3.0 * z - z * z + e * (4.0 - z))


@jit_inline
def _rk4_step(car: VehicleConstants, tyre, diff: DiffModel, state, commands: Commands,
              mode: int, dt_s: float, work: Workspace) -> None:
    """One RK4 step from ``work.k1`` (the derivative at the step start), inputs and mode held:
    classical RK4, except that a lagging slip whose decay rate r (at the step start,
    ``work.aux``) makes r dt larger than :data:`LAG_FACTOR_FROM` is integrated by ETDRK4 on
    the same stages: with N = f + r kappa' (its rate without the decay) and the coefficients of
    :func:`_lag_coefficients`,

        a = E2 kappa' + Q N_1,  b = E2 kappa' + Q N_2,  c = E2 a + Q (2 N_3 - N_1),
        kappa'_+ = E kappa' + f1 N_1 + 2 f2 (N_2 + N_3) + f3 N_4.

    The decay exact, the lag is stable at any step (classical RK4 needs r dt < 2.78, which a
    wheel near lift-off, at the relaxation length's floor, breaks at 28 m/s and 5 ms), and its
    steady state under a constant rate is exact; the scheme is 4th order, as RK4."""
    k1, k2, k3, k4, tmp, aux, lag = (work.k1, work.k2, work.k3, work.k4, work.stage,
                                     work.stage_aux, work.lag)
    for j in range(4):
        _lag_coefficients(lag, work.aux[A_LAG_RATE + j], j, dt_s)
    for i in range(N_STATE):
        tmp[i] = state[i] + 0.5 * dt_s * k1[i]
    for j in range(4):  # N_1 into k1, the stage a
        i = KAPPA_FL + j
        k1[i] += lag[L_RATE, j] * state[i]
        tmp[i] = lag[L_STAGE2, j] = lag[L_E2, j] * state[i] + lag[L_Q, j] * k1[i]
    derivatives(car, tyre, diff, tmp, commands, mode, k2, aux)
    for i in range(N_STATE):
        tmp[i] = state[i] + 0.5 * dt_s * k2[i]
    for j in range(4):  # N_2, the stage b
        i = KAPPA_FL + j
        k2[i] += lag[L_RATE, j] * lag[L_STAGE2, j]
        tmp[i] = lag[L_E2, j] * state[i] + lag[L_Q, j] * k2[i]
    derivatives(car, tyre, diff, tmp, commands, mode, k3, aux)
    for j in range(4):  # N_3, then the stage c
        i = KAPPA_FL + j
        k3[i] += lag[L_RATE, j] * tmp[i]
    for i in range(N_STATE):
        tmp[i] = state[i] + dt_s * k3[i]
    for j in range(4):
        i = KAPPA_FL + j
        tmp[i] = lag[L_E2, j] * lag[L_STAGE2, j] + lag[L_Q, j] * (2.0 * k3[i] - k1[i])
    derivatives(car, tyre, diff, tmp, commands, mode, k4, aux)
    for j in range(4):  # N_4, and the lagging slips' new values into the stage array now free
        i = KAPPA_FL + j
        k4[i] += lag[L_RATE, j] * tmp[i]
        tmp[i] = (lag[L_E, j] * state[i] + lag[L_F1, j] * k1[i]
                  + 2.0 * lag[L_F2, j] * (k2[i] + k3[i]) + lag[L_F3, j] * k4[i])
    for i in range(N_STATE):
        state[i] += dt_s / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    for j in range(4):
        state[KAPPA_FL + j] = tmp[KAPPA_FL + j]


@jit
def _run(car: VehicleConstants, tyre, diff: DiffModel, path: Path, gains: DriverGains,
         man: ManoeuvreModel, stepping: Stepping, start: Start, out: Recorder):
    """The compiled integration loop; returns end code, counters and headline numbers."""
    state, dt = start.state, stepping.dt_s
    total_length = path.s0_m[path.s0_m.size - 1] + path.length_m[path.length_m.size - 1]
    work = Workspace(np.empty(N_STATE), np.empty(N_STATE), np.empty(N_STATE),
                     np.empty(N_STATE), np.empty(N_STATE), np.empty(N_AUX), np.empty(N_AUX),
                     np.empty((8, 4)))
    aux, log, events = work.aux, out.log, out.events
    memory = DriverState(start.gear, start.speed_integral_m, start.error_integral_ms, 1.0, 1.0,
                         0.0, math.nan)
    clutch = command = math.nan
    # a start with the driven pair at two speeds is slipping (the faster wheel's way)
    mode = STUCK if state[W_FL] == state[W_FR] else (
        LEFT_FASTER if state[W_FL] > state[W_FR] else RIGHT_FASTER)
    s_prev = t_prev = 0.0
    n_log = n_events = 0
    end = RUNNING
    finish_time, peak_ay, limit_ay, max_error = math.nan, 0.0, math.nan, 0.0
    window, tally = np.zeros(stepping.limit_window_steps), np.zeros(2)
    # the commands before the first driver sample
    driven = commands = Commands(state[STEER], 0.0, 0.0, car.overall_ratios[start.gear],
                                 math.nan)
    cut = 0.0
    n_eval = 0
    step = 0
    for step in range(stepping.max_steps + 1):
        t = step * dt
        if not _finite(state):
            end = FAIL_NAN
            break
        where = project(path, state[X], state[Y], s_prev)
        s, e = where[0], where[1]
        holding = t < man.hold_time_s
        target_rate = math.nan
        if man.speed_table_s_m.size > 0:
            target, target_rate = _table_target(man, s + math.hypot(state[VX], state[VY])
                                                * man.speed_preview_s)
        else:
            target = man.start_speed_mps + man.acceleration_request_mps2 * max(
                0.0, t - man.hold_time_s)
        end = _end_reason(man, state, s, total_length, step == stepping.max_steps)
        if end == RUNNING and t >= man.end_time_s:
            end = END_TIME
        if end == RUNNING and not holding:
            if abs(e) > man.end_path_error_m:
                end = LIMIT_PATH
            else:
                max_error = max(max_error, abs(e))
                if abs(e) > man.fail_path_error_m and t < man.release_time_s:
                    end = FAIL_PATH
                elif man.edge_table_s_m.size > 0 and _off_track(man, car, s, e,
                                                                state[PSI] - where[2]):
                    end = FAIL_TRACK
                elif target - math.hypot(state[VX], state[VY]) > man.speed_shortfall_mps:
                    end = LIMIT_SPEED
        if end == FINISHED:
            finish_time = t_prev + dt * (total_length - s_prev) / (s - s_prev)
        if end != RUNNING:
            break
        # the tyres at the step start: the loads and slips a driver sample reads are the state's
        forces = tyre_forces(car, tyre, state, aux, work.k1)
        if step % stepping.driver_every == 0:  # a driver sample; held between them
            if diff.controlled:  # its controller reads the input torque and a_y of the state
                driveline_derivatives(car, diff, state, commands, mode, forces, work.k1, aux)
            driven, new_memory, cut = _driver_step(
                path, gains, car, tyre, state, aux,
                DriverTask(where, target, target_rate, t >= man.release_time_s,
                           man.holds_gear, man.brakes), dt * stepping.driver_every, memory)
            if new_memory.gear != memory.gear:
                n_events = _record(events, n_events, t, EV_GEAR, new_memory.gear + 1)
            memory = new_memory
            command = _clutch_command_nm(diff, state, aux)
        clutch = _clutch_step(diff, clutch, command, dt)
        commands = Commands(driven.steer_rad, driven.throttle, driven.brake,
                            driven.overall_ratio, clutch)
        new_mode, evaluations = _lock_step(car, tyre, diff, state, commands, mode, forces,
                                           work)
        n_eval += evaluations
        if aux[A_AXLES_LIFTED] >= 2.0:
            end = FAIL_TWO_WHEELS
            break
        if (new_mode == STUCK) != (mode == STUCK):
            n_events = _record(events, n_events, t, EV_LOCK if new_mode == STUCK else EV_UNLOCK,
                               new_mode)
        mode = new_mode
        peak_ay = max(peak_ay, abs(aux[A_AY]))
        if not holding:
            sustained = _window_mean(window, tally, abs(aux[A_AY]))
            if not math.isnan(sustained):
                limit_ay = sustained if math.isnan(limit_ay) else max(limit_ay, sustained)
        if step % stepping.log_every == 0 and n_log < log.shape[0]:
            _log_row(log[n_log], car, tyre, diff, state, aux,
                     Sample(t, s, e, target, commands.throttle, cut, commands.brake,
                            memory.gear, mode))
            n_log += 1
        _rk4_step(car, tyre, diff, state, commands, mode, dt, work)
        n_eval += 3
        s_prev, t_prev = s, t
    return end, step, n_log, n_events, n_eval, finish_time, peak_ay, limit_ay, max_error, s_prev


# --------------------------------------------------------------------------------------------
# The public function
# --------------------------------------------------------------------------------------------


def _start(car: VehicleConstants, tyre: MagicFormula, diff: DiffModel, driver: DriverParams,
           manoeuvre: Manoeuvre, man: ManoeuvreModel) -> Start:
    """Steady running at the manoeuvre's start speed (``man``'s) in the lowest gear below the
    upshift, with the driver's integrals set so its first commands hold it (bumpless
    start)."""
    speed = man.start_speed_mps
    try:
        gear = starting_gear(speed / car.wheel_radius_m, car.overall_ratios,
                             driver.upshift_rpm)
    except ValueError as err:
        raise ParameterError(manoeuvre.start_speed_key, manoeuvre.start_value,
                             f"must give a speed the gearing reaches ({err})") from None
    starts: dict[int, tuple[np.ndarray, float]] = {}

    def start_in(gear: int) -> tuple[np.ndarray, float]:
        """The steady start in ``gear`` and the throttle that holds it (computed once)."""
        if gear not in starts:
            ratio = car.overall_ratios[gear]
            state, throttle = steady_straight_state(car, tyre, speed, ratio)
            try:
                throttle = manoeuvre.start_state(car, tyre.coefficients, diff, state, ratio,
                                                 throttle)
            except ValueError as err:
                raise ParameterError(manoeuvre.start_speed_key, manoeuvre.start_value,
                                     f"must give a start the car can hold on this path ({err}: "
                                     "beyond its steady limit)") from None
            starts[gear] = state, throttle
        return starts[gear]

    def engine_speed_radps(gear: int) -> float:
        state = start_in(gear)[0]
        return car.overall_ratios[gear] * 0.5 * (state[W_FL] + state[W_FR])

    try:
        gear = manoeuvre.start_gear(car, gear, engine_speed_radps)
    except ParameterError:
        raise
    except ValueError as err:
        raise ParameterError(manoeuvre.start_speed_key, manoeuvre.start_value,
                             f"must give a start the test's gear rule allows ({err})") from None
    state, throttle = start_in(gear)
    if not 0.0 <= throttle <= 1.0:
        raise ParameterError(manoeuvre.start_speed_key, manoeuvre.start_value,
                             f"needs throttle {throttle:.2f} in gear {gear + 1} to hold on a "
                             "straight; must be a speed the engine can hold (throttle 0..1)")
    integral = throttle / driver.speed_ki_per_m if driver.speed_ki_per_m > 0 else 0.0
    path, gains = manoeuvre.path(), driver.gains()
    s_m, e_m, _, _ = project(path, state[X], state[Y], 0.0)
    loads = np.empty(4)
    wheel_loads_n(car, state, loads)
    course = _course_rad(path, gains, car, tyre.coefficients, state, loads[2], loads[3], s_m)
    steer = path_steer_rad(path, gains, car.wheelbase_m, speed, course, state[R], s_m, e_m,
                           0.0)
    k_i = scheduled_path_gains(gains, car.wheelbase_m, speed).integral_gain_radpms
    error_integral = (steer - state[STEER]) / k_i if k_i > 0 else 0.0
    return Start(state, gear, integral, error_integral)


def end_reason(end: int, manoeuvre: Manoeuvre, end_s_m: float = math.nan) -> str:
    """Why a run ended, with the limit it reached and the key that sets it (e.g. ``path error
    exceeded manoeuvre.max_path_error_m=5 m``, ``speed shortfall backstop reached
    manoeuvre.speed_shortfall_mps=3 m/s``), and where on the path for leaving the track
    (``end_s_m``, the path distance of the last step)."""
    reason = REASONS[end]
    key, unit = LIMIT_KEYS.get(end, ("", ""))
    if key and hasattr(manoeuvre, key):
        reason += f" manoeuvre.{key}={getattr(manoeuvre, key):g} {unit}"
    if end == FAIL_TRACK:
        reason += f" at {manoeuvre.where(end_s_m)}"
    return reason


def driver_steps(driver: DriverParams, solver: SolverParams) -> int:
    """The integration steps between the driver's samples: its sample time over the step (1
    for a sample time of 0); a ParameterError unless it is a whole number of steps."""
    if driver.sample_time_s == 0.0:
        return 1
    steps = round(driver.sample_time_s / solver.dt_s)
    if steps < 1 or abs(steps * solver.dt_s - driver.sample_time_s) > 1e-9 * solver.dt_s:
        raise ParameterError("driver.sample_time_s", driver.sample_time_s,
                             f"must be a whole number of integration steps (solver.dt_s="
                             f"{solver.dt_s:g} s)")
    return steps


def loop_compiled() -> bool:
    """Whether the simulation's compiled loop is ready (compiled here or in numba's cache):
    else the next run compiles it first, one to two minutes on one core."""
    return compiled_or_cached(_run)


def simulate(vehicle: VehicleParams, tyre: MagicFormula, diff: Differential,
             driver: DriverParams, manoeuvre: Manoeuvre,
             solver: SolverParams) -> SimulationResult:
    """Run one manoeuvre and return its time series, events and summary."""
    wall = time.perf_counter()
    if not tyre.coefficients.PTX1 > 0.0:
        raise ParameterError("tyre.tir_file", tyre.source,
                             "gives no longitudinal relaxation length (PTX1 = 0); the "
                             "simulation needs the MF 5.2 transient coefficients PTX1-3")
    if manoeuvre.model().brakes and not vehicle.brake_torque_max_nm > 0.0:
        raise ParameterError("vehicle.brake_torque_max_nm", vehicle.brake_torque_max_nm,
                             f"must be > 0 for manoeuvre kind {manoeuvre.kind!r}, whose "
                             "driver brakes")
    car = vehicle.constants(tyre.unloaded_radius_m, tyre.vx_low_mps,
                            driver.steer_time_constant_s, manoeuvre.road_friction_scale())
    man = manoeuvre.model_for(car, tyre)
    diff_model = diff.model()
    start = _start(car, tyre, diff_model, driver, manoeuvre, man)
    max_steps = math.ceil(man.time_limit_s / solver.dt_s)
    out = Recorder(np.full((max_steps // solver.log_every + 2, N_CHANNELS), np.nan),
                   np.zeros((MAX_EVENTS, 3)))
    (end, steps, n_log, n_events, n_eval, finish_time, peak_ay, limit_ay,
     max_error, end_s) = _run(car, tyre.coefficients, diff_model, manoeuvre.path(), driver.gains(),
                       man, Stepping(solver.dt_s, solver.log_every, max_steps,
                                     driver_steps(driver, solver), solver.limit_window_steps),
                       start, out)
    wall = time.perf_counter() - wall
    ok = end in OK_ENDS
    channels = {c.name: out.log[:n_log, k].astype(c.dtype) for k, c in enumerate(CHANNELS)}
    numbers = {
        "manoeuvre_time_s": finish_time if ok else math.nan,
        "peak_lateral_acceleration_mps2": peak_ay,
        "lateral_acceleration_limit_mps2": limit_ay,
        "max_path_error_m": max_error, "end_time_s": steps * solver.dt_s,
        # the end state (the loop changes the start's state in place)
        **{f"tyre_work_{wheel}_j": float(start.state[TW_FL + i])
           for i, wheel in enumerate(WHEELS)},
        "tyre_work_total_j": float(start.state[TW_FL:TW_FL + 4].sum()),
        "brake_work_j": float(start.state[BRAKE_WORK])}
    produced = summary_numbers(manoeuvre)
    numbers = {name: value if name in produced else math.nan for name, value in numbers.items()}
    if ok:
        numbers.update(manoeuvre.measures(channels))
    reason = end_reason(end, manoeuvre, end_s)
    summary = Summary(status="ok" if ok else "failed", error="" if ok else reason,
                      end_reason=reason,
                      sim_wall_time_s=wall, **numbers)
    return SimulationResult(
        channels=channels,
        events=[(float(t), EVENT_NAMES[int(code)], int(v))
                for t, code, v in out.events[:n_events]],
        summary=summary, steps=steps, derivative_evaluations=n_eval)
