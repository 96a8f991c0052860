"""The quasi-steady speed profile (lsd_core/speed_profile.py): the envelope's limits against
their definitions, the brake balance, the profile on an analytic circle and a straight into a
hairpin, and a lap that never asks more than the envelope."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import ROOT

from lsd_core import speed_profile as sp
from lsd_core.track import read_circuit
from lsd_core.vehicle import engine_torque_nm
from pipeline.build import compose_inputs

TUM = ROOT / "conf" / "track" / "tum"


@pytest.fixture(scope="module")
def car_and_tyre():
    run = compose_inputs()
    car = run.vehicle.constants(run.tyre.unloaded_radius_m, run.tyre.vx_low_mps, 0.05)
    return car, run.tyre


def flat(lateral, drive, brake, top=60.0):
    """An envelope of the same limits at every speed."""
    speeds = np.array([1.0, top])
    return sp.Envelope(speeds, np.full(2, lateral), np.full(2, drive),
                       np.full((2, len(sp.LATERAL_FRACTIONS)), brake))


def test_the_lateral_limit_is_where_an_axles_tyres_run_out(car_and_tyre):
    """Just below the limit the car turns steadily, just above it cannot. On a dry road and on
    one of half the grip the tyres set it: an axle carries exactly its share of m a_y there. On
    the dry road the car is then on three wheels, the inner rear in the air and the inner front
    still carrying load: the wheels' own limit (two wheels) lies beyond the tyres'."""
    car, tyre = car_and_tyre
    wet = car._replace(road_friction_scale=(0.5, 0.5, 0.5, 0.5))
    front_share = car.cg_to_rear_m / car.wheelbase_m
    for speed in (15.0, 45.0):
        for road in (car, wet):
            limit = sp.lateral_limit_mps2(road, tyre, speed)
            assert sp.turn_holds(road, tyre, speed, limit)
            assert not sp.turn_holds(road, tyre, speed, limit + 1e-6)
            loads = sp.steady_wheel_loads_n(road, speed, 0.0, limit)
            _, side = sp.peak_forces_n(tyre, road, loads)
            spare = min(side[0] + side[1] - road.mass_kg * limit * front_share,
                        side[2] + side[3] - road.mass_kg * limit * (1.0 - front_share))
            assert 0.0 <= spare < 1e-6 * road.mass_kg * limit
        limit = sp.lateral_limit_mps2(car, tyre, speed)
        assert 12.0 < limit < 18.0  # a racing slick's 1.2-1.8 g
        loads = sp.steady_wheel_loads_n(car, speed, 0.0, limit)
        assert loads[2] == 0.0 and loads[0] > 0.0  # left turn: RL in the air, FL on the road


def test_drive_is_the_engines_or_the_front_tyres_grip(car_and_tyre):
    """At 50 m/s the engine limits: in the gear of most force, (F_engine - drag - rolling)
    over the mass with the wheels' and the engine's inertia, m + (4 J_w + J_e i^2) / R^2; on
    a road of 0.3 of the grip at 20 m/s the front tyres do, at the loads the acceleration
    gives, and they accelerate the car's mass alone."""
    car, tyre = car_and_tyre
    speed, radius = 50.0, car.wheel_radius_m
    forces = {}
    for ratio in car.overall_ratios:
        engine = ratio * speed / radius
        if engine <= car.engine_speed_radps[-1]:
            forces[ratio] = (engine_torque_nm(car, engine, 1.0) * ratio
                             * car.driveline_efficiency / radius)
    ratio = max(forces, key=forces.get)
    mass = car.mass_kg + (4.0 * car.wheel_inertia_kgm2 + car.engine_inertia_kgm2 * ratio**2
                          ) / radius**2
    assert sp.drive_limit_mps2(car, tyre, speed) == pytest.approx(
        (forces[ratio] - sp.resistance_n(car, speed)) / mass, rel=1e-9)
    icy = car._replace(road_friction_scale=(0.3, 0.3, 0.3, 0.3))
    ax = sp.drive_limit_mps2(icy, tyre, 20.0)
    grip, _ = sp.peak_forces_n(tyre, icy, sp.steady_wheel_loads_n(icy, 20.0, ax, 0.0))
    assert ax < sp.engine_acceleration_mps2(icy, 20.0)
    assert icy.mass_kg * ax + sp.resistance_n(icy, 20.0) == pytest.approx(grip[0] + grip[1],
                                                                          rel=1e-9)


def test_braking_in_a_turn_is_set_by_the_inner_front(car_and_tyre):
    """Braking in a steady left turn at 40 m/s, each tyre keeping for braking what its
    friction ellipse leaves beside its share of its axle's side force: at 0.6 of the lateral
    limit the inner rear is in the air and gives nothing of its brake force, the inner
    front, the lighter front wheel, is exactly at its peak with its half of the front brake
    force, and the limit is less than straight."""
    car, tyre = car_and_tyre
    speed = 40.0
    lateral = 0.6 * sp.lateral_limit_mps2(car, tyre, speed)
    decel = sp.brake_limit_mps2(car, tyre, speed, lateral)
    assert 0.3 * sp.brake_limit_mps2(car, tyre, speed) < decel < sp.brake_limit_mps2(
        car, tyre, speed)
    loads = sp.steady_wheel_loads_n(car, speed, -decel, lateral)
    assert loads[2] == 0.0 and loads[0] < loads[1]  # FL inner, RL in the air
    grip, side = sp.peak_forces_n(tyre, car, loads)
    front_side = car.mass_kg * lateral * car.cg_to_rear_m / car.wheelbase_m
    used = front_side / (side[0] + side[1])
    share = sp.front_brake_share(car)
    # the brake force the pedal asks for, less the inner rear's half of the rear's share
    brake_n = (car.mass_kg * decel - sp.resistance_n(car, speed)) / (share + 0.5 * (1 - share))
    assert 0.5 * share * brake_n == pytest.approx(grip[0] * math.sqrt(1.0 - used**2), rel=1e-6)
    assert not sp.brakes_hold(car, tyre.coefficients, speed, lateral, decel + 1e-3,
                              sp.resistance_n(car, speed), share)


