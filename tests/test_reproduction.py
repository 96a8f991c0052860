"""The paper's findings on the calibrated defaults.

Each test states one finding of [PAPER] Sec. 4 and Table 1 and checks it on this car, with
its acceptance band. Unlike ``tests/regression/`` (which pins this car's own numbers), these
compare with the paper: they fail when a change of physics or defaults loses a finding that
the calibrated car reproduces. A finding this car does not reproduce is a strict xfail with
its numbers (it fails the suite once it holds, so the mark comes off); docs/reproduction.md
says why.
"""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.build import compose_inputs
from pipeline.calibrate import REFERENCE_DIR, TOLERANCES, read_targets

DIFFS = ("open", "locked", "plate", "vc", "vcp")
BIASING = DIFFS[1:]
SPEEDS_MPS = (15.0, 27.5, 28.0)


@pytest.fixture(scope="module")
def corners():
    """(diff, speed) -> the run of the defaults in the constant velocity corner."""
    return {(diff, speed): compose_inputs(f"diff={diff}", f"manoeuvre.speed_mps={speed}").simulate()
            for diff in DIFFS for speed in SPEEDS_MPS}


@pytest.fixture(scope="module")
def skidpans():
    """diff -> the run of the defaults on the skid pan."""
    return {diff: compose_inputs("manoeuvre=skidpan", f"diff={diff}").simulate()
            for diff in DIFFS}


def _times(corners, speed):
    return {diff: corners[diff, speed].summary.manoeuvre_time_s for diff in DIFFS}


@pytest.mark.parametrize(("speed", "margin_s"), [(27.5, 0.02), (28.0, 0.05)])
def test_open_differential_is_slowest_on_the_limit(corners, speed, margin_s):
    """Table 1: open is 0.028 s (27.5 m/s) and 0.058-0.072 s (28 m/s) slower than the rest."""
    times = _times(corners, speed)
    assert times["open"] - min(times[d] for d in BIASING) >= margin_s


def test_all_differentials_take_the_same_time_at_15_mps(corners):
    """Table 1: 13.240 s for every differential at 15 m/s (spread within 0.002 s)."""
    times = _times(corners, 15.0)
    assert max(times.values()) - min(times.values()) <= 0.002


def test_locked_needs_the_most_steer_at_15_mps(corners):
    """Sec. 4.2: at 15 m/s the locked differential needs the largest road wheel angle."""
    steer = {d: np.abs(corners[d, 15.0].channels["road_wheel_angle_rad"]).max() for d in DIFFS}
    assert max(steer, key=steer.get) == "locked"


@pytest.mark.parametrize(("speed", "diffs"), [(15.0, DIFFS), (27.5, BIASING)])
def test_path_is_held_within_the_papers_band_where_the_car_has_the_grip(corners, speed, diffs):
    """Sec. 3: the driver holds the path within 0.2 m (every car at 15 m/s, and the biasing
    differentials at 27.5 m/s; the open car runs out of front grip)."""
    for diff in diffs:
        assert np.abs(corners[diff, speed].channels["path_error_m"]).max() <= 0.2, diff


@pytest.mark.parametrize("diff", BIASING)
def test_differential_yaw_moment_reverses_after_turn_in_at_27_5_mps(corners, diff):
    """Sec. 4.2, Fig. 10c: the differential's yaw moment into the (right-hand) turn reverses
    from understeer (negative) to oversteer (positive) between 2.0 and 3.0 s."""
    ch = corners[diff, 27.5].channels
    time_s = ch["time_s"]
    turn_in = time_s < 3.0  # the bend starts at 2.2 s; the exit's moments come after 5 s
    into_turn_nm = -ch["diff_yaw_moment_nm"]
    most_understeer = int(np.argmin(np.where(turn_in, into_turn_nm, np.inf)))
    assert into_turn_nm[most_understeer] < 0.0
    reversal = most_understeer + int(np.argmax(into_turn_nm[most_understeer:] > 0.0))
    assert 2.0 <= time_s[reversal] <= 3.0


@pytest.mark.parametrize("diff", BIASING)
def test_turn_in_total_yaw_moment_at_27_5_mps(corners, diff):
    """Sec. 4.2, Fig. 10d: the total turn-in yaw moment exceeds 3 kN m (paper: over 4)."""
    ch = corners[diff, 27.5].channels
    turn_in = ch["time_s"] < 3.0
    assert (-ch["total_yaw_moment_nm"][turn_in]).max() >= 3000.0  # yaw < 0 in a right turn


