"""Whole-manoeuvre behaviour: convergence, lock-up in the car, symmetry, failures, skid pan."""

from __future__ import annotations

import math
from dataclasses import asdict, replace

import numpy as np
import pytest
from helpers import BOOK, car_constants, inputs

from lsd_core.channels import NAMES as CHANNELS
from lsd_core.differential import STUCK
from lsd_core.differentials import KINDS
from lsd_core.params import ParameterError
from lsd_core.simulate import (
    L_E,
    L_E2,
    L_F1,
    L_F2,
    L_F3,
    L_Q,
    L_RATE,
    L_STAGE2,
    LAG_FACTOR_FROM,
    LIMIT_WINDOW_S,
    SolverParams,
    Workspace,
    _lag_coefficients,
    _rk4_step,
    _window_mean,
    driver_steps,
)
from lsd_core.units import GRAVITY_MPS2
from lsd_core.vehicle import (
    A_LAG_RATE,
    KAPPA_FL,
    N_AUX,
    N_STATE,
    STEER,
    VY,
    Commands,
    R,
    derivatives,
    steady_straight_state,
)
from pipeline.build import manoeuvre_from_config

PATH_LENGTH_M = 120.0 + 25.0 * math.pi
TYRE, CAR = inputs().tyre, inputs().vehicle


def corner(kind, speed, *overrides):
    return inputs(f"diff={kind}", f"manoeuvre.speed_mps={speed}", *overrides).simulate()


@pytest.fixture(scope="module")
def corners():
    return {(kind, speed): corner(kind, speed) for kind in KINDS for speed in (15.0, 27.5)}


@pytest.mark.parametrize("speed", [15.0, 27.5])
@pytest.mark.parametrize("kind", ["open", "vcp"])
def test_halving_the_step_changes_little(kind, speed, corners):
    """The corner's step (conf/solver: 5 ms) against half of it."""
    fine = corner(kind, speed, "solver.dt_s=0.0025").summary
    base = corners[(kind, speed)].summary
    assert base.status == fine.status == "ok"
    assert abs(base.manoeuvre_time_s - fine.manoeuvre_time_s) < 1e-3
    assert abs(base.peak_lateral_acceleration_mps2
               - fine.peak_lateral_acceleration_mps2) < 0.01


def test_channels_complete_finite_and_deterministic(corners):
    run = corners[("vcp", 27.5)]
    assert tuple(run.channels) == CHANNELS
    lengths = {len(v) for v in run.channels.values()}
    assert len(lengths) == 1 and lengths.pop() > 500
    for name, values in run.channels.items():
        assert np.all(np.isfinite(values.astype(float))), name
    again = corner("vcp", 27.5)
    for name, values in run.channels.items():
        assert np.array_equal(values, again.channels[name]), name
    assert again.summary.manoeuvre_time_s == run.summary.manoeuvre_time_s


def test_sub_limit_corner_holds_line_and_speed(corners):
    for kind in KINDS:
        run = corners[(kind, 15.0)]
        s = run.summary
        assert s.status == "ok" and s.max_path_error_m < 0.2, kind
        assert s.manoeuvre_time_s == pytest.approx(PATH_LENGTH_M / 15.0, rel=2e-3)
        assert s.peak_lateral_acceleration_mps2 == pytest.approx(15.0**2 / 50.0, rel=0.1)


def test_locked_wheels_turn_together(corners):
    for speed in (15.0, 27.5):
        ch = corners[("locked", speed)].channels
        assert np.array_equal(ch["wheel_speed_fl_radps"], ch["wheel_speed_fr_radps"])
        assert np.all(ch["diff_locked"])


def test_open_differential_never_biases(corners):
    ch = corners[("open", 27.5)].channels
    assert np.all(ch["diff_bias_torque_nm"] == 0.0)
    # the unloaded inner (right) wheel of the right-hand bend spins up: rolling, it would turn
    # slower than the outer one (by ~3 rad/s here); spinning, it turns faster
    assert np.min(ch["wheel_speed_fl_radps"] - ch["wheel_speed_fr_radps"]) < -1.0


