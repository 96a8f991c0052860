"""Brakes: the torque at each wheel, a stop against the friction-limited distance, the brake
balance deciding which axle locks first, threshold braking, bad inputs."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import car_constants, inputs

from lsd_core.differential import STUCK
from lsd_core.manoeuvres.braking import mean_fully_developed_deceleration_mps2
from lsd_core.params import ParameterError
from lsd_core.speed_profile import brake_limit_mps2
from lsd_core.vehicle import (
    BRAKE_STICK_BAND_RADPS,
    BRAKE_WORK,
    N_AUX,
    N_STATE,
    W_FL,
    W_RL,
    W_RR,
    Commands,
    brake_torque_nm,
    derivatives,
    driveline_derivatives,
    front_brake_share,
    steady_straight_state,
    tyre_forces,
)

BRAKING = ("manoeuvre=braking",)


def stop(*overrides: str):
    return inputs(*BRAKING, *overrides).simulate()


@pytest.fixture(scope="module")
def threshold_stop():
    return stop()


def test_the_brake_torque_splits_by_the_balance_and_opposes_the_spin():
    run = inputs(*BRAKING)
    car, total = car_constants(run), run.vehicle.brake_torque_max_nm
    front, rear = brake_torque_nm(car, 0, 1.0, 80.0), brake_torque_nm(car, 2, 1.0, 80.0)
    assert 2.0 * (front + rear) == pytest.approx(total, rel=1e-12)
    assert 2.0 * front / total == pytest.approx(run.vehicle.brake_front_share, rel=1e-12)
    assert front_brake_share(car) == pytest.approx(run.vehicle.brake_front_share, rel=1e-12)
    assert brake_torque_nm(car, 1, 0.4, 80.0) == pytest.approx(0.4 * front, rel=1e-12)
    assert brake_torque_nm(car, 3, 1.0, -80.0) == -rear  # a wheel spinning backwards
    # within the stick band the torque falls linearly to nothing at standstill
    assert brake_torque_nm(car, 0, 1.0, 0.5 * BRAKE_STICK_BAND_RADPS) == pytest.approx(
        0.5 * front, rel=1e-12)
    assert brake_torque_nm(car, 0, 1.0, 0.0) == 0.0
    no_brakes = car._replace(brake_torque_front_nm=0.0, brake_torque_rear_nm=0.0)
    with pytest.raises(ValueError, match="no brakes"):
        front_brake_share(no_brakes)


def test_the_brakes_act_on_each_wheel_and_their_power_is_counted():
    """Against the same state without a pedal, each rear wheel's spin-down changes by its
    brake torque over its inertia, the tyres' and body's forces not at all, and the brake
    work rises at the sum of torque times wheel speed."""
    run = inputs(*BRAKING)
    car = car_constants(run)
    state, _ = steady_straight_state(car, run.tyre, 25.0, car.overall_ratios[2])
    outputs = {}
    for pedal in (0.0, 0.3):
        dstate, aux = np.empty(N_STATE), np.empty(N_AUX)
        derivatives(car, run.tyre.coefficients, run.diff.model(), state,
                    Commands(0.0, 0.0, pedal, car.overall_ratios[2], math.nan), STUCK,
                    dstate, aux)
        outputs[pedal] = dstate
    free, braked = outputs[0.0], outputs[0.3]
    torques = [brake_torque_nm(car, i, 0.3, state[W_FL + i]) for i in range(4)]
    for wheel in (W_RL, W_RR):
        assert free[wheel] - braked[wheel] == pytest.approx(
            torques[wheel - W_FL] / car.wheel_inertia_kgm2, rel=1e-9)
    assert free[BRAKE_WORK] == 0.0
    assert braked[BRAKE_WORK] == pytest.approx(
        sum(t * state[W_FL + i] for i, t in enumerate(torques)), rel=1e-12)
    np.testing.assert_array_equal(free[:W_FL], braked[:W_FL])  # the body: same tyre forces


def test_the_driveline_part_again_on_the_same_tyres_leaves_no_brake_behind():
    """A step evaluates the tyres once and the command-dependent rest of the derivative after
    the driver's sample (twice for a controlled clutch: its controller reads the held
    commands' input torque, then the new commands act): released after a braked call, the
    second call is the derivative without a pedal, to the bit."""
    run = inputs(*BRAKING)
    car, tyre, diff = car_constants(run), run.tyre.coefficients, run.diff.model()
    state, _ = steady_straight_state(car, run.tyre, 25.0, car.overall_ratios[2])
    released = Commands(0.0, 0.0, 0.0, car.overall_ratios[2], math.nan)
    fresh, fresh_aux = np.empty(N_STATE), np.empty(N_AUX)
    derivatives(car, tyre, diff, state, released, STUCK, fresh, fresh_aux)
    again, aux = np.empty(N_STATE), np.empty(N_AUX)
    forces = tyre_forces(car, tyre, state, aux, again)
    driveline_derivatives(car, diff, state, released._replace(brake=0.5), STUCK, forces,
                          again, aux)
    driveline_derivatives(car, diff, state, released, STUCK, forces, again, aux)
    np.testing.assert_array_equal(again, fresh)
    np.testing.assert_array_equal(aux, fresh_aux)


def test_a_stop_takes_the_friction_limited_distance(threshold_stop):
    """The threshold braker's distance from 0.8 of its speed to the end speed against the
    distance the car's friction allows, the integral of v dv / d(v) with d the quasi-steady
    braking limit of the same car and tyre (load transfer, downforce, drag, the brake
    balance's first axle at its peak); and the mean fully developed deceleration against
    that limit's mean over the same speeds."""
    run = threshold_stop
    summary = run.summary
    assert summary.status == "ok" and summary.end_reason.startswith("slowed below")
    car = car_constants(inputs(*BRAKING))
    tyre = inputs(*BRAKING).tyre
    speed, distance = run.channels["speed_mps"], run.channels["distance_m"]
    first = np.flatnonzero(run.channels["brake_pedal"] > 0.0)[0]
    v0, v_end = speed[first], speed[-1]
    grid = np.linspace(v_end, 0.8 * v0, 200)
    limit = np.array([brake_limit_mps2(car, tyre, v) for v in grid])
    allowed = np.trapezoid(grid / limit, grid)
    fully_developed = first + np.flatnonzero(speed[first:] <= 0.8 * v0)[0]
    travelled = distance[-1] - distance[fully_developed]
    assert travelled == pytest.approx(allowed, rel=0.05)
    assert summary.braking_distance_m > travelled  # and the pedal's build-up before it
    assert summary.mean_fully_developed_deceleration_mps2 == pytest.approx(
        np.mean(limit[grid >= 0.1 * v0]), rel=0.05)


def test_the_threshold_braker_locks_no_wheel(threshold_stop):
    """With the brake slip saturation every tyre stays near or below its peak braking slip
    (a locked wheel has a slip ratio of -1)."""
    channels = threshold_stop.channels
    slips = np.array([channels[f"slip_ratio_{w}"] for w in ("fl", "fr", "rl", "rr")])
    assert slips.min() > -0.3
    assert threshold_stop.channels["brake_pedal"].max() > 0.5


@pytest.mark.parametrize(("share", "first_axle"), [(0.9, "front"), (0.4, "rear")])
def test_the_brake_balance_decides_which_axle_locks_first(share, first_axle):
    """Without the brake slip saturation a full pedal locks the wheels (no ABS): with most
    of the torque at the front the front wheels lock first, with too little the rear."""
    run = stop("driver.brake_slip_saturation=false", f"vehicle.brake_front_share={share}")
    slips = {w: run.channels[f"slip_ratio_{w}"] for w in ("fl", "fr", "rl", "rr")}
    first_lock = {w: np.flatnonzero(s < -0.5)[0] if (s < -0.5).any() else math.inf
                  for w, s in slips.items()}
    front, rear = min(first_lock["fl"], first_lock["fr"]), min(first_lock["rl"],
                                                               first_lock["rr"])
    assert min(front, rear) < math.inf
    assert (front < rear) == (first_axle == "front")


def test_mean_fully_developed_deceleration_of_a_constant_deceleration():
    """A trace at constant deceleration d gives d, whatever its sampling."""
    decel, v0 = 9.0, 30.0
    t = np.linspace(0.0, v0 / decel, 97)
    speed, distance = v0 - decel * t, v0 * t - 0.5 * decel * t**2
    assert mean_fully_developed_deceleration_mps2(speed, distance, v0) == pytest.approx(
        decel, rel=1e-12)
    assert math.isnan(mean_fully_developed_deceleration_mps2(speed[:50], distance[:50], v0))


@pytest.mark.parametrize(("override", "key"), [
    ("manoeuvre.end_speed_mps=5.0", "manoeuvre.end_speed_mps=5.0: must be at most 0.1"),
    ("vehicle.brake_front_share=1.2", "vehicle.brake_front_share=1.2: must be between 0 and 1"),
    ("vehicle.brake_torque_max_nm=0.0", "vehicle.brake_torque_max_nm=0.0: must be > 0 for "
                                        "manoeuvre kind 'braking'"),
])
def test_bad_brake_inputs_are_one_line_naming_the_key(override, key):
    with pytest.raises(ParameterError) as err:
        stop(override)
    assert str(err.value).startswith(key) and "\n" not in str(err.value)