def _steer_variation_deg(run, bend_start_m=60.0, bend_length_m=78.54):
    """Peak-to-peak road wheel angle from 1 s after turn-in to 1 s before the bend's end."""
    ch = run.channels
    t = ch["time_s"]
    start = t[np.argmax(ch["distance_m"] >= bend_start_m)] + 1.0
    end = t[np.argmax(ch["distance_m"] >= bend_start_m + bend_length_m)] - 1.0
    steer = np.degrees(ch["road_wheel_angle_rad"][(t >= start) & (t <= end)])
    return steer.max() - steer.min()


@pytest.mark.parametrize("diff", DIFFS)
def test_the_driver_holds_a_steady_steer_through_the_bend_at_15_mps(corners, diff):
    """The paper's driver follows the line without oscillating: within 0.2 deg."""
    assert _steer_variation_deg(corners[diff, 15.0]) <= 0.2


@pytest.mark.parametrize("diff", BIASING)
def test_the_driver_holds_a_steady_steer_through_the_bend_at_27_5_mps(corners, diff):
    """The biasing differentials' steer varies by at most 0.5 deg through the 27.5 m/s bend."""
    assert _steer_variation_deg(corners[diff, 27.5]) <= 0.5


def test_open_needs_the_most_steer_at_27_5_mps(corners):
    """Sec. 4.2, Fig. 10a: the open differential needs the largest road wheel angle."""
    steer = {d: np.abs(corners[d, 27.5].channels["road_wheel_angle_rad"]).max() for d in DIFFS}
    assert max(steer, key=steer.get) == "open"


@pytest.mark.xfail(strict=True, reason="5.5 deg: the open car holds its line on a loaded "
                   "inner front (docs/reproduction.md)")
def test_open_steers_almost_10_degrees_at_27_5_mps(corners):
    """Sec. 4.2: "almost 10 deg" of road wheel angle: 8-12 deg at its peak."""
    peak = np.degrees(np.abs(corners["open", 27.5].channels["road_wheel_angle_rad"]).max())
    assert 8.0 <= peak <= 12.0


@pytest.mark.parametrize(("diff", "limit_mps2"), [("open", 14.9), ("locked", 16.1)])
def test_skidpan_limits(skidpans, diff, limit_mps2):
    """Sec. 4.1: the skid pan limits, within 0.2 m/s^2."""
    assert skidpans[diff].summary.lateral_acceleration_limit_mps2 == pytest.approx(
        limit_mps2, abs=0.2)


@pytest.mark.parametrize("diff", ["plate", "vcp"])
def test_plate_and_vcp_lock_near_12_mps2_on_the_skidpan(skidpans, diff):
    """Sec. 4.1: the plate and VCP differentials lock the front wheels together at about
    12 m/s^2: between 11 and 13."""
    assert 11.0 <= skidpans[diff].summary.lock_lateral_acceleration_mps2 <= 13.0


@pytest.mark.xfail(strict=True, reason="20 of 30, the worst 3.4 bands out: the biasing cars' "
                   "27.5 m/s peaks 0.39-0.51 m/s^2 low, near the bend's steady V^2 / R, which "
                   "the paper's exceed only in a turn-in overshoot (docs/reproduction.md)")
def test_table1_cells_within_the_acceptance_band(corners):
    """Table 1: at least 24 of 30 cells within 0.010 s / 0.15 m/s^2 and every cell within
    0.03 s / 0.4 m/s^2."""
    residuals = [(getattr(corners[t.diff, t.speed_mps].summary, t.metric) - t.value)
                 / TOLERANCES[t.metric] for t in read_targets(REFERENCE_DIR / "paper_table1.csv")]
    assert len(residuals) == 30
    assert sum(abs(r) <= 1.0 for r in residuals) >= 24
    assert max(abs(r) for r in residuals) <= min(0.03 / 0.010, 0.4 / 0.15)


@pytest.mark.xfail(strict=True, reason="0.25 deg/g: the slick's degressive cornering stiffness "
                   "is the model's only source of understeer (docs/reproduction.md)")
def test_the_open_car_understeers_on_the_steady_circle():
    """ISO 4138 constant radius: a 60/40 front-drive racing saloon understeers a little in its
    linear range, 0.3-2.0 deg/g (a race car is set near neutral; road cars run 2-5 deg/g)."""
    summary = compose_inputs("manoeuvre=steady_circle", "diff=open").simulate().summary
    assert 0.3 <= summary.understeer_gradient_degpg <= 2.0