@pytest.mark.parametrize("kind", ["plate", "vc", "vcp"])
def test_bias_within_capacity_from_faster_to_slower(kind, corners):
    ch = corners[(kind, 27.5)].channels
    bias, cap = ch["diff_bias_torque_nm"], ch["diff_locking_torque_nm"]
    assert np.all(np.abs(bias) <= cap + 1e-9)
    faster_left = np.sign(ch["wheel_speed_fl_radps"] - ch["wheel_speed_fr_radps"])
    # T_b = T_right - T_left > 0 sends torque to the right wheel, the slower one (on the step
    # a pair breaks free its speeds are still equal, so those rows are left out)
    slipping = ~ch["diff_locked"] & (faster_left != 0)
    assert np.all(np.sign(bias[slipping]) == faster_left[slipping])
    assert slipping.any() and ch["diff_locked"].any()


def test_locked_axle_resists_turn_in_at_low_speed(corners):
    """A locked axle's yaw moment opposes the yaw rate at 15 m/s (understeer), [PAPER] 4.2."""
    ch = corners[("locked", 15.0)].channels
    bend = np.abs(ch["yaw_rate_radps"]) > 0.2
    assert np.all(np.sign(ch["diff_yaw_moment_nm"][bend]) == -np.sign(ch["yaw_rate_radps"][bend]))
    steer = {kind: np.max(np.abs(corners[(kind, 15.0)].channels["road_wheel_angle_rad"]))
             for kind in KINDS}
    assert max(steer, key=steer.get) == "locked"


def test_left_and_right_corners_mirror():
    right, left = corner("vcp", 27.5), corner("vcp", 27.5, "manoeuvre.direction=1")
    assert left.summary.manoeuvre_time_s == pytest.approx(right.summary.manoeuvre_time_s,
                                                          abs=1e-6)
    np.testing.assert_allclose(left.channels["y_m"], -right.channels["y_m"], atol=1e-6)
    np.testing.assert_allclose(left.channels["road_wheel_angle_rad"],
                               -right.channels["road_wheel_angle_rad"], atol=1e-8)
    np.testing.assert_allclose(left.channels["wheel_speed_fl_radps"],
                               right.channels["wheel_speed_fr_radps"], rtol=1e-8)


def test_impossible_speed_is_a_failed_result_not_a_crash():
    run = corner("open", 40.0)
    assert run.summary.status == "failed" and run.summary.error == (
        "path error exceeded manoeuvre.max_path_error_m=5 m")
    assert math.isnan(run.summary.manoeuvre_time_s)
    assert run.summary.end_time_s < 10.0


def test_time_limit_ends_the_run():
    run = corner("open", 15.0, "manoeuvre.time_limit_s=2.0")
    assert run.summary.status == "failed"
    assert run.summary.error == "time limit reached manoeuvre.time_limit_s=2 s"
    assert run.summary.end_time_s == pytest.approx(2.0)


@pytest.mark.parametrize(("overrides", "reason"), [
    # a rear-heavy car with all its roll stiffness at the rear: oversteer beyond any steer
    (("vehicle.weight_distribution_front=0.25", "vehicle.roll_stiffness_front_fraction=0.0",
      "manoeuvre.speed_mps=32", "manoeuvre.max_path_error_m=50"),
     "spin (sideslip above 30 degrees, lsd_core.simulate.SPIN_SIDESLIP_RAD)"),
    # a 1 ms steering lag at a 10 ms step: far outside RK4's stability limit
    (("driver.steer_time_constant_s=0.001", "solver.dt_s=0.01",
      "solver.log_interval_s=0.01", "manoeuvre.max_path_error_m=100"), "non-finite state"),
    (("manoeuvre=skidpan", "manoeuvre.laps=0.1"), "reached the end of the path"),
])
def test_every_other_failure_reason(overrides, reason):
    """Each way a run can fail ends it with that reason (path error and time limit above)."""
    run = inputs("diff=open", *overrides).simulate()
    assert run.summary.status == "failed" and run.summary.error == reason
    assert run.summary.end_time_s < inputs("diff=open", *overrides).manoeuvre.time_limit_s


