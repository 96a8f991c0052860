"""Whole-manoeuvre behaviour: convergence, lock-up in the car, symmetry, failures, skid pan."""

from __future__ import annotations

import math
from dataclasses import asdict

import numpy as np
import pytest
from helpers import inputs

from lsd_core.channels import NAMES as CHANNELS
from lsd_core.differentials import KINDS
from lsd_core.params import ParameterError
from lsd_core.simulate import SolverParams
from pipeline.build import manoeuvre_from_config

PATH_LENGTH_M = 120.0 + 25.0 * math.pi


def corner(kind, speed, *overrides):
    return inputs(f"diff={kind}", f"manoeuvre.speed_mps={speed}", *overrides).simulate()


@pytest.fixture(scope="module")
def corners():
    return {(kind, speed): corner(kind, speed) for kind in KINDS for speed in (15.0, 27.5)}


@pytest.mark.parametrize("speed", [15.0, 27.5])
@pytest.mark.parametrize("kind", ["open", "vcp"])
def test_halving_the_step_changes_little(kind, speed, corners):
    """Default step (conf/solver: 2.5 ms) against half of it."""
    fine = corner(kind, speed, "solver.dt_s=0.00125").summary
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
    assert run.summary.status == "failed" and run.summary.error == "path error exceeded"
    assert math.isnan(run.summary.manoeuvre_time_s)
    assert run.summary.end_time_s < 10.0


def test_time_limit_ends_the_run():
    run = corner("open", 15.0, "manoeuvre.time_limit_s=2.0")
    assert run.summary.status == "failed" and run.summary.error == "time limit reached"
    assert run.summary.end_time_s == pytest.approx(2.0)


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
        assert 10.0 < s.lateral_acceleration_limit_mps2 < 20.0
    limits = {k: r.summary.lateral_acceleration_limit_mps2 for k, r in skidpans.items()}
    assert limits["locked"] > limits["open"]
    assert limits["plate"] > limits["open"] and limits["vcp"] > limits["open"]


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
