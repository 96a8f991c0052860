"""Differential models: Eqs. 1-6 against hand arithmetic, region boundaries, tables, lock-up."""

from __future__ import annotations

import math
from dataclasses import asdict, replace

import numpy as np
import pytest
from helpers import inputs
from scipy.integrate import quad

from lsd_core.differential import (
    LEFT_FASTER,
    RIGHT_FASTER,
    STUCK,
    bias_torque_nm,
    differential_input_torque_nm,
    next_lock_mode,
    wheel_accelerations_radps2,
)
from lsd_core.differentials import (
    LockedDifferential,
    OpenDifferential,
    PlateDifferential,
    PlateParams,
    VcpDifferential,
)
from lsd_core.differentials.plate import clutch_mean_radius_m, plate_friction_coefficient
from lsd_core.differentials.viscous import (
    cross_viscosity_m2ps,
    shear_thinning_vc_locking_torque_nm,
    viscous_coupling_locking_torque_nm,
)
from lsd_core.params import ParameterError
from pipeline.build import differential_from_config

RPM = 2.0 * math.pi / 60.0  # rad/s per rpm

# Plate parameters of the hand calculations (the PlateParams defaults, written out):
# theta_drive 45 deg, theta_coast 60 deg, mu_r 0.1, R_r 0.045 m, Z_f 6, R_o 0.05 m,
# R_i 0.035 m, F_p 1000 N, A_p 0.05, C_mu1 0.03, C_mu2 0.05 /rpm, C_mu3 0.09.
# The viscous coupling of conf/diff/vc.yaml.
VC = inputs("diff=vc").diff.viscous
PLATE = PlateParams(ramp_angle_drive_deg=45.0, ramp_angle_coast_deg=60.0, ramp_friction=0.1,
                    ramp_radius_m=0.045, friction_faces=6, plate_outer_radius_m=0.05,
                    plate_inner_radius_m=0.035, preload_n=1000.0, housing_friction=0.05,
                    c_mu1=0.03, c_mu2_per_rpm=0.05, c_mu3=0.09)
# R_m = (2/3) (0.05^3 - 0.035^3) / (0.05^2 - 0.035^2) = (2/3) 8.2125e-5 / 1.275e-3
R_M = (2.0 / 3.0) * 8.2125e-5 / 1.275e-3  # = 0.0429412 m
# drive ramp factor: (cos45 - 0.1 sin45) / (0.045 (sin45 + 0.1 cos45)) = (0.9 / 1.1) / 0.045
K_DRIVE = (0.9 / 1.1) / 0.045  # = 18.1818 1/m
# coast ramp factor: (0.5 - 0.1 * 0.8660254) / (0.045 * (0.8660254 + 0.1 * 0.5))
SIN60 = math.sqrt(3.0) / 2.0
K_COAST = (0.5 - 0.1 * SIN60) / (0.045 * (SIN60 + 0.1 * 0.5))  # = 10.0288 1/m


def test_mean_radius_is_uniform_pressure_radius():
    assert clutch_mean_radius_m(0.05, 0.035) == pytest.approx(R_M, rel=1e-12)
    assert pytest.approx(0.0429412, abs=1e-7) == R_M
    # a thin ring has its friction radius at the ring
    assert clutch_mean_radius_m(0.1, 0.0999999) == pytest.approx(0.1, rel=1e-6)


def test_eq3_friction_by_hand():
    # 20 rpm: 0.03 tanh(0.05 * 20) + 0.09 = 0.03 * 0.7615942 + 0.09 = 0.1128478
    mu = plate_friction_coefficient(20.0 * RPM, 0.03, 0.05 / RPM, 0.09)
    assert mu == pytest.approx(0.1128478, abs=1e-7)
    assert plate_friction_coefficient(0.0, 0.03, 0.05 / RPM, 0.09) == pytest.approx(0.09)
    # even in omega_d, saturating at C1 + C3
    assert plate_friction_coefficient(-20.0 * RPM, 0.03, 0.05 / RPM, 0.09) == mu
    assert plate_friction_coefficient(1e4, 0.03, 0.05 / RPM, 0.09) == pytest.approx(0.12)