def test_the_end_reason_names_what_ended_every_run():
    """A run that ended well says why too: the corner at its end, the skid pan on the paper's
    path error rule or, first, on the speed shortfall backstop (the open car: its spinning
    inner front holds the speed back); a failed run's end reason is its error."""
    corner = inputs("diff=open", "manoeuvre.speed_mps=15").simulate().summary
    assert (corner.status, corner.error, corner.end_reason) == ("ok", "", "finished the path")
    locked = inputs("diff=locked", "manoeuvre=skidpan").simulate().summary
    assert locked.end_reason == "path error limit reached manoeuvre.path_error_limit_m=0.2 m"
    open_pan = inputs("diff=open", "manoeuvre=skidpan").simulate().summary
    assert open_pan.status == "ok" and open_pan.max_path_error_m < 0.2
    assert open_pan.end_reason == ("speed shortfall backstop reached "
                                   "manoeuvre.speed_shortfall_mps=3 m/s")
    failed = inputs("diff=open", "manoeuvre=skidpan", "manoeuvre.laps=0.1").simulate().summary
    assert failed.status == "failed" and failed.end_reason == failed.error != ""


@pytest.mark.parametrize("diff", ["locked", "open"])
def test_slip_saturation_holds_the_driven_wheels_near_their_peak(diff):
    """A low-grip launch in a straight line (a 2 km right-hand circle) with a 1 g speed
    request: the driven wheels (locked: both; open: the inner, right one) pass the slip ratio
    of their peak drive force, and the saturated throttle ([PAPER] Sec. 3) keeps them within
    20 % of it (the tyre's slip lags the wheel over its relaxation length, so the first crossing
    overshoots) instead of spinning up, and over the last second at it (the saturation's
    integral: a proportional cut alone leaves them 4-7 % past it); while saturated the
    throttle is below 1. An instant gearbox: the last second has the shift to second gear,
    whose time in neutral unloads the wheels."""
    launch = inputs(f"diff={diff}", "vehicle.shift_time_s=0", "manoeuvre=skidpan",
                    "manoeuvre.radius_m=2000",
                    "manoeuvre.laps=0.05", "manoeuvre.initial_speed_mps=8",
                    "manoeuvre.hold_time_s=0.5", "manoeuvre.acceleration_request_g=1.0",
                    "manoeuvre.speed_shortfall_mps=50", "manoeuvre.time_limit_s=4",
                    "tyre.scaling.LMUX=0.6")
    ch = launch.simulate().channels
    over = np.maximum(*(ch[f"slip_ratio_{w}"] / launch.tyre.peak_slip_ratio(ch[f"fz_{w}_n"])
                        for w in ("fl", "fr")))
    assert (over > 1.0).sum() > 100  # the demand is beyond the tyres for most of the run
    assert over.max() < 1.2
    assert np.all(np.abs(over[ch["time_s"] > ch["time_s"][-1] - 1.0] - 1.0) < 0.02)
    assert np.all(ch["throttle"][over > 1.05] < 1.0)  # (it acts on the last step's slip)
    assert ch["speed_mps"][-1] < ch["target_speed_mps"][-1] - 10.0  # traction-limited


def test_speed_the_gearing_cannot_hold_is_rejected():
    with pytest.raises(ValueError, match="above what top gear reaches"):
        corner("open", 80.0)


@pytest.fixture(scope="module")
def skidpans():
    return {kind: inputs(f"diff={kind}", "manoeuvre=skidpan").simulate() for kind in KINDS}


