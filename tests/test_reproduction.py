"""The paper's constant-velocity-corner findings on the calibrated defaults (issue 14).

Each test states one finding of [PAPER] Sec. 4 and Table 1 and checks it on this car, with
the acceptance band of issue 14. Unlike ``tests/regression/`` (which pins this car's own
numbers), these compare with the paper: they fail when a change of physics or defaults loses
a finding that the calibrated car reproduces. The findings it does not reproduce are listed,
with the numbers, in docs/reproduction.md.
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
def test_turn_in_yaw_moments_at_27_5_mps(corners, diff):
    """Sec. 4.2, Fig. 10: the total turn-in yaw moment exceeds 3 kN m, and the differential's
    yaw moment into the (right-hand) turn reverses from understeer (negative) to oversteer
    (positive) between 2.0 and 3.0 s."""
    ch = corners[diff, 27.5].channels
    time_s = ch["time_s"]
    turn_in = time_s < 3.0  # the bend starts at 2.2 s; the exit's moments come after 5 s
    assert (-ch["total_yaw_moment_nm"][turn_in]).max() >= 3000.0  # yaw < 0 in a right turn
    into_turn_nm = -ch["diff_yaw_moment_nm"]
    most_understeer = int(np.argmin(np.where(turn_in, into_turn_nm, np.inf)))
    assert into_turn_nm[most_understeer] < 0.0
    reversal = most_understeer + int(np.argmax(into_turn_nm[most_understeer:] > 0.0))
    assert 2.0 <= time_s[reversal] <= 3.0


def test_table1_cells_within_the_acceptance_band(corners):
    """Table 1: at least 24 of 30 cells within 0.010 s / 0.15 m/s^2 and every cell within
    0.03 s / 0.4 m/s^2 (issue 14)."""
    residuals = [(getattr(corners[t.diff, t.speed_mps].summary, t.metric) - t.value)
                 / TOLERANCES[t.metric] for t in read_targets(REFERENCE_DIR / "paper_table1.csv")]
    assert len(residuals) == 30
    assert sum(abs(r) <= 1.0 for r in residuals) >= 24
    assert max(abs(r) for r in residuals) <= min(0.03 / 0.010, 0.4 / 0.15)