def test_eq1_ramp_region_by_hand():
    # T_d = 1000 N m, omega_d = 0: 1000 * 18.1818 * 0.09 * 6 * 0.0429412 = 421.604 N m
    expected = 1000.0 * K_DRIVE * 0.09 * 6 * R_M
    assert expected == pytest.approx(421.604, abs=1e-3)
    assert PLATE.locking_torque_nm(1000.0, 0.0) == pytest.approx(expected, rel=1e-12)
    # coast -1000 N m uses the coast ramp: 1000 * 10.0288 * 0.09 * 6 * 0.0429412 = 232.550
    expected_coast = 1000.0 * K_COAST * 0.09 * 6 * R_M
    assert expected_coast == pytest.approx(232.550, abs=1e-3)
    assert PLATE.locking_torque_nm(-1000.0, 0.0) == pytest.approx(expected_coast, rel=1e-9)


def test_eq2_preload_region_by_hand():
    # T_d = 0: R_m mu_p F_p Z_f = 0.0429412 * 0.09 * 1000 * 6 = 23.188 N m
    assert PLATE.locking_torque_nm(0.0, 0.0) == pytest.approx(R_M * 0.09 * 1000 * 6, rel=1e-12)
    # T_d = 50 N m (< T_dd) at 20 rpm: 0.0429412 * 0.1128478 * 6000 + 0.05 * 50 = 31.575 N m
    expected = R_M * 0.1128478 * 6000.0 + 0.05 * 50.0
    assert PLATE.locking_torque_nm(50.0, 20.0 * RPM) == pytest.approx(expected, rel=1e-6)


def test_critical_torques_by_hand_and_region_boundary():
    # T_crit = R_m mu_p F_p Z / (k mu_p Z R_m - A_p)
    preload = R_M * 0.09 * 1000 * 6  # 23.188
    t_dd = preload / (K_DRIVE * 0.09 * 6 * R_M - 0.05)  # 23.188 / 0.371604 = 62.400
    t_dc = preload / (K_COAST * 0.09 * 6 * R_M - 0.05)  # 23.188 / 0.182549 = 127.02
    got_dd, got_dc = PLATE.critical_torques_nm(0.0)
    assert got_dd == pytest.approx(t_dd, rel=1e-9) and t_dd == pytest.approx(62.400, abs=1e-3)
    assert got_dc == pytest.approx(-t_dc, rel=1e-7) and t_dc == pytest.approx(127.02, abs=1e-2)
    # continuous across each boundary, and preload below / ramp above
    for t_crit, k in ((got_dd, K_DRIVE), (got_dc, K_COAST)):
        below, at, above = PLATE.locking_torque_nm(np.array([0.99, 1.0, 1.01]) * t_crit, 0.0)
        assert below == pytest.approx(preload + 0.05 * abs(0.99 * t_crit), rel=1e-12)
        assert above == pytest.approx(k * abs(1.01 * t_crit) * 0.09 * 6 * R_M, rel=1e-9)
        assert at == pytest.approx(preload + 0.05 * abs(t_crit), rel=1e-9)


def test_plate_is_max_of_regions_everywhere():
    """Below T_crit Eq. 2 is the larger, above it Eq. 1: the region rule equals the maximum."""
    t_d = np.linspace(-3000, 3000, 1201)
    w = np.linspace(0, 50, 11)[:, None]
    mu = plate_friction_coefficient(w, 0.03, 0.05 / RPM, 0.09)
    k = np.where(t_d >= 0, K_DRIVE, K_COAST)
    ramp = np.abs(t_d) * k * mu * 6 * R_M
    preload = R_M * mu * 1000 * 6 + 0.05 * np.abs(t_d)
    np.testing.assert_allclose(PLATE.locking_torque_nm(t_d, w), np.maximum(ramp, preload),
                               rtol=1e-9)