def test_skidpan_ends_at_the_limit_on_the_path(skidpans):
    for kind, run in skidpans.items():
        s = run.summary
        assert s.status == "ok" and s.error == "", kind
        assert s.max_path_error_m <= 0.2 + 1e-12
        # no more than the tyres can give: sum of mu_y(Fz_i) Fz_i over the car's mass, at
        # most the peak mu_y at the lightest load any wheel had times (weight + downforce)
        fz = np.concatenate([run.channels[f"fz_{w}_n"] for w in ("fl", "fr", "rl", "rr")])
        mu_max = float(np.max(TYRE.peak_friction(np.maximum(fz, 100.0))[1]))
        speed = run.channels["speed_mps"][-1]
        weight = CAR.mass_kg * GRAVITY_MPS2 + 0.5 * CAR.air_density_kgpm3 * CAR.lift_area_m2 \
            * speed**2
        bound = mu_max * weight / CAR.mass_kg
        assert 0.7 * bound < s.lateral_acceleration_limit_mps2 <= bound, (kind, bound)
    limits = {k: r.summary.lateral_acceleration_limit_mps2 for k, r in skidpans.items()}
    assert limits["locked"] > limits["open"]
    assert limits["plate"] > limits["open"] and limits["vcp"] > limits["open"]


def test_the_limit_is_the_highest_sustained_mean(skidpans):
    """The limit is the highest mean |a_y| over any LIMIT_WINDOW_S past the hold, not the top
    of the slip saturation's cycle: rebuilt from the logged channel (0.1 s of rows), and for
    the open car, whose inner front spins under the saturation, below its peak."""
    hold_s = inputs("manoeuvre=skidpan").manoeuvre.hold_time_s
    for kind, run in skidpans.items():
        ch, s = run.channels, run.summary
        past = ch["time_s"] >= hold_s
        rows = round(LIMIT_WINDOW_S / (ch["time_s"][1] - ch["time_s"][0]))
        ay = np.abs(ch["lateral_acceleration_mps2"][past])
        means = np.convolve(ay, np.full(rows, 1.0 / rows), mode="valid")
        assert s.lateral_acceleration_limit_mps2 == pytest.approx(means.max(), abs=0.02), kind
        assert s.lateral_acceleration_limit_mps2 <= s.peak_lateral_acceleration_mps2, kind
    open_car = skidpans["open"].summary
    assert open_car.peak_lateral_acceleration_mps2 - open_car.lateral_acceleration_limit_mps2 > 0.05


def test_the_window_mean_is_of_the_last_values_only():
    """A sine of the window's period on a constant gives the constant once the window is
    full (NaN before), however many values have passed through it."""
    n = 40
    window, tally = np.zeros(n), np.zeros(2)
    values = 15.0 + 0.3 * np.sin(2.0 * np.pi * np.arange(50 * n) / n)
    means = np.array([_window_mean(window, tally, v) for v in values])
    assert np.isnan(means[:n - 1]).all()
    np.testing.assert_allclose(means[n - 1:], 15.0, rtol=0.0, atol=1e-12)
    assert _window_mean(window, tally, 55.0) == pytest.approx(15.0 + (55.0 - values[-n]) / n)


def test_skidpan_starts_in_steady_state(skidpans):
    """The test starts on its circle in equilibrium (vehicle and driver): the lateral
    acceleration at the start is v^2 / R, and the car stays near the line during the hold
    with its steer held (the driver's path integral set for its gains at the start speed, far
    from the gains' reference speed: a bumpless start)."""
    for kind, run in skidpans.items():
        _assert_starts_in_steady_state(run, kind)


def _assert_starts_in_steady_state(run, kind):
    ch = run.channels
    ay0 = abs(ch["lateral_acceleration_mps2"][0])
    assert ay0 == pytest.approx(7.0**2 / 30.0, rel=0.01), kind
    hold = ch["time_s"] < 4.0
    assert np.max(np.abs(ch["path_error_m"][hold])) < 0.01, kind
    steer = ch["road_wheel_angle_rad"][hold]
    assert np.max(np.abs(steer - steer[0])) < 2e-4, kind  # 0.01 deg


def test_skidpan_starts_in_steady_state_with_the_sideslip_model():
    """The bumpless start sets the path integral on the course the driver feeds back, the
    steady-state sideslip model's with the rear tyres' loads at the start."""
    run = inputs("diff=plate", "manoeuvre=skidpan",
                 "driver.course_sideslip_model_share=1").simulate()
    _assert_starts_in_steady_state(run, "plate")


