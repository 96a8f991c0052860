"""Driver: preview steering signs and steady-state geometry, PI throttle, gear choice."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from helpers import car_constants, inputs

from lsd_core.driver import (
    SCHEDULE_MIN_SPEED_MPS,
    DriverGains,
    axle_side_force_n,
    axle_slip_angle_for_force_rad,
    feedback_course_rad,
    front_slip_limited_steer_rad,
    path_steer_rad,
    select_gear,
    slip_saturation_scale,
    starting_gear,
    steady_state_sideslip_rad,
    throttle_update,
)
from lsd_core.params import ParameterError
from lsd_core.path import RIGHT, corner_path, mean_heading_rad
from lsd_core.tyre import mounted_tyre_forces, side_force_curve, side_force_peak_tan
from lsd_core.units import RADPS_PER_RPM

STRAIGHT = corner_path(500.0, 50.0, math.pi / 2, 60.0, RIGHT)
K_P, X_LA, K_I, WHEELBASE = 0.15, 30.0, 0.1, 2.6


def gains(window=(0.0, 0.4), understeer=0.0, yaw_rate_gain_s=0.0, reference_speed_mps=0.0):
    return DriverGains(
        path_error_gain_radpm=K_P, lookahead_distance_m=X_LA, feedforward_window_s=window,
        understeer_gradient_radpmps2=understeer, yaw_rate_gain_s=yaw_rate_gain_s,
        steer_limit_rad=math.radians(25.0),
        path_error_integral_gain_radpms=K_I, path_error_integral_time_s=1.0,
        front_slip_limit_factor=1.0, speed_kp_per_mps=0.0, speed_ki_per_m=0.0,
        speed_integral_band_mps=1.0, slip_saturation_gain=1.0,
        slip_saturation_rate_per_s=10.0, upshift_radps=900.0,
        downshift_radps=400.0, brake_slip_saturation=True, brake_slip_saturation_gain=1.0,
        gain_reference_speed_mps=reference_speed_mps, course_sideslip_model_share=0.0)


def steer(path, s, error=0.0, course=0.0, speed=20.0, integral=0.0, yaw_rate=0.0, **kwargs):
    """The command with the car at ``s`` along ``path``, ``error`` to its left, yawing at
    ``yaw_rate`` (fed back only with a ``yaw_rate_gain_s``)."""
    heading = path.point(s)[2]
    return path_steer_rad(path, gains(**kwargs), WHEELBASE, speed, heading + course, yaw_rate,
                          s, error, integral)


def test_feedback_steers_back_towards_the_path():
    """On a straight: delta = -K_p (e + x_la sin(chi - psi_path)) - K_I int(e)."""
    assert steer(STRAIGHT, 10.0, error=1.0) == pytest.approx(-K_P)  # left of path: steer right
    assert steer(STRAIGHT, 10.0, error=-1.0) == pytest.approx(K_P)
    assert steer(STRAIGHT, 10.0, course=0.05) == pytest.approx(-K_P * X_LA * math.sin(0.05))
    assert steer(STRAIGHT, 10.0, integral=0.5) == pytest.approx(-K_I * 0.5)
    assert steer(STRAIGHT, 10.0, error=50.0) == pytest.approx(-math.radians(25.0))  # the rack


def test_scheduled_path_gains_demand_the_same_lateral_acceleration_at_every_speed():
    """With a reference speed the gains hold there and are scaled elsewhere by the steady
    steer per lateral acceleration, (L + K_ug V^2) / V^2: a metre of error asks for the same
    lateral acceleration at every speed, and the lookahead is the same preview time ahead."""
    k_ug, reference = 0.001, 25.0

    def per_lateral_acceleration(speed):
        return (WHEELBASE + k_ug * speed**2) / speed**2

    for speed in (10.0, 25.0, 40.0):
        scale = per_lateral_acceleration(speed) / per_lateral_acceleration(reference)
        kw = {"speed": speed, "understeer": k_ug, "reference_speed_mps": reference}
        assert steer(STRAIGHT, 10.0, error=0.1, **kw) == pytest.approx(-0.1 * K_P * scale,
                                                                       rel=1e-12)
        assert steer(STRAIGHT, 10.0, integral=0.05, **kw) == pytest.approx(-K_I * 0.05 * scale,
                                                                          rel=1e-12)
        assert steer(STRAIGHT, 10.0, course=0.005, **kw) == pytest.approx(
            -K_P * scale * X_LA * speed / reference * math.sin(0.005), rel=1e-12)
        # the lateral acceleration a metre of error asks for: K_p at the reference speed
        demand = -steer(STRAIGHT, 10.0, error=0.1, **kw) / 0.1 / per_lateral_acceleration(speed)
        assert demand == pytest.approx(K_P / per_lateral_acceleration(reference), rel=1e-12)
    # unscheduled (0, the runs stored before the schedule): the same gains at every speed
    assert steer(STRAIGHT, 10.0, error=1.0, speed=10.0) == pytest.approx(-K_P)
    # near standstill the schedule holds its value at SCHEDULE_MIN_SPEED_MPS
    slow = {"understeer": k_ug, "reference_speed_mps": reference, "error": 0.1}
    assert steer(STRAIGHT, 10.0, speed=1.0, **slow) == steer(
        STRAIGHT, 10.0, speed=SCHEDULE_MIN_SPEED_MPS, **slow)


def test_curvature_feedforward_is_the_steady_state_steer():
    """On the bend, on the line: delta = (L + K_ug V^2) kappa (Ackermann plus understeer)."""
    kappa = -1.0 / 50.0
    assert steer(STRAIGHT, 550.0) == pytest.approx(WHEELBASE * kappa, rel=1e-9)
    k_ug = 0.002  # rad per m/s^2
    assert steer(STRAIGHT, 550.0, understeer=k_ug) == pytest.approx(
        (WHEELBASE + k_ug * 20.0**2) * kappa, rel=1e-9)


def test_yaw_rate_is_fed_back_against_the_steered_lines():
    """delta gains -K_r (r - V kappa_ahead): none on the line's yaw rate, and a car yawing
    faster into the bend than its line is steered out of it (both on the straight and on the
    bend, where the line's yaw rate is V / R into the turn)."""
    k_r, speed, kappa = 0.3, 20.0, -1.0 / 50.0
    assert steer(STRAIGHT, 10.0, yaw_rate=0.1, yaw_rate_gain_s=k_r) == pytest.approx(-k_r * 0.1)
    on_line = steer(STRAIGHT, 550.0, yaw_rate=speed * kappa, yaw_rate_gain_s=k_r)
    assert on_line == pytest.approx(WHEELBASE * kappa, rel=1e-9)
    faster = steer(STRAIGHT, 550.0, yaw_rate=speed * kappa - 0.1, yaw_rate_gain_s=k_r)
    assert faster - on_line == pytest.approx(k_r * 0.1, rel=1e-9)  # steers left, out of it


def test_turn_in_ramps_over_the_preview_window():
    """Before the bend the feedforward is the mean curvature over the window V [t0, t1]
    ahead: zero until the bend enters the window, then the share of the window on the arc.
    The feedback's course reference is the steered line's heading (the path's heading averaged
    over a window of that length centred on the car), so a car on that line gets no feedback."""
    kappa = -1.0 / 50.0
    reach = 20.0 * 0.4  # 8 m ahead at 20 m/s
    assert steer(STRAIGHT, 500.0 - reach - 0.5) == 0.0
    for inside in (2.0, 4.0, 6.0):
        s = 500.0 - reach + inside
        line = mean_heading_rad(STRAIGHT, s - 0.5 * reach, s + 0.5 * reach)
        assert steer(STRAIGHT, s, course=line) == pytest.approx(
            WHEELBASE * kappa * inside / reach, rel=1e-9)
        # on the path's own heading instead, the feedback turns it in towards the line
        assert steer(STRAIGHT, s) == pytest.approx(
            WHEELBASE * kappa * inside / reach + K_P * X_LA * math.sin(line), rel=1e-9)
    assert steer(STRAIGHT, 500.0, window=(0.2, 0.4),
                 course=mean_heading_rad(STRAIGHT, 498.0, 502.0)) == pytest.approx(
        WHEELBASE * kappa, rel=1e-9)


def test_steer_is_kept_within_the_front_tyres_peak_slip():
    """The front slip alpha ~ beta_f - delta stays within the peak slip angle."""
    peak = math.radians(5.0)
    beta_f = math.radians(-2.0)
    assert front_slip_limited_steer_rad(math.radians(-12.0), beta_f, peak, 1.0) == \
        pytest.approx(math.radians(-7.0))
    assert front_slip_limited_steer_rad(math.radians(4.0), beta_f, peak, 1.0) == \
        pytest.approx(math.radians(3.0))
    assert front_slip_limited_steer_rad(math.radians(-4.0), beta_f, peak, 1.0) == \
        math.radians(-4.0)  # within reach: unchanged
    assert front_slip_limited_steer_rad(math.radians(-12.0), beta_f, peak, 2.0) == \
        pytest.approx(math.radians(-12.0))


@pytest.fixture(scope="module")
def car_and_tyre():
    """The default car's constants and the tests' tyre's coefficients (helpers.TEST_CAR)."""
    built = inputs()
    return car_constants(built), built.tyre.coefficients


def curves(tyre, loads_n):
    """The side force curves of an axle's left and right tyres at these loads."""
    return side_force_curve(tyre, loads_n[0]), side_force_curve(tyre, loads_n[1])


@pytest.mark.parametrize("loads_n", [(2000.0, 4000.0), (0.0, 3000.0), (3500.0, 3500.0)])
def test_axle_side_force_is_the_mounted_tyres(car_and_tyre, loads_n):
    """The axle's Fy0 is its two tyres' Fy as the car mounts them (the right one mirrored) at
    zero longitudinal slip."""
    _, tyre = car_and_tyre
    for alpha in (-0.1, -0.01, 0.0, 0.02, 0.08):
        mounted = sum(mounted_tyre_forces(tyre, fz, 0.0, alpha, 0.0, 25.0, right)[1]
                      for fz, right in zip(loads_n, (False, True), strict=True))
        assert axle_side_force_n(*curves(tyre, loads_n), alpha) == pytest.approx(
            mounted, rel=1e-12, abs=1e-9)


@pytest.mark.parametrize("loads_n", [(2000.0, 4000.0), (0.0, 3000.0), (3500.0, 3500.0)])
@pytest.mark.parametrize("alpha_deg", [0.5, 2.0, 4.0])
def test_axle_slip_angle_for_force_inverts_the_axles_force(car_and_tyre, loads_n, alpha_deg):
    """A round trip through the axle's Fy0: the slip angle that carries an axle's force at
    alpha is alpha, either way round (a tyre off the ground carries none: the other alone)."""
    _, tyre = car_and_tyre
    for alpha in (math.radians(alpha_deg), -math.radians(alpha_deg)):
        force = axle_side_force_n(*curves(tyre, loads_n), alpha)
        assert axle_slip_angle_for_force_rad(*curves(tyre, loads_n), force) == pytest.approx(
            alpha, abs=1e-7)


def test_axle_slip_angle_for_force_beyond_the_axles_reach(car_and_tyre):
    """No force: no slip; more than the axle carries: the slip angle of the larger of its
    tyres' peaks, on the side that pushes the force's way; both tyres in the air: none."""
    _, tyre = car_and_tyre
    left, right = curves(tyre, (2000.0, 4000.0))
    assert axle_slip_angle_for_force_rad(left, right, 0.0) == 0.0
    for force in (1e5, -1e5):
        toward = -math.copysign(1.0, force)  # ISO-W: a positive slip angle pushes rightward
        peak = max(toward * side_force_peak_tan(left, toward),
                   -toward * side_force_peak_tan(right, -toward))
        assert axle_slip_angle_for_force_rad(left, right, force) == math.atan(toward * peak)
    assert axle_slip_angle_for_force_rad(*curves(tyre, (0.0, 0.0)), 1e3) == 0.0


def test_steady_state_sideslip_is_the_bicycle_models(car_and_tyre):
    """Kinematic at low speed (b kappa); at a small lateral acceleration the linear bicycle
    model's b kappa - m (a / L) V^2 kappa / C_r with C_r the rear tyres' cornering stiffness
    at their loads; odd in the curvature."""
    car, tyre = car_and_tyre
    fz = 0.5 * 5000.0
    kappa = 1.0 / 100.0
    assert steady_state_sideslip_rad(car, tyre, kappa, 0.5, fz, fz) == pytest.approx(
        car.cg_to_rear_m * kappa, rel=1e-3)
    speed = 8.0  # 0.64 m/s^2
    stiffness = -axle_side_force_n(*curves(tyre, (fz, fz)), 1e-5) / 1e-5
    linear = (car.cg_to_rear_m * kappa
              - car.mass_kg * car.cg_to_front_m / car.wheelbase_m * speed**2 * kappa / stiffness)
    beta = steady_state_sideslip_rad(car, tyre, kappa, speed, fz, fz)
    assert beta == pytest.approx(linear, rel=0.01)
    assert steady_state_sideslip_rad(car, tyre, -kappa, speed, fz, fz) == -beta
    assert steady_state_sideslip_rad(car, tyre, 0.0, speed, fz, fz) == 0.0


def test_feedback_course_shares_the_model_and_the_cars_sideslip():
    """chi = psi + beta: the car's own sideslip with no share of the model, the model's with
    all of it, in proportion between."""
    heading, own, model = 0.3, -0.02, 0.01
    for share, beta in ((0.0, own), (1.0, model), (0.25, 0.75 * own + 0.25 * model)):
        course_gains = gains()._replace(course_sideslip_model_share=share)
        assert feedback_course_rad(course_gains, heading, own, model) == pytest.approx(
            heading + beta, abs=1e-15)


def pi(error, integral, band, scale, brakes=False, brake_scale=1.0):
    """throttle_update with the test's gains: dt 0.01 s, kp 0.3, ki 0.3."""
    return throttle_update(error, integral, 0.01, 0.3, 0.3, band, scale, brakes, brake_scale,
                           0.0)


def test_pi_throttle():
    throttle, brake, integral, cut = pi(1.0, 0.5, 2.0, 1.0)
    assert throttle == pytest.approx(0.3 * 1.0 + 0.3 * 0.5)
    assert integral == pytest.approx(0.51) and cut == 0.0 and brake == 0.0
    # beyond the integration band the integral holds (lost distance is not won back)
    throttle, _, integral, _ = pi(1.0, 0.5, 0.5, 1.0)
    assert throttle == pytest.approx(0.3 * 1.0 + 0.3 * 0.5) and integral == 0.5
    # saturated (scale 0.6): the throttle is scaled and the integral holds
    throttle, _, integral, cut = pi(1.0, 0.5, 2.0, 0.6)
    assert throttle == pytest.approx(0.45 * 0.6) and integral == 0.5
    assert cut == pytest.approx(0.45 * 0.4)  # the cut is what the saturation took off
    # output limits: no wind-up beyond full or closed throttle
    assert pi(10.0, 5.0, 20.0, 1.0) == (1.0, 0.0, 5.0, 0.0)
    assert pi(-10.0, -5.0, 20.0, 1.0) == (0.0, 0.0, -5.0, 0.0)
    # a demand beyond full throttle is clamped to 1 first, then scaled:
    # raw 0.3 * 10 + 0.3 * 5 = 4.5 -> 1 -> 0.6
    throttle, _, integral, cut = pi(10.0, 5.0, 20.0, 0.6)
    assert throttle == pytest.approx(0.6) and integral == 5.0 and cut == pytest.approx(0.4)


def test_pi_brake():
    """Where the driver brakes, the PI's demand below zero is the pedal, scaled by the brake
    slip saturation; the integral holds at a full pedal or a cut one, and moves below."""
    # raw 0.3 * -1 + 0.3 * -0.5 = -0.45: a pedal of 0.45, the integral moves
    throttle, brake, integral, _ = pi(-1.0, -0.5, 2.0, 1.0, brakes=True)
    assert throttle == 0.0 and brake == pytest.approx(0.45)
    assert integral == pytest.approx(-0.51)
    # the driver who only drives (the paper's) lifts off and holds its integral at zero demand
    assert pi(-1.0, -0.5, 2.0, 1.0)[1:3] == (0.0, -0.5)
    # full pedal: clamped, no wind-up; the saturation scales it and holds the integral
    assert pi(-10.0, -5.0, 20.0, 1.0, brakes=True) == (0.0, 1.0, -5.0, 0.0)
    _, brake, integral, _ = pi(-1.0, -0.5, 2.0, 1.0, brakes=True, brake_scale=0.5)
    assert brake == pytest.approx(0.225) and integral == -0.5


def test_slip_saturation_steps():
    # below the peak: no cut, the integral stays at 1
    assert slip_saturation_scale(1.0, 0.8, 4.0, 10.0, 0.01) == (1.0, 1.0)
    # 10 % past it: integral 1 - 10 * 0.1 * 0.01, scale that - 4 * 0.1
    integral, scale = slip_saturation_scale(1.0, 1.1, 4.0, 10.0, 0.01)
    assert integral == pytest.approx(0.99) and scale == pytest.approx(0.59)
    # limits: neither goes below 0 nor above 1
    assert slip_saturation_scale(0.0, 3.0, 4.0, 10.0, 0.01) == (0.0, 0.0)
    assert slip_saturation_scale(0.0, 0.0, 4.0, 10.0, 0.01) == (pytest.approx(0.1), 1.0)


@pytest.mark.parametrize(("rate_per_s", "settled_slip_over_peak"), [(10.0, 1.0), (0.0, 1.1)])
def test_slip_saturation_settles_at_the_peak_slip(rate_per_s, settled_slip_over_peak):
    """On a wheel whose slip rises while the throttle is above 0.6 (a tyre at its peak: drive
    beyond the road's reaction spins it up), the PI saturation settles the slip at the peak;
    without the integral the proportional cut 1 - 4 (x - 1) = 0.6 leaves it 10 % past."""
    integral, slip_over_peak, dt_s = 1.0, 1.3, 0.0025
    for _ in range(4000):
        integral, scale = slip_saturation_scale(integral, slip_over_peak, 4.0, rate_per_s, dt_s)
        slip_over_peak += 2.0 * (scale - 0.6) * dt_s
    assert slip_over_peak == pytest.approx(settled_slip_over_peak, abs=1e-3)
    assert scale == pytest.approx(0.6, abs=1e-3)


def test_gear_choice():
    ratios = np.array([10.9, 8.4, 6.9])
    up, down = 8300.0 * RADPS_PER_RPM, 4000.0 * RADPS_PER_RPM
    assert select_gear(0, 80.0, ratios, up, down) == 1  # 10.9 * 80 rad/s = 8327 rpm
    assert select_gear(1, 80.0, ratios, up, down) == 1
    assert select_gear(2, 50.0, ratios, up, down) == 1  # 6.9 * 50 rad/s = 3294 rpm
    assert select_gear(2, 80.0, ratios, up, down) == 2
    assert starting_gear(50.0, ratios, 8300.0) == 0
    assert starting_gear(90.0, ratios, 8300.0) == 1
    with pytest.raises(ValueError, match="above what top gear reaches"):
        starting_gear(200.0, ratios, 8300.0)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"steer_limit_deg": 95.0}, r"driver.steer_limit_deg=95.0: must be between 0 and 90"),
    ({"feedforward_window_s": (0.4, 0.2)},
     r"driver.feedforward_window_s=\[0.4, 0.2\]: must be two preview times"),
    ({"feedforward_window_s": (0.1,)}, r"driver.feedforward_window_s=\[0.1\]: must be two"),
    ({"front_slip_limit_factor": -1.0}, r"driver.front_slip_limit_factor=-1.0: must be between"),
    ({"downshift_rpm": 9000.0}, r"driver.downshift_rpm=9000.0: must be below upshift_rpm"),
    ({"speed_kp_per_mps": -1.0}, r"driver.speed_kp_per_mps=-1.0: must be between 0 and 100"),
    ({"course_sideslip_model_share": 1.5},
     r"driver.course_sideslip_model_share=1.5: must be between 0 and 1"),
])
def test_driver_parameter_errors(kwargs, message):
    with pytest.raises(ParameterError, match=message):
        replace(inputs().driver, **kwargs)