def test_eq4_newtonian_by_hand():
    # 30 * 0.7 * 970 * pi * 0.01 * 10 * (0.06^4 - 0.04^4) / (2 * 3e-4)
    # = 63994.24 * 0.01 * 10 * 1.04e-5 / 6e-4 = 110.923 N m
    expected = 30 * 0.7 * 970 * math.pi * 0.01 * 10 * 1.04e-5 / 6e-4
    assert expected == pytest.approx(110.923, abs=1e-3)
    got = viscous_coupling_locking_torque_nm(10.0, 30, 0.7, 970.0, 0.01, 3e-4, 0.06, 0.04)
    assert got == pytest.approx(expected, rel=1e-12)
    # the radial integral with a (practically) Newtonian fluid is Eq. 4
    newtonian = shear_thinning_vc_locking_torque_nm(10.0, 30, 0.7, 970.0, 0.01, 1e30, 0.6,
                                                    3e-4, 0.06, 0.04)
    assert newtonian == pytest.approx(expected, rel=1e-12)
    # odd inputs give the same capacity: T_vc depends on |omega_d|
    assert viscous_coupling_locking_torque_nm(-10.0, 30, 0.7, 970, 0.01, 3e-4, 0.06, 0.04) == got


def test_shear_thinning_torque_against_adaptive_quadrature():
    vc = VC
    for w in (0.5, 5.0, 30.0, 150.0):
        def integrand(r, w=w):
            rate = w * r / vc.vc_gap_m
            return 2 * math.pi * r**2 * float(vc.viscosity_m2ps(rate)) * rate
        integral, _ = quad(integrand, vc.vc_inner_radius_m, vc.vc_outer_radius_m,
                           epsabs=0, epsrel=1e-12)
        expected = vc.vc_shear_faces * vc.vc_geometry_factor * vc.vc_density_kgpm3 * integral
        assert vc.locking_torque_nm(0.0, w) == pytest.approx(expected, rel=1e-6)


def test_cross_viscosity_units_and_limits():
    vc = replace(VC, vc_viscosity_zero_shear_mm2ps=10000.0, vc_critical_shear_rate_1ps=700.0,
                 vc_shear_thinning_exponent=0.6)
    assert vc.viscosity_m2ps(0.0) == pytest.approx(0.01)  # 10,000 mm^2/s = 0.01 m^2/s
    assert vc.viscosity_m2ps(700.0) == pytest.approx(0.005)  # half at the critical rate
    rates = np.logspace(-1, 6, 50)
    nu = cross_viscosity_m2ps(rates, 0.01, 700.0, 0.6)
    assert np.all(np.diff(nu) < 0)  # shear thinning
    # thinning makes the torque grow less than linearly with speed
    t = vc.locking_torque_nm(0.0, np.array([10.0, 20.0]))
    assert t[1] < 2 * t[0]


def test_eqs5_6_vcp_is_plate_plus_vc():
    vcp = VcpDifferential(PLATE, VC)
    vc = VC
    # ramp region, Eq. 5: T_d = 1000, omega_d = 0 -> 421.604 + 0
    assert vcp.locking_torque_nm(1000.0, 0.0) == pytest.approx(421.604, abs=1e-3)
    # preload region, Eq. 6: T_d = 50, omega_d = 20 rpm -> 31.575 + T_vc(20 rpm)
    w = 20 * RPM
    expected = R_M * 0.1128478 * 6000.0 + 2.5 + float(vc.locking_torque_nm(0.0, w))
    assert vcp.locking_torque_nm(50.0, w) == pytest.approx(expected, rel=1e-6)


def test_open_and_locked_capacities():
    t_d, w = np.array([-500.0, 0.0, 800.0]), np.array([0.0, 3.0, 40.0])
    assert np.all(OpenDifferential().locking_torque_nm(t_d, w) == 0.0)
    assert np.all(np.isinf(LockedDifferential().locking_torque_nm(t_d, w)))
    assert LockedDifferential().table().spool


