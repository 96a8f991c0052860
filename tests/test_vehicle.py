"""Vehicle physics with known answers: loads, coast-down, linear understeer, parameter checks."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from helpers import inputs
from scipy.integrate import solve_ivp

from lsd_core.differential import LEFT_FASTER, STUCK
from lsd_core.params import ParameterError
from lsd_core.units import GRAVITY_MPS2
from lsd_core.vehicle import (
    A_AY,
    A_FX,
    A_FY,
    A_FZ,
    A_MTOTAL,
    AXF,
    AYF,
    KAPPA_FL,
    N_AUX,
    N_STATE,
    PHI,
    PHID,
    PSI,
    STEER,
    TW_FL,
    VX,
    VY,
    W_FL,
    Commands,
    R,
    axle_lateral_transfer_n,
    case_torque_nm,
    derivatives,
    engine_torque_nm,
    steady_roll_angle_rad,
    steady_straight_state,
    steady_turn_state,
    wheel_loads_n,
)

TYRE = inputs().tyre
CAR = inputs().vehicle


def constants(car=CAR):
    return car.constants(TYRE.unloaded_radius_m, TYRE.vx_low_mps, 0.03)


@pytest.mark.parametrize(("ax", "ay", "phi", "phid"), [
    (0.0, 0.0, 0.0, 0.0), (3.0, 0.0, 0.0, 0.0), (-8.0, 12.0, 0.03, 0.2), (2.0, -15.0, -0.04, -1.0)])
def test_loads_sum_to_weight_plus_downforce(ax, ay, phi, phid):
    c = constants()
    state = np.zeros(N_STATE)
    state[VX], state[AXF], state[AYF], state[PHI], state[PHID] = 30.0, ax, ay, phi, phid
    loads = np.empty(4)
    wheel_loads_n(c, state, loads)
    downforce = 0.5 * CAR.air_density_kgpm3 * CAR.lift_area_m2 * 30.0**2
    assert loads.sum() == pytest.approx(CAR.mass_kg * GRAVITY_MPS2 + downforce, rel=1e-12)


def test_static_loads_by_hand():
    c = constants()
    state = np.zeros(N_STATE)
    loads = np.empty(4)
    wheel_loads_n(c, state, loads)
    # 1150 kg, 60 % front: 0.3 * 1150 * 9.80665 = 3383.3 N on each front wheel
    assert loads[:2] == pytest.approx([0.3 * 1150 * GRAVITY_MPS2] * 2)
    assert loads[2:] == pytest.approx([0.2 * 1150 * GRAVITY_MPS2] * 2)
    # accelerating moves m ax h / L to the rear; a left turn (ay > 0) loads the right wheels
    state[AXF] = 5.0
    wheel_loads_n(c, state, loads)
    moved = 1150 * 5.0 * 0.45 / 2.65
    assert loads[2] + loads[3] - 0.4 * 1150 * GRAVITY_MPS2 == pytest.approx(moved)
    state[AXF], state[AYF] = 0.0, 5.0
    wheel_loads_n(c, state, loads)
    assert loads[1] > loads[0] and loads[3] > loads[2]


def test_a_lifted_wheel_bounds_its_axles_roll_moment():
    """An axle transfers at most half its load; its suspension then carries only the moment
    that leaves, (F / 2) t - M_link, and nothing passes to the other axle without the body's
    roll (Milliken & Milliken, Ch. 18)."""
    assert axle_lateral_transfer_n(4000.0, 2400.0, 300.0, 1.5) == (1800.0, 2400.0, False)
    transfer, carried, lifted = axle_lateral_transfer_n(4000.0, -3600.0, -300.0, 1.5)
    assert lifted and transfer == -2000.0  # the right (inner) wheel is off the ground
    assert carried == pytest.approx(-2000.0 * 1.5 + 300.0)  # (F / 2) t less the link's part
    assert axle_lateral_transfer_n(4000.0, 10.0, 3500.0, 1.5) == (2000.0, 0.0, True)
    assert axle_lateral_transfer_n(-100.0, 500.0, 0.0, 1.5) == (0.0, 0.0, True)  # airborne
    c = constants()
    state = np.zeros(N_STATE)
    state[VX], state[AYF], state[PHI] = 30.0, 25.0, 0.08  # beyond any grip: a wheel lifts
    loads = np.empty(4)
    wheel_loads_n(c, state, loads)
    assert loads.min() == 0.0 and loads.min() == loads[2]  # the inner rear is off
    downforce = 0.5 * CAR.air_density_kgpm3 * CAR.lift_area_m2 * 30.0**2
    assert loads.sum() == pytest.approx(CAR.mass_kg * GRAVITY_MPS2 + downforce, rel=1e-12)


@pytest.mark.parametrize(("vx", "ax", "ay", "phi", "phid"), [
    (30.0, 3.0, 9.0, -0.02, 0.1), (20.0, -8.0, -12.0, 0.03, -0.3), (45.0, 0.0, 0.0, 0.0, 0.0)])
def test_wheel_loads_against_the_per_axle_transfer_formula(vx, ax, ay, phi, phid):
    """Each wheel load by hand from the vehicle parameters (Milliken & Milliken, *Race Car
    Vehicle Dynamics*, Ch. 18; Gillespie, *Fundamentals of Vehicle Dynamics*, Ch. 8):

    axle loads W b/L + f_D D and W a/L + (1 - f_D) D with downforce D = 0.5 rho ClA v^2;
    longitudinal transfer (m a_x + F_drag) h / L, F_drag = 0.5 rho CdA v^2, off the front;
    lateral transfer of each axle dFz_i = (K_i phi + C_i phi' + (m_s,i h_rc,i + m_u,i R) a_y)
    / t_i, with K_f = f K, C_f = f C, K_r = (1 - f) K, m_s,f = m_s b / L; a left turn (a_y > 0,
    phi > 0) loads the right wheels.
    """
    car, c = CAR, constants()
    m, g, wheelbase, h = car.mass_kg, GRAVITY_MPS2, car.wheelbase_m, car.cg_height_m
    b = car.weight_distribution_front * wheelbase  # CG to rear axle
    a = wheelbase - b
    radius = TYRE.unloaded_radius_m
    downforce = 0.5 * car.air_density_kgpm3 * car.lift_area_m2 * vx**2
    drag = 0.5 * car.air_density_kgpm3 * car.drag_area_m2 * vx**2
    transfer = (m * ax + drag) * h / wheelbase
    front = m * g * b / wheelbase + car.downforce_front_fraction * downforce - transfer
    rear = m * g * a / wheelbase + (1 - car.downforce_front_fraction) * downforce + transfer
    sprung = m - car.unsprung_mass_front_kg - car.unsprung_mass_rear_kg
    f = car.roll_stiffness_front_fraction
    d_front = (f * car.roll_stiffness_nmprad * phi + f * car.roll_damping_nmsprad * phid
               + (sprung * b / wheelbase * car.roll_centre_height_front_m
                  + car.unsprung_mass_front_kg * radius) * ay) / car.track_front_m
    d_rear = ((1 - f) * car.roll_stiffness_nmprad * phi + (1 - f) * car.roll_damping_nmsprad
              * phid + (sprung * a / wheelbase * car.roll_centre_height_rear_m
                        + car.unsprung_mass_rear_kg * radius) * ay) / car.track_rear_m
    expected = [front / 2 - d_front, front / 2 + d_front, rear / 2 - d_rear, rear / 2 + d_rear]
    state = np.zeros(N_STATE)
    state[VX], state[AXF], state[AYF], state[PHI], state[PHID] = vx, ax, ay, phi, phid
    loads = np.empty(4)
    wheel_loads_n(c, state, loads)
    np.testing.assert_allclose(loads, expected, rtol=1e-12)
    assert car.roll_stiffness_front_fraction != 0.5  # the split is visible in the loads


def test_steady_roll_angle_matches_roll_stiffness():
    """In steady cornering the roll angle is m_s h_s a_y / (K_phi - m_s g h_s)."""
    run = inputs("diff=open", "manoeuvre=skidpan", "manoeuvre.direction=1",
                 "manoeuvre.initial_speed_mps=12", "manoeuvre.hold_time_s=6",
                 "manoeuvre.time_limit_s=5.9").simulate()
    c = constants()
    ch = run.channels
    ay = ch["lateral_acceleration_mps2"][-1]
    expected = (c.sprung_mass_kg * c.sprung_height_above_axis_m * ay
                / (CAR.roll_stiffness_nmprad
                   - c.sprung_mass_kg * GRAVITY_MPS2 * c.sprung_height_above_axis_m))
    assert ch["roll_rad"][-1] == pytest.approx(expected, rel=0.01)
    assert ay > 0 and ch["roll_rad"][-1] > 0  # left turn rolls right side down


def test_coast_down_matches_drag_and_rolling_resistance():
    """Engine declutched (no coast torque, no inertia), throttle shut: the car slows by drag and
    rolling resistance, (m + 4 J / R^2) dv/dt = -(0.5 rho CdA v^2 + C_rr (m g + 0.5 rho ClA v^2)).
    """
    declutched = inputs("diff=open", "vehicle.engine_coast_torque_nm=[0,0,0,0,0,0]",
                        "vehicle.engine_inertia_kgm2=0", "driver.speed_kp_per_mps=0",
                        "driver.speed_ki_per_m=0", "manoeuvre.speed_mps=40",
                        "manoeuvre.entry_length_m=2000", "manoeuvre.time_limit_s=10")
    car = declutched.vehicle
    run = declutched.simulate()
    assert run.summary.error == "time limit reached manoeuvre.time_limit_s=10 s"
    ch = run.channels
    radius = TYRE.unloaded_radius_m
    m_eff = car.mass_kg + 4.0 * car.wheel_inertia_kgm2 / radius**2
    half_rho = 0.5 * car.air_density_kgpm3

    def decel(_t, v):
        return [-(half_rho * car.drag_area_m2 * v[0] ** 2 + car.rolling_resistance_coefficient
                  * (car.mass_kg * GRAVITY_MPS2 + half_rho * car.lift_area_m2 * v[0] ** 2))
                / m_eff]

    ref = solve_ivp(decel, (0.0, ch["time_s"][-1]), [40.0], t_eval=ch["time_s"], rtol=1e-10)
    assert np.max(np.abs(ch["throttle"])) == 0.0
    # the tyres' slip adds a tiny lag; 0.05 % of the speed lost is the tolerance, from 0.05 s
    # (eight relaxation times sigma / V = 0.23 m / 40 m/s: the slip lags the throttle step)
    lost = 40.0 - ref.y[0][-1]
    assert lost > 5.0
    after = ch["time_s"] >= 0.05
    np.testing.assert_allclose(ch["speed_mps"][after], ref.y[0][after], atol=5e-4 * lost)


def cornering_stiffness(fz):
    """Cornering stiffness (N/rad) of the tyre at load fz, by central difference at alpha = 0."""
    eps = 1e-5
    return -(TYRE.forces(fz, 0.0, eps).fy - TYRE.forces(fz, 0.0, -eps).fy) / (2 * eps)


@pytest.mark.parametrize("direction", [1, -1])
def test_low_g_steer_matches_linear_bicycle_model(direction):
    """On a 30 m circle at 2.1 m/s^2: delta = L / R + (m_f / C_f - m_r / C_r) a_y within 5 %."""
    speed, radius = 8.0, 30.0
    run = inputs("diff=open", "manoeuvre=skidpan", f"manoeuvre.direction={direction}",
                 f"manoeuvre.radius_m={radius}", f"manoeuvre.initial_speed_mps={speed}",
                 "manoeuvre.hold_time_s=12", "manoeuvre.time_limit_s=11.9").simulate()
    ch = run.channels
    c = constants()
    axle_front = CAR.mass_kg * c.cg_to_rear_m / CAR.wheelbase_m
    axle_rear = CAR.mass_kg - axle_front
    down = 0.5 * CAR.air_density_kgpm3 * CAR.lift_area_m2 * speed**2
    fz_front = 0.5 * (axle_front * GRAVITY_MPS2 + CAR.downforce_front_fraction * down)
    fz_rear = 0.5 * (axle_rear * GRAVITY_MPS2 + (1 - CAR.downforce_front_fraction) * down)
    c_front, c_rear = 2 * cornering_stiffness(fz_front), 2 * cornering_stiffness(fz_rear)
    ay = speed**2 / radius
    expected = CAR.wheelbase_m / radius + (axle_front / c_front - axle_rear / c_rear) * ay
    steer = direction * ch["road_wheel_angle_rad"][-1]
    assert expected > CAR.wheelbase_m / radius  # the car understeers
    assert steer == pytest.approx(expected, rel=0.05)
    assert abs(ch["path_error_m"][-1]) < 0.05


def test_engine_map():
    c = constants()
    speeds = c.engine_speed_radps
    assert engine_torque_nm(c, speeds[2], 1.0) == pytest.approx(265.0)
    assert engine_torque_nm(c, speeds[2], 0.0) == pytest.approx(-32.0)
    mid = 0.5 * (speeds[2] + speeds[3])
    assert engine_torque_nm(c, mid, 0.5) == pytest.approx(0.5 * 267.5 + 0.5 * -35.0)
    assert engine_torque_nm(c, speeds[-1] * 1.01, 1.0) == pytest.approx(-48.0)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"mass_kg": 0.0}, r"vehicle.mass_kg=0.0: must be between 0 and 5000 kg \(excluding 0"),
    ({"mass_kg": float("inf")}, r"vehicle.mass_kg=inf: must be between 0 and 5000 kg"),
    ({"mass_kg": 1.15e6}, r"vehicle.mass_kg=1150000.0: must be between 0 and 5000 kg"),
    ({"weight_distribution_front": 1.2}, r"vehicle.weight_distribution_front=1.2: must be "
                                         r"between 0 and 1"),
    ({"unsprung_mass_front_kg": 900.0, "unsprung_mass_rear_kg": 900.0},
     r"front \+ rear unsprung mass must be below"),
    ({"gear_ratios": (2.0, 2.5)}, r"vehicle.gear_ratios=\[2.0, 2.5\]: must be positive and "
                                  r"decreasing"),
    ({"engine_coast_torque_nm": (1.0,) * 6}, r"vehicle.engine_coast_torque_nm=.*<= 0 N m"),
    ({"engine_speed_rpm": (1000.0, 900.0)}, r"vehicle.engine_speed_rpm=\[1000.0, 900.0\]"),
    ({"driveline_efficiency": 0.0}, r"vehicle.driveline_efficiency=0.0: must be between"),
    ({"cg_height_m": "low"}, r"vehicle.cg_height_m='low': must be a real number"),
])
def test_vehicle_parameter_errors(kwargs, message):
    with pytest.raises(ParameterError, match=message):
        replace(CAR, **kwargs)


def test_sprung_geometry_is_consistent():
    c = constants()
    assert c.sprung_mass_kg == pytest.approx(1150.0 - 160.0)
    assert c.cg_to_front_m + c.cg_to_rear_m == pytest.approx(2.65)
    assert c.cg_to_front_m == pytest.approx(0.4 * 2.65)
    assert 0.0 < c.sprung_height_above_axis_m < CAR.cg_height_m
    assert math.isclose(c.roll_stiffness_front_nmprad + c.roll_stiffness_rear_nmprad, 250000.0)
    # the front axle carries the configured share of the roll stiffness and damping
    assert c.roll_stiffness_front_nmprad == pytest.approx(
        CAR.roll_stiffness_front_fraction * CAR.roll_stiffness_nmprad, rel=1e-12)
    assert c.roll_damping_rear_nmsprad == pytest.approx(
        (1 - CAR.roll_stiffness_front_fraction) * CAR.roll_damping_nmsprad, rel=1e-12)


def test_body_equations_by_hand_from_the_tyre_forces():
    """Newton-Euler for the body with the tyre forces the model reports (ISO 8855 axes): each
    front force pair rotated by the road wheel angle delta into body axes,
    Fx_b = Fx cos d - Fy sin d, Fy_b = Fx sin d + Fy cos d; then
    m (dvx/dt - vy r) = sum Fx_b - F_drag and I_z dr/dt = sum (x_i Fy_b,i - y_i Fx_b,i)
    (the DevBot file has no Mz), wheels at (a, +-t_f/2) and (-b, +-t_r/2)."""
    c = constants()
    state, _ = steady_straight_state(c, TYRE, 25.0, c.overall_ratios[3])
    state[VY], state[R], state[STEER], state[PSI] = -0.4, 0.3, 0.06, 0.2
    dstate, aux = np.empty(N_STATE), np.empty(N_AUX)
    derivatives(c, TYRE.coefficients, inputs("diff=open").diff.model(), state,
                Commands(0.06, 0.5, 0.0, c.overall_ratios[3], math.nan), STUCK, dstate, aux)
    car = CAR
    b = car.weight_distribution_front * car.wheelbase_m
    a = car.wheelbase_m - b
    positions = [(a, car.track_front_m / 2), (a, -car.track_front_m / 2),
                 (-b, car.track_rear_m / 2), (-b, -car.track_rear_m / 2)]
    fx_b = fy_b = moment = 0.0
    for i, (x, y) in enumerate(positions):
        delta = state[STEER] if i < 2 else 0.0
        fx, fy = aux[A_FX + i], aux[A_FY + i]
        fxb = fx * math.cos(delta) - fy * math.sin(delta)
        fyb = fx * math.sin(delta) + fy * math.cos(delta)
        fx_b, fy_b, moment = fx_b + fxb, fy_b + fyb, moment + x * fyb - y * fxb
    drag = 0.5 * car.air_density_kgpm3 * car.drag_area_m2 * 25.0**2
    assert aux[A_MTOTAL] == pytest.approx(moment, rel=1e-12)
    assert car.yaw_inertia_kgm2 * dstate[R] == pytest.approx(moment, rel=1e-12)
    assert car.mass_kg * (dstate[VX] - state[VY] * state[R]) == pytest.approx(fx_b - drag,
                                                                              rel=1e-12)
    # the lateral equation with the roll coupling: m a_y - m_s h_s phi'' = sum Fy_b
    ay = dstate[VY] + state[VX] * state[R]
    ms_hs = c.sprung_mass_kg * c.sprung_height_above_axis_m
    assert car.mass_kg * ay - ms_hs * dstate[PHID] == pytest.approx(fy_b, rel=1e-9)
    assert abs(moment) > 100.0 and abs(fy_b) > 100.0 and np.all(aux[A_FZ:A_FZ + 4] > 0)


def test_case_torque_carries_the_driveline_losses():
    """Drive: T_case = i T_engine eta; coast (engine braking): the wheels drive the engine
    through the same losses, T_case = i T_engine / eta."""
    c = constants()
    eta = CAR.driveline_efficiency
    assert case_torque_nm(c, 10.0, 200.0) == pytest.approx(10.0 * 200.0 * eta, rel=1e-12)
    assert case_torque_nm(c, 10.0, -40.0) == pytest.approx(10.0 * -40.0 / eta, rel=1e-12)
    assert eta < 1.0


@pytest.mark.parametrize("kind", ["locked", "open"])
def test_steady_turn_start_is_an_equilibrium_of_the_model(kind):
    """The skid pan's start on its circle: yaw rate v / R, the steady roll angle of the roll
    equation, phi = m_s h_s a_y / (K_phi - m_s h_s g) (Gillespie Ch. 8), and lateral velocity,
    steer, wheel speeds, tyre slips and throttle such that the lateral, yaw, longitudinal,
    wheel and slip equations balance: every derivative but the position and heading ones is
    zero. A locked pair turns as one; an open one slips, the outer (left) wheel faster, with
    equal torque and so equal drive force on both front tyres."""
    c = constants()
    diff = inputs(f"diff={kind}").diff.model()
    state, straight_throttle = steady_straight_state(c, TYRE, 12.0, c.overall_ratios[1])
    throttle = steady_turn_state(c, TYRE.coefficients, diff, state, 30.0, -1,
                                 c.overall_ratios[1])
    speed = math.hypot(state[VX], state[VY])
    assert speed == pytest.approx(12.0, rel=1e-12)
    assert state[R] == pytest.approx(-12.0 / 30.0)
    assert state[AYF] == pytest.approx(state[VX] * state[R], rel=1e-12)
    ms_hs = c.sprung_mass_kg * c.sprung_height_above_axis_m
    roll_moment = (ms_hs * GRAVITY_MPS2 - CAR.roll_stiffness_nmprad) * state[PHI] \
        + ms_hs * state[AYF]
    assert roll_moment == pytest.approx(0.0, abs=1e-9 * CAR.roll_stiffness_nmprad)
    assert state[PHI] < 0.0  # a right-hand turn rolls the body left side down
    dstate, aux = np.empty(N_STATE), np.empty(N_AUX)
    mode = STUCK if kind == "locked" else LEFT_FASTER
    derivatives(c, TYRE.coefficients, diff, state,
                Commands(state[STEER], throttle, 0.0, c.overall_ratios[1], math.nan), mode,
                dstate, aux)
    if kind == "locked":
        assert state[W_FL] == state[W_FL + 1]  # the driven pair starts together
    else:
        assert state[W_FL] > state[W_FL + 1]
        # equal torque on both wheels: Fx + C_rr Fz (tanh(omega) = 1 here) is the same
        push = aux[A_FX:A_FX + 2] + CAR.rolling_resistance_coefficient * aux[A_FZ:A_FZ + 2]
        assert push[0] == pytest.approx(push[1], rel=1e-6) and push[0] > 0.0
    assert np.abs(dstate[[VX, VY]]).max() < 1e-6 and abs(dstate[R]) < 1e-6
    assert np.abs(dstate[W_FL:W_FL + 4]).max() < 1e-4 and abs(dstate[PHID]) < 1e-6
    assert np.abs(dstate[KAPPA_FL:KAPPA_FL + 4]).max() < 1e-9
    assert abs(aux[A_AY] - state[AYF]) < 1e-6  # the tyres give the steady a_y
    assert straight_throttle < throttle < 1.0  # cornering drag costs throttle
    # the velocity is tangent to the circle at the start (heading = -sideslip)
    assert state[PSI] == pytest.approx(-math.atan2(state[VY], state[VX]), rel=1e-12)


@pytest.mark.parametrize("speed", [15.0, 40.0])
def test_steady_straight_running_balances_drag_and_rolling_resistance(speed):
    """On a straight at constant speed the driven tyres push exactly the drag
    0.5 rho CdA v^2 plus the rear tyres' rolling resistance C_rr Fz (Gillespie Ch. 4), the rear
    tyres pull back by their own C_rr Fz, and nothing accelerates."""
    c = constants()
    state, throttle = steady_straight_state(c, TYRE, speed, c.overall_ratios[3])
    dstate, aux = np.empty(N_STATE), np.empty(N_AUX)
    derivatives(c, TYRE.coefficients, inputs("diff=open").diff.model(), state,
                Commands(0.0, throttle, 0.0, c.overall_ratios[3], math.nan), STUCK, dstate, aux)
    drag = 0.5 * CAR.air_density_kgpm3 * CAR.drag_area_m2 * speed**2
    rear_rr = CAR.rolling_resistance_coefficient * aux[A_FZ + 2:A_FZ + 4]
    np.testing.assert_allclose(aux[A_FX + 2:A_FX + 4], -rear_rr, rtol=1e-6)
    assert aux[A_FX] + aux[A_FX + 1] == pytest.approx(drag + rear_rr.sum(), rel=1e-6)
    assert abs(dstate[VX]) < 1e-6 and np.abs(dstate[W_FL:W_FL + 4]).max() < 1e-3
    assert 0.0 < throttle < 1.0 and drag > 0.0 and rear_rr.sum() > 0.0


def test_tyre_work_rates_are_the_friction_power_of_each_contact():
    """The tyre-wear proxy's rates (lsd_core.tyre.friction_power_w): zero for a free-rolling
    wheel (no slip velocity), |Fx| V for a wheel locked and sliding straight at V (Vsx = V,
    Vsy = 0), and |Fx Vsx| + |Fy Vsy| with the wheel-centre velocities in a turn."""
    c = constants()
    speed = 20.0
    state = np.zeros(N_STATE)
    state[VX] = speed
    for i in range(4):  # free rolling: omega R = Vcx, kappa' = 0
        state[W_FL + i] = speed / c.wheel_radius_m
    state[W_FL + 2] = 0.0  # the rear left locked, its lagging slip at -1: sliding
    state[KAPPA_FL + 2] = -1.0
    dstate, aux = np.empty(N_STATE), np.empty(N_AUX)
    derivatives(c, TYRE.coefficients, inputs("diff=open").diff.model(), state,
                Commands(0.0, 0.0, 0.0, c.overall_ratios[2], math.nan), STUCK, dstate, aux)
    assert dstate[TW_FL] == dstate[TW_FL + 1] == dstate[TW_FL + 3] == 0.0
    assert aux[A_FX + 2] < -0.5 * aux[A_FZ + 2]  # a sliding tyre's friction force
    assert dstate[TW_FL + 2] == pytest.approx(abs(aux[A_FX + 2]) * speed, rel=1e-12)
    # held for T at constant speed, the work is mu Fz V T: the rate is constant
    assert dstate[TW_FL + 2] * 2.0 == pytest.approx(abs(aux[A_FX + 2]) * speed * 2.0)


def test_tyre_work_of_a_run_accumulates_and_sums():
    run = inputs("diff=open", "manoeuvre.speed_mps=27.5").simulate()
    s = run.summary
    wheels = [s.tyre_work_fl_j, s.tyre_work_fr_j, s.tyre_work_rl_j, s.tyre_work_rr_j]
    assert s.tyre_work_total_j == pytest.approx(sum(wheels), rel=1e-12)
    for i, wheel in enumerate(("fl", "fr", "rl", "rr")):
        channel = run.channels[f"tyre_work_{wheel}_j"]
        assert channel[0] == 0.0 and np.all(np.diff(channel) >= 0.0)
        assert channel[-1] <= wheels[i] <= channel[-1] * 1.05
    # the steered, driven front axle does most of it, the loaded outer front (FL in this
    # right-hand bend) most of all
    assert s.tyre_work_fl_j == max(wheels) and sum(wheels[:2]) > 2.0 * sum(wheels[2:])


def test_the_steady_roll_angle_balances_the_suspension_once_the_inner_rear_lifts():
    """Below the rear's lift the steady roll angle is the linear one, m_s h_s a_y / (K_phi -
    m_s h_s g); beyond it the rear carries only what its load allows, so the body rolls
    further until the front's spring takes the rest: the suspension's moment balances
    m_s h_s (a_y + g phi) (body_derivatives at rest) and the axles' transfer moment still
    equals the body's roll moment plus the links'."""
    c = constants()
    ms_hs = c.sprung_mass_kg * c.sprung_height_above_axis_m
    stiffness = c.roll_stiffness_front_nmprad + c.roll_stiffness_rear_nmprad
    loads = np.empty(4)
    for ay, lifts in ((3.0, False), (14.0, True)):
        state = np.zeros(N_STATE)
        state[VX], state[AYF] = 25.0, ay
        linear = ms_hs * ay / (stiffness - ms_hs * GRAVITY_MPS2)
        phi = steady_roll_angle_rad(c, state, linear)
        state[PHI] = phi
        moment, lifted = wheel_loads_n(c, state, loads)
        assert (lifted == 1) == lifts and (phi > linear * 1.001) == lifts
        assert moment == pytest.approx(ms_hs * (ay + GRAVITY_MPS2 * phi), rel=1e-9)
        if lifts:
            assert loads[2] == 0.0  # the inner (left, a_y > 0 turns left) rear is in the air


def test_the_steady_roll_angle_is_found_on_three_wheels_short_of_the_fronts_lift():
    """At 16 m/s^2 the body rolled to twice its linear angle would stand on two wheels, yet it
    balances before that, on three: the inner rear in the air, the inner front still carrying
    load (the search widens past the balance; it must not take the car for one on two wheels)."""
    c = constants()
    ms_hs = c.sprung_mass_kg * c.sprung_height_above_axis_m
    state = np.zeros(N_STATE)
    state[VX], state[AYF] = 25.0, 16.0
    linear = ms_hs * 16.0 / (c.roll_stiffness_front_nmprad + c.roll_stiffness_rear_nmprad
                             - ms_hs * GRAVITY_MPS2)
    loads = np.empty(4)
    state[PHI] = 2.0 * linear
    assert wheel_loads_n(c, state, loads)[1] == 2  # both inner wheels up at twice the angle
    phi = steady_roll_angle_rad(c, state, linear)
    state[PHI] = phi
    moment, lifted = wheel_loads_n(c, state, loads)
    assert lifted == 1 and loads[2] == 0.0 and loads[0] > 0.0 and linear < phi < 2.0 * linear
    assert moment == pytest.approx(ms_hs * (16.0 + GRAVITY_MPS2 * phi), rel=1e-9)


def test_a_car_on_two_wheels_is_a_failed_run():
    """Both axles' inner wheels off the ground: the run ends as a failed row with that reason
    (a car with its CG raised to 1.2 m rolls over on the skid pan before it slides)."""
    run = inputs("manoeuvre=skidpan", "vehicle.cg_height_m=1.2").simulate()
    assert run.summary.status == "failed"
    assert run.summary.error == "on two wheels (both axles' inner wheels off the ground)"
    fz = np.column_stack([run.channels[f"fz_{w}_n"] for w in ("fl", "fr", "rl", "rr")])
    assert fz[-1].min() == 0.0
