"""Property-based tests (hypothesis) of the differential and tyre models."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import inputs
from hypothesis import given, settings
from hypothesis import strategies as st

from lsd_core.differential import (
    LEFT_FASTER,
    RIGHT_FASTER,
    bias_torque_nm,
    wheel_accelerations_radps2,
)
from lsd_core.differentials import KINDS
from lsd_core.tyre import mf_forces_scalar

DIFFS = {kind: inputs(f"diff={kind}").diff for kind in KINDS if kind != "locked"}
TYRE = inputs().tyre
torque = st.floats(-4000.0, 4000.0)
speed_difference = st.floats(-140.0, 140.0)


@settings(max_examples=200, deadline=None)
@given(kind=st.sampled_from(sorted(DIFFS)), t_d=torque, w=speed_difference)
def test_capacity_non_negative_and_even_in_speed_difference(kind, t_d, w):
    diff = DIFFS[kind]
    t_lock = float(diff.locking_torque_nm(t_d, w))
    assert t_lock >= 0.0 and math.isfinite(t_lock)
    assert float(diff.locking_torque_nm(t_d, -w)) == t_lock


@settings(max_examples=200, deadline=None)
@given(kind=st.sampled_from(sorted(DIFFS)), t_d=torque, w=speed_difference,
       grow_t=st.floats(1.0, 2.0), grow_w=st.floats(1.0, 2.0))
def test_capacity_non_decreasing_in_torque_and_speed_difference(kind, t_d, w, grow_t, grow_w):
    """Within drive (or coast), more |T_d| or more |omega_d| never lowers the capacity."""
    diff = DIFFS[kind]
    base = float(diff.locking_torque_nm(t_d, w))
    assert float(diff.locking_torque_nm(t_d * grow_t, w)) >= base - 1e-9
    assert float(diff.locking_torque_nm(t_d, w * grow_w)) >= base - 1e-9


@settings(max_examples=200, deadline=None)
@given(t_lock=st.floats(0.0, 5000.0), hold=st.floats(-5000.0, 5000.0),
       faster_left=st.booleans())
def test_bias_flows_from_the_faster_to_the_slower_wheel(t_lock, hold, faster_left):
    """A slipping clutch conserves the axle's torque and only dissipates: with the wheel
    accelerations of the torque split, J (a_L + a_R) = T_d + T_road,L + T_road,R, and the
    power the bias puts into the pair, -T_b (omega_L - omega_R) / 2 (T_L = (T_d - T_b) / 2,
    T_R = (T_d + T_b) / 2), is never positive: torque flows from the faster wheel."""
    mode = LEFT_FASTER if faster_left else RIGHT_FASTER
    t_d, j, road_right = 800.0, 1.2, -300.0
    road_left = road_right + hold
    t_b = bias_torque_nm(road_left, road_right, t_lock, mode)
    a_left, a_right = wheel_accelerations_radps2(t_d, 0.0, road_left, road_right, t_b, j, mode)
    assert j * (a_left + a_right) == pytest.approx(t_d + road_left + road_right, abs=1e-6)
    omega_d = 1.0 if faster_left else -1.0  # the mode's sign of omega_L - omega_R
    torque_left = j * a_left - road_left  # what the differential gives each wheel
    torque_right = j * a_right - road_right
    assert torque_right - torque_left == pytest.approx(t_b, abs=1e-6)
    assert -t_b * omega_d / 2.0 <= 1e-12
    assert abs(torque_right - torque_left) <= t_lock + 1e-6


finite = st.floats(-1e3, 1e3, allow_nan=False)


@settings(max_examples=300, deadline=None)
@given(fz=st.floats(-1e4, 2e4), kappa=finite, alpha=st.floats(-1.5, 1.5),
       gamma=st.floats(-0.2, 0.2), vx=finite)
def test_tyre_forces_finite_for_finite_input(fz, kappa, alpha, gamma, vx):
    assert all(math.isfinite(f) for f in mf_forces_scalar(TYRE.coefficients, fz, kappa, alpha,
                                                          gamma, vx))


@settings(max_examples=300, deadline=None)
@given(fz=st.floats(200.0, 12000.0), kappa=st.floats(-1.0, 1.0),
       alpha=st.floats(-0.5, 0.5))
def test_tyre_forces_bounded_by_friction(fz, kappa, alpha):
    """|Fx| and |Fy| stay below the peak friction times the load, up to the fitted offsets."""
    p = TYRE.coefficients
    fx, fy, _ = mf_forces_scalar(p, fz, kappa, alpha, 0.0, 20.0)
    mu_x, mu_y = (float(v) for v in TYRE.peak_friction(fz))
    dfz = (fz - p.FNOMIN) / p.FNOMIN
    offset_y = abs(fz * (p.PVY1 + p.PVY2 * dfz) * p.LMUY) + abs(mu_y * fz * p.RVY1)
    weight_max_x = 1.0 / math.cos(p.RCX1 * math.atan(p.RBX1 * p.RHX1))
    assert abs(fx) <= mu_x * fz * weight_max_x + 1e-6
    # Gyk peaks at 1 / Gyk0 where kappa = -SHyk; bound it by the largest such weight
    b = p.RBY1 * p.LYKA
    weight_max_y = 1.0 / math.cos(p.RCY1 * math.atan(b * abs(p.RHY1 + p.RHY2 * dfz)))
    assert abs(fy) <= mu_y * fz * weight_max_y + offset_y + 1e-6


@settings(max_examples=200, deadline=None)
@given(fz=st.floats(500.0, 10000.0), kappa=st.floats(-0.8, 0.8), alpha=st.floats(-0.4, 0.4))
def test_combined_slip_never_above_pure_slip_longitudinally(fz, kappa, alpha):
    """|Fx| <= |Fx0| / Gxa0; the sign of Fx0 is kept except where Fx has all but vanished.

    With RCX1 > 1 the weighting cos(C atan(B alpha_s ...)) turns slightly negative at extreme
    slip angles (C atan(.) > pi/2), a property of the Magic Formula as fitted: there Fx is a
    fraction of a per cent of Fx0 and may change sign.
    """
    p = TYRE.coefficients
    fx = mf_forces_scalar(p, fz, kappa, alpha, 0.0, 20.0)[0]
    fx0 = mf_forces_scalar(p, fz, kappa, 0.0, 0.0, 20.0)[0]
    bxa = p.RBX1 / math.sqrt(1.0 + (p.RBX2 * kappa) ** 2) * p.LXAL
    g0 = math.cos(p.RCX1 * math.atan(bxa * p.RHX1))
    assert abs(fx) <= abs(fx0) / g0 + 1e-9
    assert np.sign(fx) == np.sign(fx0) or abs(fx) <= 0.01 * abs(fx0)