@pytest.mark.parametrize("kind", ["plate", "vc", "vcp"])
def test_table_matches_equations(kind):
    diff = inputs(f"diff={kind}").diff
    table = diff.table()
    rng = np.random.default_rng(1)
    t_d = rng.uniform(-4000, 4000, 400)
    w = rng.uniform(-140, 140, 400)
    exact = diff.locking_torque_nm(t_d, w)
    looked_up = np.array([table.lookup(a, b) for a, b in zip(t_d, w,
                                                                               strict=True)])
    # Bilinear error: 0.5 % + 0.05 N m for the smooth parts (the Cross fluid's omega^1.6 rise
    # near zero speed is the worst there), plus, in the cell that holds the
    # preload/ramp kink, at most (slope change) * (grid step) / 4, the slope change being at
    # most the drive ramp slope at the highest friction (C1 + C3) less A_p.
    kink = 0.0
    if getattr(diff, "plate", None) is not None:
        step = table.t_d_nm[1] - table.t_d_nm[0]
        kink = (K_DRIVE * (0.03 + 0.09) * 6 * R_M - 0.05) * step / 4.0  # = 3.2 N m
    assert np.all(np.abs(looked_up - exact) <= 0.005 * exact + 0.05 + kink)
    # on the grid nodes it is exact
    i, j = 37, 211
    node = table.lookup(table.t_d_nm[i], table.omega_d_radps[j])
    assert node == pytest.approx(table.t_lock_nm[i, j], rel=1e-12)


def test_table_extrapolates_ramp_region_exactly():
    diff = PlateDifferential(PLATE)
    table = diff.table(t_d_max_nm=2000.0)
    assert table.lookup(3000.0, 0.0) == pytest.approx(
        3000.0 * K_DRIVE * 0.09 * 6 * R_M, rel=1e-9)


# ------------------------------------------------------------------------------------------
# Lock-up rule on a driven axle
# ------------------------------------------------------------------------------------------

J_WHEEL, J_INPUT, RADIUS, FZ, SPEED = 1.2, 0.8, 0.3, 3500.0, 20.0


def road_torque(omega, mu):
    """Road torque on a wheel: -R mu Fz tanh(slip / 0.08), slip from a fixed car speed."""
    slip = (omega * RADIUS - SPEED) / SPEED
    return -RADIUS * mu * FZ * np.tanh(slip / 0.08)


def run_axle(diff, mu_left, mu_right, t_engine, steps=4000, dt=2e-4, omega=None):
    """Integrate the two driven wheels (explicit Euler) with the lsd_core lock-up rule."""
    table = diff.table()
    w_l, w_r = omega if omega else (SPEED / RADIUS, SPEED / RADIUS)
    if w_l == w_r:
        mode, _, _ = next_lock_mode(STUCK, w_l, w_r, road_torque(w_l, mu_left),
                                    road_torque(w_r, mu_right),
                                    table.lookup(t_engine, 0.0))
    else:
        mode = LEFT_FASTER if w_l > w_r else RIGHT_FASTER
    log = []
    for _ in range(steps):
        tr_l, tr_r = road_torque(w_l, mu_left), road_torque(w_r, mu_right)
        t_d, mean_acc = differential_input_torque_nm(t_engine, tr_l, tr_r, J_WHEEL, J_INPUT)
        t_lock = table.lookup(t_d, w_l - w_r)
        t_b = bias_torque_nm(tr_l, tr_r, t_lock, mode)
        a_l, a_r = wheel_accelerations_radps2(t_d, mean_acc, tr_l, tr_r, t_b, J_WHEEL, mode)
        log.append((mode, w_l, w_r, t_d, t_lock, t_b))
        w_l, w_r = w_l + dt * a_l, w_r + dt * a_r
        mode, w_l, w_r = next_lock_mode(mode, w_l, w_r, road_torque(w_l, mu_left),
                                        road_torque(w_r, mu_right),
                                        table.lookup(t_d, w_l - w_r))
    return np.array(log)