def test_plate_and_vcp_lock_the_front_wheels_on_the_skidpan(skidpans):
    for kind in ("plate", "vcp"):
        run = skidpans[kind]
        assert "lock" in [name for _, name, _ in run.events], kind
        ch = run.channels
        locked = ch["diff_locked"] & (ch["time_s"] > 5.0)
        assert locked.any()
        assert np.array_equal(ch["wheel_speed_fl_radps"][locked],
                              ch["wheel_speed_fr_radps"][locked])


def test_solver_settings_are_checked():
    with pytest.raises(ParameterError, match=r"solver.dt_s=0.0: must be between 0 and 0.01"):
        SolverParams(dt_s=0.0, log_interval_s=0.01)
    with pytest.raises(ParameterError, match=r"solver.log_interval_s=0.0105: must be a whole"):
        SolverParams(dt_s=0.001, log_interval_s=0.0105)


def test_the_driver_samples_at_its_own_rate():
    """A whole number of steps between samples (every step for 0); else one line naming the
    key, from a run too."""
    driver = inputs().driver
    solver = SolverParams(dt_s=0.00125, log_interval_s=0.01)
    assert driver.sample_time_s == 0.0 and driver_steps(driver, solver) == 1  # the default
    assert driver_steps(replace(driver, sample_time_s=0.0025), solver) == 2
    with pytest.raises(ParameterError, match=r"^driver.sample_time_s=0.003: must be a whole "
                                             r"number of integration steps \(solver.dt_s="):
        driver_steps(replace(driver, sample_time_s=0.003), solver)
    with pytest.raises(ParameterError, match=r"^driver.sample_time_s=0.001: must be a whole"):
        inputs("solver.dt_s=0.0025", "driver.sample_time_s=0.001").simulate()


def test_a_controlled_clutch_is_sampled_with_the_driver():
    """Its controller is one of the car's controllers, sampled with the driver (a step of 2.5
    ms, a sample every 5 ms): with a perfect actuator its torque holds between samples and
    moves at each, so a finer step refines the car alone."""
    torque = inputs("manoeuvre=split_mu", "diff=active", "diff.actuator_time_constant_s=0",
                    "solver.dt_s=0.0025", "solver.log_interval_s=0.0025",
                    "driver.sample_time_s=0.005").simulate().channels["diff_locking_torque_nm"]
    n = torque.size // 2 * 2
    assert np.array_equal(torque[1:n:2], torque[0:n:2])  # held between samples
    assert np.mean(torque[2:n:2] != torque[1:n - 1:2]) > 0.9  # a new command at each


@pytest.mark.parametrize(("overrides", "within_s"), [
    (("manoeuvre=lap", "track=oschersleben", "diff=open"), 2e-4),
    (("manoeuvre=split_mu", "diff=active"), 5e-4),
])
def test_the_controllers_read_the_state_of_their_sample(overrides, within_s):
    """The driver's slip saturations and a controlled clutch's controller read the slips,
    loads and input torque of the state at their sample, not of the step before, which would
    put a delay of one car step in their loops, a first-order error (the open car's lap 2.6
    ms, the controlled clutch's split-friction run 1.2 ms). With both at 400 Hz, halving the
    car's step moves the time of a run they act on by far less than the 1 ms budget."""
    def time_s(dt_s):
        summary = inputs(*overrides, f"solver.dt_s={dt_s}", "driver.sample_time_s=0.0025"
                         ).simulate().summary
        assert summary.status == "ok"
        return summary.lap_time_s if "manoeuvre=lap" in overrides else summary.manoeuvre_time_s

    assert abs(time_s(0.00125) - time_s(0.0025)) < within_s


@pytest.mark.parametrize(("overrides", "message"), [
    ({"kind": "corner"}, r"manoeuvre.speed_mps=None: required for manoeuvre kind 'corner'"),
    ({"kind": "slalom"}, r"manoeuvre.kind='slalom': must be one of corner, skidpan"),
])
def test_manoeuvre_fields_follow_the_kind(overrides, message):
    with pytest.raises(ParameterError, match=message):
        manoeuvre_from_config(overrides)
    pan = {"kind": "skidpan", **asdict(inputs("manoeuvre=skidpan").manoeuvre)}
    with pytest.raises(ParameterError, match=r"manoeuvre.speed_mps=20.0: not a parameter of"):
        manoeuvre_from_config({**pan, "speed_mps": 20.0})


