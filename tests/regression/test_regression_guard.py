"""Regression guard on the calibrated defaults: the paper study's key results.

Not a physics test: it pins this car's own outputs, so it catches a change of results, not a
wrong equation (the tests one folder up check the physics independently, and
tests/mutations.py leaves this folder out when it counts which tests catch a bug).

Tolerances: all values are our own results (the calibrated car of docs/reproduction.md),
pinned to 1 ms and 0.02 m/s^2: 50 times the step-convergence error (0.02 ms, 1e-4 m/s^2), so
numerics pass and any change of physics or defaults of a part in 1,000 fails. When a change is
intended: rerun `python -m pipeline.calibrate --write`, then `make run`, update these numbers
and docs/reproduction.md together.
"""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.build import compose_inputs

#: (diff, speed) -> (manoeuvre time s, peak lateral acceleration m/s^2) of the defaults
CORNER = {("open", 27.5): (7.2424, 15.221), ("locked", 27.5): (7.2210, 15.349),
          ("vcp", 27.5): (7.2209, 15.237), ("open", 15.0): (13.2356, 4.513),
          ("open", 28.0): (7.1561, 15.519), ("locked", 28.0): (7.0938, 15.804)}
#: diff -> skid pan lateral acceleration limit (m/s^2) of the defaults
SKIDPAN = {"open": 14.781, "locked": 16.132}


@pytest.mark.parametrize("diff", sorted(SKIDPAN))
def test_skidpan_limits_of_the_defaults(diff):
    summary = compose_inputs("manoeuvre=skidpan", f"diff={diff}").simulate().summary
    assert summary.status == "ok"
    assert summary.lateral_acceleration_limit_mps2 == pytest.approx(SKIDPAN[diff], abs=0.02)


@pytest.mark.parametrize(("diff", "speed"), sorted(CORNER))
def test_corner_results_of_the_defaults(diff, speed):
    summary = compose_inputs(f"diff={diff}", f"manoeuvre.speed_mps={speed}").simulate().summary
    time_s, peak_mps2 = CORNER[diff, speed]
    assert summary.manoeuvre_time_s == pytest.approx(time_s, abs=1e-3)
    assert summary.peak_lateral_acceleration_mps2 == pytest.approx(peak_mps2, abs=0.02)


@pytest.mark.parametrize(("overrides", "bites"), [
    (("diff=open", "manoeuvre.speed_mps=28"), True),
    (("diff=open", "manoeuvre.speed_mps=27.5"), True),
    (("diff=open", "manoeuvre=skidpan"), True),
    (("diff=locked", "manoeuvre.speed_mps=28"), False),
    (("diff=vcp", "manoeuvre.speed_mps=27.5"), False),
    (("diff=open", "manoeuvre.speed_mps=15"), False),
    (("diff=locked", "manoeuvre=skidpan"), False)])
def test_throttle_saturation_bites_where_the_paper_says(overrides, bites):
    """[PAPER] Sec. 4: the slip saturation cuts the open car's throttle in the 27.5 and 28 m/s
    corner (by more than 1 % of it: at 27.5 m/s at most 4 %, through a fifth of the run) and
    on the skid pan well before its limit (0.9 m/s^2 before the limit it sustains); the
    locking differentials do not need it below their limit (no cut at all in the corner; the
    locked car's nearly unloaded inner front spins only at the skid pan's limit, within
    0.1 m/s^2 of it)."""
    run = compose_inputs(*overrides).simulate()
    cut = run.channels["throttle_cut"]
    if "manoeuvre=skidpan" in overrides:
        first = abs(run.channels["lateral_acceleration_mps2"][np.argmax(cut > 0.1)]) \
            if cut.max() > 0.1 else np.inf
        limit = run.summary.lateral_acceleration_limit_mps2
        assert (first < limit - 0.5) == bites
        assert bites or first >= limit - 0.1
    else:
        assert (cut.max() > 0.01) == bites