def test_the_brake_balance_decides_which_axle_limits(car_and_tyre):
    """Too much front brake and the front tyres reach their peak first, too little and the
    rear do; at the balance that matches the loads under braking both do at once, and that
    deceleration is the four tyres' grip: the most any balance gives."""
    car, tyre = car_and_tyre
    speed = 30.0
    shares = np.linspace(0.3, 0.9, 61)
    total = car.brake_torque_front_nm + car.brake_torque_rear_nm
    decel = np.array([sp.brake_limit_mps2(car._replace(
        brake_torque_front_nm=b * total, brake_torque_rear_nm=(1.0 - b) * total), tyre, speed)
        for b in shares])
    best = int(np.argmax(decel))
    assert 0 < best < len(shares) - 1  # rises, then falls
    assert np.all(np.diff(decel[:best + 1]) > 0) and np.all(np.diff(decel[best:]) < 0)
    grip, _ = sp.peak_forces_n(tyre, car, sp.steady_wheel_loads_n(car, speed, -decel[best],
                                                                  0.0))
    resistance = sp.resistance_n(car, speed)
    assert decel[best] * car.mass_kg <= grip.sum() + resistance + 1e-6
    assert decel[best] * car.mass_kg > 0.99 * (grip.sum() + resistance)  # the grid's 0.01


def test_a_circle_is_driven_at_its_cornering_speed_all_round():
    limits = flat(14.0, 5.0, 10.0)
    radius, n = 50.0, 200
    curvature = np.full(n, -1.0 / radius)
    step = np.full(n, 2.0 * math.pi * radius / n)
    speed = sp.speed_profile(limits, curvature, step)
    np.testing.assert_allclose(speed, math.sqrt(14.0 * radius), rtol=1e-12)
    assert sp.lap_time_s(speed, step) == pytest.approx(2.0 * math.pi * radius / speed[0])


def test_a_straight_into_a_hairpin_brakes_where_physics_says():
    """A 1 km straight and a 20 m hairpin on a flat envelope: full speed, then v^2 falling
    at 2 a_brake per metre, reaching the hairpin's speed exactly at its entry; after it, v^2
    rising at 2 a_drive per metre."""
    lateral, drive, brake, top = 12.0, 4.0, 11.0, 60.0
    limits = flat(lateral, drive, brake, top)
    step = 1.0
    straight, bend = np.zeros(1000), np.full(63, 1.0 / 20.0)  # 63 m: half a turn of 20 m
    curvature = np.concatenate((straight, bend))
    speed = sp.speed_profile(limits, curvature, np.full(len(curvature), step))
    corner = math.sqrt(lateral * 20.0)
    assert speed[1000:] == pytest.approx(np.full(63, corner))
    braking = np.arange(1000)[speed[:1000] < top - 1e-9]
    entry = braking[braking > 500]
    s = 1000.0 - entry
    np.testing.assert_allclose(speed[entry] ** 2, corner**2 + 2.0 * brake * s, rtol=1e-12)
    assert len(entry) == math.floor((top**2 - corner**2) / (2.0 * brake))
    exit_ = braking[braking < 500]  # the line closes: the straight follows the hairpin
    np.testing.assert_allclose(speed[exit_] ** 2, corner**2 + 2.0 * drive * exit_, rtol=1e-12)


@pytest.mark.parametrize("name", ["BrandsHatch", "Oschersleben"])
def test_the_lap_never_asks_more_than_the_envelope(car_and_tyre, name):
    """Each step's acceleration or braking within the limit at its cornering (the step's
    curvature at the speed of the end each pass knows), each point's lateral acceleration
    within the lateral limit at its speed."""
    car, tyre = car_and_tyre
    limits = sp.envelope(car, tyre, 70.0, step_mps=2.0)
    circuit = read_circuit(TUM / f"{name}_track.csv", TUM / f"{name}_raceline.csv")
    kappa, step = circuit.curvature_1pm, circuit.length_m
    speed = sp.speed_profile(limits, kappa, step)
    after = np.roll(speed, -1)
    along = (after**2 - speed**2) / (2.0 * step)
    ay = speed**2 * kappa
    assert np.all(np.abs(ay) <= limits.lateral_at(speed) * (1 + 1e-9))
    speeding = along > 0
    assert np.all(along[speeding] <= limits.drive_at(speed, ay)[speeding] * (1 + 1e-9) + 1e-12)
    ay_after = after**2 * kappa  # the step's own curvature at the speed it brakes from
    braking = ~speeding
    assert np.all(-along[braking] <= limits.brake_at(after, ay_after)[braking] * (1 + 1e-9)
                  + 1e-12)
    # and it is the fastest such profile: somewhere each limit is reached
    assert np.isclose(np.abs(ay), limits.lateral_at(speed), rtol=1e-6).any()
    assert np.isclose(-along[braking], limits.brake_at(after, ay_after)[braking]).any()