def _turning():
    """A VCP car turning at 27.5 m/s in third, its commands held, and its derivative function
    (state -> derivative, aux outputs), for rebuilding a step by hand."""
    run_in = inputs("diff=vcp", "manoeuvre.speed_mps=27.5")
    car = car_constants(run_in)
    state, _ = steady_straight_state(car, run_in.tyre, 27.5, car.overall_ratios[3])
    state[VY], state[R], state[STEER] = -0.3, 0.2, 0.04
    tyre, diff = run_in.tyre.coefficients, run_in.diff.model()
    commands = Commands(0.05, 0.8, 0.0, car.overall_ratios[3], math.nan)

    def f(x):
        dx, aux = np.empty(N_STATE), np.empty(N_AUX)
        derivatives(car, tyre, diff, x, commands, STUCK, dx, aux)
        return dx, aux

    return car, tyre, diff, state, commands, f


def test_one_integration_step_is_classical_rk4():
    """At a 2.5 ms step every wheel's r dt is below LAG_FACTOR_FROM: the step is RK4 (Butcher
    tableau 0, 1/2, 1/2, 1; weights 1/6, 1/3, 1/3, 1/6) with the driver's commands and the
    lock mode held: rebuilt here from the derivative function."""
    car, tyre, diff, state, commands, f = _turning()
    dt = 0.0025
    k1, start = f(state)
    assert np.all(start[A_LAG_RATE:A_LAG_RATE + 4] * dt <= LAG_FACTOR_FROM)
    k2 = f(state + 0.5 * dt * k1)[0]
    k3 = f(state + 0.5 * dt * k2)[0]
    k4 = f(state + dt * k3)[0]
    expected = state + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    work = Workspace(k1.copy(), *(np.empty(N_STATE) for _ in range(4)), start,
                     np.empty(N_AUX), np.empty((8, 4)))
    stepped = state.copy()
    _rk4_step(car, tyre, diff, stepped, commands, STUCK, dt, work)
    np.testing.assert_allclose(stepped, expected, rtol=1e-13, atol=1e-13)
    assert np.max(np.abs(k4 - k1)) > 1e-3  # the stages differ: the weights matter


@pytest.mark.parametrize("rate_dt", [2.5, 5.0, 20.0, 200.0])
def test_a_fast_lag_is_stepped_by_its_analytic_response(rate_dt):
    """A lagging slip whose decay r dt passes LAG_FACTOR_FROM is stepped by ETDRK4, exact for
    the relaxation's own response: dk/dt = -r k + g with g constant (a step of the kinematic
    slip) has k(t) = exp(-r t) k0 + g (1 - exp(-r t)) / r, at the half step (the stage) and
    at the step's end; below the factor, RK4's weights."""
    dt, k0, g = 0.005, 0.08, 3.0
    rate = rate_dt / dt
    lag = np.zeros((8, 4))
    _lag_coefficients(lag, rate, 2, dt)
    e2, e, q, f1, f2, f3 = (lag[row, 2] for row in (L_E2, L_E, L_Q, L_F1, L_F2, L_F3))

    def exact(t):
        return math.exp(-rate * t) * k0 + g * (1.0 - math.exp(-rate * t)) / rate

    # N = f + r k is the forcing g at every stage
    assert e2 * k0 + q * g == pytest.approx(exact(0.5 * dt), rel=1e-12)
    assert e * k0 + (f1 + 4.0 * f2 + f3) * g == pytest.approx(exact(dt), rel=1e-12)
    assert lag[L_RATE, 2] == rate and not lag[:, [0, 1, 3]].any()  # column 2 only
    _lag_coefficients(lag, LAG_FACTOR_FROM / dt, 0, dt)
    assert list(lag[:L_STAGE2, 0]) == [0.0, 1.0, 1.0, dt / 2, dt / 6, dt / 6, dt / 6]


