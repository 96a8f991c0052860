"""Magic Formula tyre: hand-computed points, limits, symmetry, combined slip, peak slip, slip."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import BOOK, DEVBOT

from lsd_core import ParameterError
from lsd_core.tyre import (
    MIN_RELAXATION_LENGTH_M,
    MagicFormula,
    longitudinal_relaxation_length_m,
    mf_forces_scalar,
    mounted_tyre_forces,
    peak_slip_angle_scalar,
    relaxed_slip_rate,
    side_force_curve,
    side_force_on_curve_n,
    side_force_peak_tan,
    slip_quantities,
)
from pipeline.build import compose_inputs


@pytest.fixture(scope="module")
def devbot() -> MagicFormula:
    return MagicFormula.from_tir(DEVBOT)


@pytest.fixture(scope="module")
def book() -> MagicFormula:
    return MagicFormula.from_tir(BOOK)


def mf(x, b, c, d, e):
    """The Magic Formula, written out for the hand checks."""
    return d * math.sin(c * math.atan(b * x - e * (b * x - math.atan(b * x))))


@pytest.mark.parametrize("tyre", ["devbot", "book"])
def test_side_force_curve_is_the_combined_fy_without_longitudinal_slip(tyre, request):
    """Fy0 on the load's curve equals the combined-slip Fy at kappa = 0 (weighting 1, no
    kappa-induced side force), both slip directions; its slope is the central difference's;
    a wheel in the air carries none."""
    p = request.getfixturevalue(tyre).coefficients
    for fz in (1000.0, 3000.0, 5000.0):
        curve = side_force_curve(p, fz)
        for alpha in (-0.15, -0.02, 0.0, 0.03, 0.12):
            t = math.tan(alpha)
            force, slope = side_force_on_curve_n(curve, t)
            assert force == pytest.approx(mf_forces_scalar(p, fz, 0.0, alpha, 0.0, 25.0)[1],
                                          rel=1e-12, abs=1e-9)
            h = 1e-6
            central = (side_force_on_curve_n(curve, t + h)[0]
                       - side_force_on_curve_n(curve, t - h)[0]) / (2.0 * h)
            assert slope == pytest.approx(central, rel=1e-6)
    assert side_force_on_curve_n(side_force_curve(p, 0.0), 0.05) == (0.0, 0.0)


@pytest.mark.parametrize("tyre", ["devbot", "book"])
def test_side_force_peak_on_each_side(tyre, request):
    """The curve's |Fy0| peaks at side_force_peak_tan on either side: no larger a little
    either side of it."""
    p = request.getfixturevalue(tyre).coefficients
    for fz in (1000.0, 5000.0):
        curve = side_force_curve(p, fz)
        for side in (1.0, -1.0):
            t = side_force_peak_tan(curve, side)
            assert side * (t + curve.shift) > 0.0
            peak = abs(side_force_on_curve_n(curve, t)[0] - curve.offset_n)
            for near in (0.98 * t, 1.02 * t):
                assert abs(side_force_on_curve_n(curve, near)[0] - curve.offset_n) < peak


def test_devbot_pure_longitudinal_by_hand(devbot):
    # Fz = FNOMIN = 3000 N -> dfz = 0; gamma = 0; alpha = 0 so Gxa = 1 (alpha_s = SHxa).
    # SHx = PHX1 = 0, SVx = PVX1 = 0; Cx = 1.6; mu_x = PDX1 LMUX = 1.5 * 0.97 = 1.455
    # Dx = 4365 N; Ex = PEX1 (1 - PEX4 sgn(kappa)) = 0.7 * 1.14 = 0.798 for kappa > 0
    # Kx = Fz PKX1 = 3000 * 30.7 = 92100 N; Bx = Kx / (Cx Dx) = 92100 / 6984
    bx, cx, dx = 92100.0 / 6984.0, 1.6, 4365.0
    assert devbot.forces(3000.0, 0.1, 0.0).fx == pytest.approx(mf(0.1, bx, cx, dx, 0.798),
                                                                rel=1e-12)
    # braking: Ex = 0.7 * (1 + PEX4) = 0.7 * 0.86 = 0.602
    assert devbot.forces(3000.0, -0.05, 0.0).fx == pytest.approx(
        mf(-0.05, bx, cx, dx, 0.602), rel=1e-12)


def test_devbot_pure_lateral_by_hand(devbot):
    # Fz = 3000 N, kappa = 0 so Gyk = 1 (kappa_s = SHyk) and SVyk = 0 (sin(RVY5 atan(0))).
    # alpha* = tan(0.05); SHy = PHY1 = 0.003; alpha_y = tan(0.05) + 0.003 > 0
    # Cy = 1.5; mu_y = PDY1 LMUY = 1.2 * 0.97 = 1.164; Dy = 3492 N
    # Ey = PEY1 (1 - PEY3 sgn) = 0.1 * 0.95 = 0.095
    # Ky = PKY1 Fz0 sin(2 atan(Fz / (PKY2 Fz0))) = -75.5 * 3000 * sin(2 atan(1 / 4.65))
    # SVy = Fz PVY1 LVY LMUY = 3000 * 0.04 * 0.97 = 116.4 N
    ky = -75.5 * 3000.0 * math.sin(2.0 * math.atan(1.0 / 4.65))
    by = ky / (1.5 * 3492.0)
    alpha_y = math.tan(0.05) + 0.003
    expected = mf(alpha_y, by, 1.5, 3492.0, 0.095) + 116.4
    assert devbot.forces(3000.0, 0.0, 0.05).fy == pytest.approx(expected, rel=1e-12)
    assert expected < 0.0  # ISO-W: positive slip angle, force to the right


def test_book_mf61_pure_lateral_by_hand(book):
    # Fz = FNOMIN = 4000 N, gamma = 0, kappa = 0 (Gyk = 1, SVyk = 0), alpha = 0.05 rad.
    # MF 6.1: Ky = PKY1 Fz0 sin(PKY4 atan(1 / PKY2)) = -14.95 * 4000 * sin(2 atan(1 / 2.13))
    # SHy = PHY1 = 0.003 (camber terms vanish); mu_y = PDY1 = -0.99; Dy = -3960 N; Cy = 1.193
    # Ey = PEY1 (1 - PEY3 sgn) = -1.003 * (1 + 0.083) = -1.086249
    # SVy = Fz PVY1 LMUY' with LMUY' = 10 * 1 / (1 + 9 * 1) = 1: 4000 * 0.045 = 180 N
    ky = -14.95 * 4000.0 * math.sin(2.0 * math.atan(1.0 / 2.13))
    by = ky / (1.193 * -3960.0)
    alpha_y = math.tan(0.05) + 0.003
    expected = mf(alpha_y, by, 1.193, -3960.0, -1.003 * 1.083) + 180.0
    assert book.forces(4000.0, 0.0, 0.05).fy == pytest.approx(expected, rel=1e-12)


def test_book_mf61_camber_and_degressive_friction_by_hand(book):
    """Pure lateral force at Fz = FNOMIN, alpha = 0.05, gamma = 0.05 rad and LMUY = 0.5, by
    hand from [P12] 4.E19-4.E30 (MF 6.1: gamma* = sin(gamma); camber stiffness Kyg0 = Fz PKY6,
    SVyg = Fz PVY3 gamma*, SHy = PHY1 + (Kyg0 gamma* - SVyg) / Ky) and 4.E7-4.E8 (LMUY* = 0.5 on
    the peak, LMUY' = 10 LMUY* / (1 + 9 LMUY*) on the vertical shift)."""
    fz, alpha, gamma, lmuy = 4000.0, 0.05, 0.05, 0.5
    gs = math.sin(gamma)
    lmuy_prime = 10.0 * lmuy / (1.0 + 9.0 * lmuy)
    dy = -0.99 * (1.0 + 11.23 * gs**2) * lmuy * fz  # PDY1 (1 - PDY3 gamma*^2) LMUY*
    ky = -14.95 * fz * (1.0 + 0.028 * abs(gs)) * math.sin(2.0 * math.atan(1.0 / 2.13))
    svy_g = fz * -0.532 * gs * lmuy_prime
    svy = fz * 0.045 * lmuy_prime + svy_g
    shy = 0.003 + (fz * -0.92 * gs - svy_g) / ky
    alpha_y = math.tan(alpha) + shy
    ey = -1.003 * (1.0 - (-0.083 - 4.787 * gs) * math.copysign(1.0, alpha_y))
    expected = mf(alpha_y, ky / (1.193 * dy), 1.193, dy, ey) + svy
    tyre = book.scaled(LMUY=lmuy)
    assert float(tyre.forces(fz, 0.0, alpha, gamma).fy) == pytest.approx(expected, rel=1e-12)


def test_book_mf61_degressive_longitudinal_friction_by_hand(book):
    """MF 6.1 scales the vertical shift SVx with the degressive LMUX' = 10 LMUX / (1 + 9 LMUX)
    and the peak with LMUX [P12 4.E7-4.E8, 4.E18]. The book's file has PVX1 = 0, so a shift
    PVX1 = 0.02 is set to see it: Fz = FNOMIN, kappa = 0.05, LMUX = 0.5, by hand."""
    fz, kappa, lmux = 4000.0, 0.05, 0.5
    tyre = MagicFormula(book.coefficients._replace(PVX1=0.02)).scaled(LMUX=lmux)
    dx = 1.21 * lmux * fz
    kx = fz * 21.51
    expected = mf(kappa - 0.002, kx / (1.685 * dx), 1.685, dx, 0.344) \
        + fz * 0.02 * 10.0 * lmux / (1.0 + 9.0 * lmux)
    assert float(tyre.forces(fz, kappa, 0.0).fx) == pytest.approx(expected, rel=1e-12)


def test_book_mf61_aligning_moment_by_hand(book):
    # Fz = 4000 N (dfz = 0), alpha = 0.05, kappa = 0, gamma = 0: the equivalent slips are the
    # plain ones. Pneumatic trail: SHt = QHZ1 = 0.007, alpha_t = tan(0.05) + 0.007,
    # Bt = QBZ1 = 8.964, Ct = QCZ1 = 1.18, Dt = Fz (R0 / Fz0) QDZ1 = 0.313 * 0.1 = 0.0313 m,
    # Et = QEZ1 (1 + QEZ4 (2/pi) atan(Bt Ct alpha_t)).
    # Residual: alpha_r = alpha* + SHy + SVy / Ky, Br = QBZ9 = 18.47 (QBZ10 = 0),
    # Dr = Fz R0 QDZ6 = 4000 * 0.313 * (-0.008) = -10.016 N m.
    # Moment arm of Fx: s = R0 (SSZ1 + SSZ2 Fy / Fz0).
    alpha = 0.05
    ta = math.tan(alpha)
    at = ta + 0.007
    et = -1.609 * (1.0 + 0.174 * (2.0 / math.pi) * math.atan(8.964 * 1.18 * at))
    bt_at = 8.964 * at
    t = 0.0313 * math.cos(1.18 * math.atan(bt_at - et * (bt_at - math.atan(bt_at))))
    t *= math.cos(alpha)
    ky = -14.95 * 4000.0 * math.sin(2.0 * math.atan(1.0 / 2.13))
    ar = ta + 0.003 + 180.0 / ky
    mzr = -10.016 * math.cos(math.atan(18.47 * ar)) * math.cos(alpha)
    forces = book.forces(4000.0, 0.0, alpha)
    fx, fy = float(forces.fx), float(forces.fy)
    s = 0.313 * (0.043 + 0.001 * fy / 4000.0)
    assert forces.mz == pytest.approx(-t * fy + mzr + s * fx, rel=1e-12)
    assert forces.mz > 0.0  # aligning: turns the wheel towards its direction of travel


def test_book_mf61_combined_slip_by_hand(book):
    """Combined slip at kappa = 0.06, alpha = 0.07 rad and Fz = 5200 N (dfz = 0.3), gamma = 0,
    worked from [P06] 4.E9-4.E30 (pure slip), 4.E50-4.E67 (Gxa, Gyk, SVyk) and 4.E71-4.E78 (Mz
    with the equivalent slips of 4.E77-78) with the coefficients of Pacejka (2006) Table A3.1
    (the .tir file; LMU* = 1 and dpi = 0, so the MF 6.1 friction scalings are 1)."""
    fz, kappa, alpha, fz0, r0 = 5200.0, 0.06, 0.07, 4000.0, 0.313
    dfz = (fz - fz0) / fz0
    ta = math.tan(alpha)  # alpha* (Vcx > 0)
    # pure longitudinal: SHx = PHX1 + PHX2 dfz, Cx = PCX1, mu_x = PDX1 + PDX2 dfz,
    # Ex = PEX1 + PEX2 dfz + PEX3 dfz^2, Kx = Fz (PKX1 + PKX2 dfz) exp(PKX3 dfz)
    kx = fz * (21.51 - 0.163 * dfz) * math.exp(0.245 * dfz)
    dx = (1.21 - 0.037 * dfz) * fz
    fx0 = mf(kappa - 0.002 + 0.002 * dfz, kx / (1.685 * dx), 1.685, dx,
             0.344 + 0.095 * dfz - 0.02 * dfz**2)
    # pure lateral (MF 6.1, gamma = 0): mu_y = PDY1 + PDY2 dfz, Ky = PKY1 Fz0 sin(PKY4
    # atan(Fz / (PKY2 Fz0))), SVy = Fz (PVY1 + PVY2 dfz), SHy = PHY1 + PHY2 dfz,
    # Ey = (PEY1 + PEY2 dfz) (1 - PEY3 sgn(alpha_y))
    mu_y = -0.99 + 0.145 * dfz
    dy = mu_y * fz
    ky = -14.95 * fz0 * math.sin(2.0 * math.atan(fz / (2.13 * fz0)))
    svy = fz * (0.045 - 0.024 * dfz)
    shy = 0.003 - 0.001 * dfz
    by = ky / (1.193 * dy)
    fy0 = mf(ta + shy, by, 1.193, dy, (-1.003 - 0.537 * dfz) * (1.0 + 0.083)) + svy
    # Gxa: Bxa = RBX1 cos(atan(RBX2 kappa)), Cxa = RCX1, Exa = REX1 + REX2 dfz = 0, SHxa = RHX1
    bxa = 12.35 * math.cos(math.atan(-10.77 * kappa))
    gxa = (math.cos(1.092 * math.atan(bxa * (ta + 0.007)))
           / math.cos(1.092 * math.atan(bxa * 0.007)))
    fx = gxa * fx0
    # Gyk: Byk = RBY1 cos(atan(RBY2 (alpha* - RBY3))), Cyk = RCY1, Eyk = 0, SHyk = RHY1;
    # SVyk = mu_y Fz (RVY1 + RVY2 dfz) cos(atan(RVY4 alpha*)) sin(RVY5 atan(RVY6 kappa))
    byk = 6.461 * math.cos(math.atan(4.196 * (ta + 0.015)))
    gyk = (math.cos(1.081 * math.atan(byk * (kappa + 0.009)))
           / math.cos(1.081 * math.atan(byk * 0.009)))
    svyk = (mu_y * fz * (0.053 - 0.073 * dfz) * math.cos(math.atan(35.44 * ta))
            * math.sin(1.9 * math.atan(-10.71 * kappa)))
    fy = gyk * fy0 + svyk
    # Mz: alpha_t = alpha* + QHZ1 + QHZ2 dfz, Bt = QBZ1 + QBZ2 dfz + QBZ3 dfz^2, Ct = QCZ1,
    # Dt = Fz (R0 / Fz0) (QDZ1 + QDZ2 dfz), Et = (QEZ1 + QEZ2 dfz) (1 + QEZ4 (2/pi)
    # atan(Bt Ct alpha_t)); alpha_r = alpha* + SHy + SVy / Ky, Br = QBZ9,
    # Dr = Fz R0 (QDZ6 + QDZ7 dfz); equivalent slips sqrt(alpha^2 + (Kx / Ky)^2 kappa^2) sgn
    alpha_t = ta + 0.007 - 0.002 * dfz
    bt = 8.964 - 1.106 * dfz - 0.842 * dfz**2
    dt = fz * (r0 / fz0) * (0.1 - 0.001 * dfz)
    et = (-1.609 - 0.359 * dfz) * (1.0 + 0.174 * (2.0 / math.pi)
                                   * math.atan(bt * 1.18 * alpha_t))
    alpha_r = ta + shy + svy / ky
    extra = (kx / ky) ** 2 * kappa**2
    alpha_t_eq = math.copysign(math.sqrt(alpha_t**2 + extra), alpha_t)
    alpha_r_eq = math.copysign(math.sqrt(alpha_r**2 + extra), alpha_r)
    bta = bt * alpha_t_eq
    trail = dt * math.cos(1.18 * math.atan(bta - et * (bta - math.atan(bta)))) * math.cos(alpha)
    mzr = fz * r0 * -0.008 * math.cos(math.atan(18.47 * alpha_r_eq)) * math.cos(alpha)
    arm = r0 * (0.043 + 0.001 * fy / fz0)
    mz = -trail * (fy - svyk) + mzr + arm * fx
    forces = book.forces(fz, kappa, alpha, 0.0, 20.0)
    assert float(forces.fx) == pytest.approx(fx, rel=1e-12)
    assert float(forces.fy) == pytest.approx(fy, rel=1e-12)
    assert float(forces.mz) == pytest.approx(mz, rel=1e-12)
    # the combined-slip terms matter here: each is far from its neutral value
    assert gxa < 0.9 and gyk < 0.95 and abs(svyk) > 50.0 and extra > 0.1 * alpha_t**2


def test_mz_zero_without_coefficients(devbot):
    assert np.all(devbot.forces(3000.0, np.linspace(-0.2, 0.2, 9), 0.1).mz == 0.0)


@pytest.mark.parametrize("path", [DEVBOT, BOOK])
def test_no_load_no_force(path):
    tyre = MagicFormula.from_tir(path)
    forces = tyre.forces(np.array([0.0, -100.0]), 0.1, 0.1)
    assert np.all(forces.fx == 0) and np.all(forces.fy == 0) and np.all(forces.mz == 0)


@pytest.mark.parametrize("path", [DEVBOT, BOOK])
def test_broadcasting(path):
    tyre = MagicFormula.from_tir(path)
    fz = np.array([2000.0, 4000.0, 6000.0])[:, None, None]
    kappa = np.linspace(-0.3, 0.3, 5)[None, :, None]
    alpha = np.linspace(-0.2, 0.2, 7)[None, None, :]
    forces = tyre.forces(fz, kappa, alpha, 0.02)
    assert forces.fx.shape == forces.fy.shape == forces.mz.shape == (3, 5, 7)
    scalar = tyre.forces(4000.0, kappa[0, 1, 0], alpha[0, 0, 3], 0.02)
    assert forces.fx[1, 1, 3] == scalar.fx and forces.fy[1, 1, 3] == scalar.fy


@pytest.mark.parametrize("path", [DEVBOT, BOOK])
def test_signs_and_odd_symmetry(path):
    """ISO-W: drive slip drives, braking slip brakes; side force opposes the slip angle.

    Without the fitted offsets (SH, SV) the pure-slip curves are odd.
    """
    tyre = MagicFormula.from_tir(path)
    fz = tyre.coefficients.FNOMIN
    k = np.linspace(0.02, 0.5, 25)
    assert np.all(tyre.forces(fz, k, 0.0).fx > 0) and np.all(tyre.forces(fz, -k, 0.0).fx < 0)
    a = np.radians(np.linspace(2, 15, 14))
    assert np.all(tyre.forces(fz, 0.0, a).fy < 0) and np.all(tyre.forces(fz, 0.0, -a).fy > 0)
    zero = {n: 0.0 for n in ("PHY1", "PHY2", "PVY1", "PVY2", "PEY3", "RHY1", "RHY2", "RVY1",
                            "RVY2", "RHX1", "PHX1", "PHX2")}
    sym = MagicFormula(tyre.coefficients._replace(**zero))
    fy = sym.forces(fz, 0.0, a).fy
    np.testing.assert_allclose(sym.forces(fz, 0.0, -a).fy, -fy, rtol=1e-12)


@pytest.mark.parametrize("path", [DEVBOT, BOOK])
def test_combined_never_above_pure(path):
    """|Fx| <= |Fx0| / Gxa0 and |Fy - SVyk| <= |Fy0| / Gyk0: the weights peak at the shift.

    The weighting functions are normalised to 1 at zero slip; their largest value, 1/G0,
    sits at slip = -shift (RHX1, RHY1), a fitted asymmetry of a few per cent at most.
    """
    tyre = MagicFormula.from_tir(path)
    p = tyre.coefficients
    fz = p.FNOMIN
    kappa = np.linspace(-0.6, 0.6, 121)[:, None]
    alpha = np.radians(np.linspace(-20, 20, 81))[None, :]
    comb = tyre.forces(fz, kappa, alpha)
    fx0 = tyre.forces(fz, kappa, 0.0).fx
    fy0 = tyre.forces(fz, 0.0, alpha).fy
    gxa0 = math.cos(p.RCX1 * math.atan(p.RBX1 * p.RHX1))
    assert np.all(np.abs(comb.fx) <= np.abs(fx0) / gxa0 + 1e-9)
    byk0 = p.RBY1 * np.cos(np.arctan(p.RBY2 * (np.tan(alpha) - p.RBY3)))
    gyk0 = np.cos(p.RCY1 * np.arctan(byk0 * p.RHY1))
    mu_y = tyre.peak_friction(fz)[1] * np.sign(p.PDY1)
    svyk = (mu_y * fz * (p.RVY1) * np.cos(np.arctan(p.RVY4 * np.tan(alpha)))
            * np.sin(p.RVY5 * np.arctan(p.RVY6 * kappa)))
    assert np.all(np.abs(comb.fy - svyk) <= np.abs(fy0) / gyk0 + 1e-9)
    # and at large combined slip the forces really fall
    assert np.abs(tyre.forces(fz, 0.3, 0.15).fx) < 0.9 * np.abs(tyre.forces(fz, 0.3, 0.0).fx)


@pytest.mark.parametrize("path", [DEVBOT, BOOK])
def test_load_sensitivity(path):
    """Peak friction falls with load (PDX2, PDY2 < 0); forces rise with load."""
    tyre = MagicFormula.from_tir(path)
    fz = np.array([1000.0, 3000.0, 6000.0])
    mu_x, mu_y = tyre.peak_friction(fz)
    assert np.all(np.diff(mu_x) < 0) and np.all(np.diff(mu_y) < 0)
    peak_fx = tyre.forces(fz, tyre.peak_slip_ratio(fz), 0.0).fx
    assert np.all(np.diff(peak_fx) > 0)


@pytest.mark.parametrize("path", [DEVBOT, BOOK])
def test_peak_slip_ratio_against_brute_force(path):
    tyre = MagicFormula.from_tir(path)
    kappa = np.linspace(0.0, 0.8, 160001)
    for fz in (1500.0, 3000.0, 5000.0, 8000.0):
        fx = tyre.forces(fz, kappa, 0.0).fx
        brute = kappa[np.argmax(fx)]
        assert tyre.peak_slip_ratio(fz) == pytest.approx(brute, abs=2e-5)
        # peak force equals Dx + SVx
        assert fx.max() == pytest.approx(tyre.peak_friction(fz)[0] * fz, rel=1e-6)


def test_scaling_scales_friction(devbot):
    # Pure-slip peak force is D = mu Fz with mu proportional to LMUX / LMUY (MF 5.2)
    slick = devbot.scaled(LMUX=1.0667, LMUY=1.3333)
    mu_x, mu_y = slick.peak_friction(3000.0)
    assert mu_x == pytest.approx(1.5 * 1.0667) and mu_y == pytest.approx(1.2 * 1.3333)
    assert devbot.coefficients.LMUY == 0.97  # the original is unchanged
    with pytest.raises(ValueError, match=r"tyre.scaling.LMUZ=1.0: unknown scaling factor"):
        devbot.scaled(LMUZ=1.0)
    with pytest.raises(ParameterError, match=r"tyre.scaling.LMUY=-1.0: must be between 0 and "
                                             r"10 \(excluding 0"):
        devbot.scaled(LMUY=-1.0)
    with pytest.raises(ParameterError, match=r"tyre.scaling.LMUX=nan: must be between"):
        devbot.scaled(LMUX=float("nan"))


@pytest.mark.parametrize("path", [DEVBOT, BOOK])
def test_camber_changes_side_force_smoothly(path):
    tyre = MagicFormula.from_tir(path)
    fz = tyre.coefficients.FNOMIN
    gammas = np.radians(np.linspace(-5, 5, 11))
    fy = tyre.forces(fz, 0.0, 0.0, gammas).fy
    assert np.all(np.isfinite(fy)) and np.ptp(fy) > 10.0  # camber thrust exists
    # smooth (C2) away from gamma = 0 (where the |gamma| terms, e.g. Ky (1 - PKY3 |gamma|),
    # put a kink by the formula's design): the central second difference shrinks with the
    # square of the step, so halving the step quarters it (a kink would only halve it)
    for gamma in np.radians([-3.0, -1.0, 2.0, 4.0]):
        def second_difference(h, gamma=gamma):
            f = tyre.forces(fz, 0.0, 0.0, np.array([gamma - h, gamma, gamma + h])).fy
            return f[0] - 2.0 * f[1] + f[2]
        h = math.radians(0.4)
        assert second_difference(h) / second_difference(h / 2) == pytest.approx(4.0, rel=0.05)


def test_slip_quantities_finite_at_and_near_standstill():
    for vx in (0.0, 1e-6, -1e-6, 0.5, -0.5):
        kappa, alpha = slip_quantities(vx, 0.3, 2.0, 0.3, 1.0)
        assert math.isfinite(kappa) and math.isfinite(alpha)
        assert abs(kappa) <= 0.6 + 0.5  # bounded by (omega R + |vx|) / VXLOW
    # at 20 m/s: kappa = (2 * 0.3 - 20) / 20, tan(alpha) = 0.3 / 20
    kappa, alpha = slip_quantities(20.0, 0.3, 2.0, 0.3, 1.0)
    assert kappa == pytest.approx((0.6 - 20.0) / 20.0)
    assert alpha == pytest.approx(math.atan(0.3 / 20.0))
    # a free-rolling wheel has no slip; a sideways-moving contact has alpha > 0 (ISO-W)
    k, a = slip_quantities(25.0, 0.0, 25.0 / 0.3, 0.3, 1.0)
    assert k == pytest.approx(0.0, abs=1e-15) and a == 0.0
    assert slip_quantities(25.0, 1.0, 0.0, 0.3, 1.0)[1] > 0


@pytest.mark.parametrize("path", [DEVBOT, BOOK])
def test_mirrored_tyre_is_the_mirror_image(path):
    p = MagicFormula.from_tir(path).coefficients
    for kappa, alpha, gamma in ((0.05, 0.08, 0.02), (-0.1, -0.03, -0.01), (0.0, 0.0, 0.0)):
        fx, fy, mz = mounted_tyre_forces(p, 3500.0, kappa, alpha, gamma, 20.0, False)
        mfx, mfy, mfz = mounted_tyre_forces(p, 3500.0, kappa, -alpha, -gamma, 20.0, True)
        assert (mfx, mfy, mfz) == (fx, -fy, -mz)


def test_tyre_without_force_peak_is_rejected(devbot):
    with pytest.raises(ValueError, match=r"PCX1\*LCX=0.96: must be > 1"):
        devbot.scaled(LCX=0.6)


def test_relaxation_length_at_nominal_load_and_its_floor():
    """sigma_kappa(Fz0) = PTX1 R0 LSGKP (dfz = 0), linear in LSGKP; an unloaded wheel gets the
    floor, not zero."""
    p = MagicFormula.from_tir(DEVBOT).coefficients
    assert longitudinal_relaxation_length_m(p, p.FNOMIN) == pytest.approx(
        p.PTX1 * p.UNLOADED_RADIUS, rel=1e-12)
    doubled = MagicFormula.from_tir(DEVBOT, LSGKP=2.0).coefficients
    assert longitudinal_relaxation_length_m(doubled, p.FNOMIN) == pytest.approx(
        2.0 * p.PTX1 * p.UNLOADED_RADIUS, rel=1e-12)
    assert longitudinal_relaxation_length_m(p, 0.0) == MIN_RELAXATION_LENGTH_M


def test_relaxed_slip_settles_on_the_kinematic_slip_with_time_constant_sigma_over_v():
    """sigma dk/dt + |V| k = omega R - V: zero rate at the kinematic slip, and the rate's slope
    in k is -|V| / sigma, so the lag's time constant is sigma / |V|."""
    v, radius, sigma, omega = 20.0, 0.3, 0.2, 70.0
    kinematic = slip_quantities(v, 0.0, omega, radius, 1.0)[0]
    assert relaxed_slip_rate(v, omega, radius, 1.0, kinematic, sigma) == pytest.approx(
        0.0, abs=1e-12)
    slope = (relaxed_slip_rate(v, omega, radius, 1.0, kinematic + 1e-3, sigma)
             - relaxed_slip_rate(v, omega, radius, 1.0, kinematic, sigma)) / 1e-3
    assert slope == pytest.approx(-v / sigma, rel=1e-9)
    # below vx_low the floor of |V| is the kinematic rule's too
    slow = slip_quantities(0.2, 0.0, 1.0, radius, 1.0)[0]
    assert relaxed_slip_rate(0.2, 1.0, radius, 1.0, slow, sigma) == pytest.approx(0.0, abs=1e-12)


@pytest.fixture(scope="module")
def slick_at_loads():
    """The configured slick (conf/tyre/slick.yaml) at 1, 3 and 5 kN: cornering stiffness (from
    the force, central difference), peak friction and the slips of the force peaks, found on a
    fine grid of the force itself."""
    slick = compose_inputs().tyre
    kappa = np.linspace(0.0, 0.5, 50001)
    alpha = np.radians(np.linspace(0.0, 20.0, 40001))
    rows = {}
    for fz in (1000.0, 3000.0, 5000.0):
        fx = slick.forces(np.full_like(kappa, fz), kappa, 0.0).fx
        fy = slick.forces(np.full_like(alpha, fz), 0.0, alpha).fy
        side = slick.forces(np.full(2, fz), 0.0, np.array([1e-4, -1e-4])).fy
        rows[fz] = {"stiffness": abs(side[0] - side[1]) / 2e-4,
                    "mu_y": float(slick.peak_friction(fz)[1]),
                    "kappa_peak": kappa[np.argmax(fx)],
                    "alpha_peak": alpha[np.argmax(np.abs(fy))]}
        assert float(slick.peak_slip_ratio(fz)) == pytest.approx(rows[fz]["kappa_peak"],
                                                                 abs=2e-5)
        # the Fy0 peak less the small vertical shift SVy: within 0.1 deg of the force's
        assert peak_slip_angle_scalar(slick.coefficients, fz) == pytest.approx(
            rows[fz]["alpha_peak"], abs=math.radians(0.1))
    return rows


def test_slick_cornering_stiffness_rises_less_than_in_proportion_to_load(slick_at_loads):
    """A slick's cornering stiffness against load is degressive (Milliken and Milliken, *Race
    Car Vehicle Dynamics*, Ch. 2): it rises with load, its ratio to the load falls."""
    rows = slick_at_loads
    assert rows[1000.0]["stiffness"] < rows[3000.0]["stiffness"] < rows[5000.0]["stiffness"]
    per_load = [rows[fz]["stiffness"] / fz for fz in (1000.0, 3000.0, 5000.0)]
    assert per_load[0] > per_load[1] > per_load[2]


def test_slick_friction_falls_with_load(slick_at_loads):
    mu = [slick_at_loads[fz]["mu_y"] for fz in (1000.0, 3000.0, 5000.0)]
    assert mu[0] > mu[1] > mu[2]


@pytest.mark.parametrize("fz", [1000.0, 3000.0, 5000.0])
def test_slick_peaks_where_a_racing_slick_has_them(slick_at_loads, fz):
    """Side force peak at 4-8 deg and drive force peak at slip ratio 0.08-0.14 (a slick peaks
    at lower slip than a road tyre's 6-10 deg: Milliken and Milliken, Ch. 2)."""
    row = slick_at_loads[fz]
    assert math.radians(4.0) <= row["alpha_peak"] <= math.radians(8.0)
    assert 0.08 <= row["kappa_peak"] <= 0.14


def test_friction_power_of_free_rolling_and_a_sliding_tyre():
    """|Fx Vsx| + |Fy Vsy|: nothing without slip velocity; mu Fz V for a locked wheel sliding
    at V; either sign of force and slip velocity dissipates."""
    from lsd_core.tyre import friction_power_w

    assert friction_power_w(-120.0, 3000.0, 0.0, 0.0) == 0.0
    mu, fz, speed = 1.6, 3500.0, 25.0
    assert friction_power_w(-mu * fz, 0.0, speed, 0.0) == pytest.approx(mu * fz * speed)
    assert friction_power_w(800.0, -2000.0, -0.5, 0.3) == pytest.approx(800 * 0.5 + 2000 * 0.3)