def wheel_torques(log, mu_left, mu_right, dt=2e-4):
    """The torque the differential gave each wheel, from the wheel speeds themselves:
    J (omega[k+1] - omega[k]) / dt - T_road(omega[k]) (explicit Euler steps of run_axle)."""
    w_l, w_r = log[:, 1], log[:, 2]
    left = J_WHEEL * np.diff(w_l) / dt - road_torque(w_l[:-1], mu_left)
    right = J_WHEEL * np.diff(w_r) / dt - road_torque(w_r[:-1], mu_right)
    return left, right


def test_open_splits_torque_equally():
    log = run_axle(OpenDifferential(), 0.3, 1.4, t_engine=1500.0)
    left, right = wheel_torques(log, 0.3, 1.4)
    t_d = log[:-1, 3]
    np.testing.assert_allclose(left, 0.5 * t_d, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(right, 0.5 * t_d, rtol=1e-6, atol=1e-6)
    assert log[-1, 1] > log[-1, 2]  # the low-grip wheel spins up


def test_locked_gives_equal_speeds_to_round_off():
    log = run_axle(LockedDifferential(), 0.05, 1.4, t_engine=1500.0)
    assert np.all(log[:, 0] == STUCK)
    assert np.all(log[:, 1] == log[:, 2])
    # the spool carries the whole road torque difference
    assert np.max(np.abs(log[:, 5])) > 500.0


def test_plate_with_one_wheel_on_ice_biases_lock_torque_to_grip():
    diff = PlateDifferential(PLATE)
    log = run_axle(diff, 0.05, 1.4, t_engine=600.0)
    mode, w_l, w_r, t_d, t_lock, _ = log[-2]
    assert mode == LEFT_FASTER and w_l > w_r
    # slipping: the right (slower, gripping) wheel gets T_lock more than the left, as the
    # wheel speeds show
    left, right = wheel_torques(log[-2:], 0.05, 1.4)
    assert right[0] - left[0] == pytest.approx(t_lock, rel=1e-6)
    assert left[0] + right[0] == pytest.approx(t_d, rel=1e-6)
    t_left = float(left[0])
    # and T_lock is Eq. 1 at this state, by hand: |T_d| k_drive mu_p(omega_d) Z_f R_m
    mu_p = 0.03 * math.tanh(0.05 * (w_l - w_r) / RPM) + 0.09
    assert t_d > PLATE.critical_torques_nm(w_l - w_r)[0]
    assert t_lock == pytest.approx(t_d * K_DRIVE * mu_p * 6 * R_M, rel=5e-3)
    # the ice wheel spins at the limit of what ice holds, accelerated by the rest
    assert road_torque(w_l, 0.05) == pytest.approx(-RADIUS * 0.05 * FZ, rel=1e-3)
    assert t_left > RADIUS * 0.05 * FZ


def test_pair_within_capacity_stays_locked():
    diff = PlateDifferential(PLATE)
    log = run_axle(diff, 1.30, 1.40, t_engine=800.0)
    assert np.all(log[:, 0] == STUCK)
    assert np.all(log[:, 1] == log[:, 2])
    hold, cap = np.abs(log[:, 5]), log[:, 4]
    assert np.all(hold <= cap) and np.max(hold) > 0.0


def test_slipping_pair_relocks_and_conserves_momentum():
    diff = VcpDifferential(PLATE, VC)
    w0 = SPEED / RADIUS
    log = run_axle(diff, 1.4, 1.4, t_engine=200.0, omega=(w0 + 3.0, w0 - 3.0))
    modes = log[:, 0]
    assert modes[0] == LEFT_FASTER and modes[-1] == STUCK
    first = int(np.argmax(modes == STUCK))
    assert np.all(modes[first:] == STUCK)
    assert np.all(log[first:, 1] == log[first:, 2])


def test_mode_switches():
    # stuck, hold torque beyond capacity -> slips towards the side that T_hold drives
    assert next_lock_mode(STUCK, 10.0, 10.0, -100.0, -400.0, 200.0)[0] == LEFT_FASTER
    assert next_lock_mode(STUCK, 10.0, 10.0, -400.0, -100.0, 200.0)[0] == RIGHT_FASTER
    assert next_lock_mode(STUCK, 10.0, 10.0, -100.0, -250.0, 200.0)[0] == STUCK
    # slipping, still separating -> unchanged
    assert next_lock_mode(LEFT_FASTER, 10.5, 10.0, -100.0, -100.0, 200.0) == (LEFT_FASTER,
                                                                              10.5, 10.0)
    # slipping, speeds crossed, capacity suffices -> stuck at the mean speed
    assert next_lock_mode(LEFT_FASTER, 9.9, 10.1, -100.0, -200.0, 200.0) == (STUCK, 10.0, 10.0)
    # speeds crossed but the capacity cannot hold -> slips the other way
    assert next_lock_mode(LEFT_FASTER, 9.9, 10.1, -500.0, -100.0, 200.0)[0] == RIGHT_FASTER


# ------------------------------------------------------------------------------------------
# Bad input
# ------------------------------------------------------------------------------------------


@pytest.mark.parametrize(("overrides", "message"), [
    ({"ramp_angle_drive_deg": 95.0}, "diff.ramp_angle_drive_deg=95.0: must be between 0 and"),
    ({"ramp_angle_coast_deg": 0.0}, "diff.ramp_angle_coast_deg=0.0: must be between 0 and"),
    ({"plate_inner_radius_m": 0.06}, "diff.plate_inner_radius_m=0.06: must be below"),
    ({"friction_faces": 0}, "diff.friction_faces=0: must be an integer from 1 to 100"),
    ({"friction_faces": 2.5}, "diff.friction_faces=2.5: must be an integer from 1 to 100"),
    ({"friction_faces": 101}, "diff.friction_faces=101: must be an integer from 1 to 100"),
    ({"preload_n": -1.0}, "diff.preload_n=-1.0: must be between 0 and 100000 N"),
    ({"preload_n": 2e5}, "diff.preload_n=200000.0: must be between 0 and 100000 N"),
    ({"c_mu3": float("nan")}, "diff.c_mu3=nan: must be between 0 and 1 (excluding 0"),
    ({"ramp_friction": "high"}, "diff.ramp_friction='high': must be a real number"),
])
def test_plate_parameter_errors_name_key_value_and_range(overrides, message):
    with pytest.raises(ParameterError) as err:
        replace(PLATE, **overrides)
    assert str(err.value).startswith(message)
    assert "\n" not in str(err.value)


def test_ramp_angle_limit_follows_ramp_friction():
    # the ramp stops clamping at atan(1 / mu_r): 84.29 deg for mu_r = 0.1
    replace(PLATE, ramp_angle_drive_deg=84.0)
    with pytest.raises(ParameterError, match=r"84\.2894"):
        replace(PLATE, ramp_angle_drive_deg=85.0)


def test_config_errors():
    plate = {"kind": "plate", **asdict(PLATE)}
    vcp = {**plate, **asdict(VC), "kind": "vcp"}
    with pytest.raises(ParameterError, match=r"diff.kind='spool'"):
        differential_from_config({"kind": "spool"})
    with pytest.raises(ParameterError, match=r"diff.vc_gap_m=0.001: not a parameter of diff"):
        differential_from_config({**plate, "vc_gap_m": 0.001})
    with pytest.raises(ParameterError, match=r"diff.preload_newton=5: unknown key"):
        differential_from_config({**plate, "preload_newton": 5})
    with pytest.raises(ParameterError,
                       match=r"diff.vc_gap_m=0.0: must be between 0 and 0.01 m \(excluding 0"):
        differential_from_config({**vcp, "vc_gap_m": 0.0})
    del plate["preload_n"]
    with pytest.raises(ParameterError, match=r"diff.preload_n=None: required for diff kind"):
        differential_from_config(plate)