def test_a_step_is_rk4_with_the_fast_lags_by_etdrk4():
    """At a 20 ms step every wheel's r dt is past LAG_FACTOR_FROM: the step is RK4 for the
    car, ETDRK4 (Cox and Matthews 2002, on the same stages) for the four lagging slips, the
    driver's commands and the lock mode held: rebuilt here from the derivative function."""
    car, tyre, diff, state, commands, f = _turning()
    dt = 0.02
    k1, aux = f(state)
    rate = aux[A_LAG_RATE:A_LAG_RATE + 4]
    assert np.all(rate * dt > LAG_FACTOR_FROM)
    lag = np.empty((8, 4))
    for j in range(4):
        _lag_coefficients(lag, rate[j], j, dt)
    e2, e, q, f1, f2, f3 = lag[L_E2], lag[L_E], lag[L_Q], lag[L_F1], lag[L_F2], lag[L_F3]
    slips = slice(KAPPA_FL, KAPPA_FL + 4)

    a = state + 0.5 * dt * k1
    n1 = k1[slips] + rate * state[slips]
    a[slips] = e2 * state[slips] + q * n1
    k2 = f(a)[0]
    n2 = k2[slips] + rate * a[slips]
    b = state + 0.5 * dt * k2
    b[slips] = e2 * state[slips] + q * n2
    k3 = f(b)[0]
    n3 = k3[slips] + rate * b[slips]
    c = state + dt * k3
    c[slips] = e2 * a[slips] + q * (2.0 * n3 - n1)
    k4 = f(c)[0]
    n4 = k4[slips] + rate * c[slips]
    expected = state + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    expected[slips] = e * state[slips] + f1 * n1 + 2.0 * f2 * (n2 + n3) + f3 * n4
    work = Workspace(k1.copy(), *(np.empty(N_STATE) for _ in range(4)), aux,
                     np.empty(N_AUX), np.empty((8, 4)))
    stepped = state.copy()
    _rk4_step(car, tyre, diff, stepped, commands, STUCK, dt, work)
    np.testing.assert_allclose(stepped, expected, rtol=1e-12, atol=1e-12)
    assert np.max(np.abs(expected[slips] - state[slips])) > 1e-4  # the slips moved


@pytest.mark.parametrize("kind", ["open", "vcp"])
def test_a_wheel_near_lift_off_does_not_bound_the_step(kind):
    """At 28 m/s the lifted inner rear's lag, at the relaxation length's floor, decays at
    560 1/s: RK4 alone is unstable there above 5 ms (at 7.5 ms its corner ran 0.2 s long and
    its peak lateral acceleration fell by 0.3-0.9 m/s^2). With that lag stepped by its
    exponential, 7.5 ms stays within the accuracy budget of the default 5 ms."""
    coarse = corner(kind, 28.0, "solver.dt_s=0.0075", "solver.log_interval_s=0.015").summary
    base = corner(kind, 28.0).summary
    assert coarse.status == base.status == "ok"
    assert abs(coarse.manoeuvre_time_s - base.manoeuvre_time_s) < 1e-3
    assert abs(coarse.peak_lateral_acceleration_mps2
               - base.peak_lateral_acceleration_mps2) < 0.01


def test_manoeuvre_time_is_interpolated_at_the_path_end():
    """The run finishes between two steps: the time at which the distance reaches the path
    length, by linear extrapolation from the last logged samples (constant speed over 10 ms
    to a few micrometres), not the step time."""
    run = corner("open", 27.5)
    t, s = run.channels["time_s"], run.channels["distance_m"]
    speed = (s[-1] - s[-2]) / (t[-1] - t[-2])
    expected = t[-1] + (PATH_LENGTH_M - s[-1]) / speed
    assert run.summary.manoeuvre_time_s == pytest.approx(expected, abs=2e-5)


def test_tyre_without_relaxation_length_is_refused():
    """The simulation's tyre slip lags over the .tir file's relaxation length; a file without
    one (Pacejka's MF 6.1 example: PTX1 = 0) is refused with the key and the reason."""
    book = inputs(f"tyre.tir_file={BOOK}")
    with pytest.raises(ParameterError, match=r"tyre.tir_file=.*PTX1 = 0"):
        book.simulate()
