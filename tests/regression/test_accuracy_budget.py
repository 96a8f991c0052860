"""The numerics' accuracy budget (pipeline/accuracy.py) on a sample of its cases: each run at
its configured step against the stored reference numbers of the same config at 0.25 ms.

Not a physics test: the reference is this car's own outputs, recomputed with
``python -m pipeline.accuracy --write`` after a change of physics or defaults (never after a
change of numerics, which this holds to the budget); ``python -m pipeline.accuracy`` prints
every case.
"""

from __future__ import annotations

import math

import pytest

from pipeline import accuracy

#: A case of each manoeuvre, where they differ those whose controllers act most: the
#: controlled clutch's split-friction time is the number nearest its budget, the open car's
#: Oschersleben lap the one with the most slip saturation (docs/benchmarks.md).
SAMPLE = ["corner vcp 27.5", "corner open 15", "liftoff open 12 0", "split_mu active",
          "braking open 0.3", "lap oschersleben open", "steady_circle vcp", "skidpan open"]


@pytest.fixture(scope="module")
def reference():
    return accuracy.load_reference()


def test_the_reference_is_of_every_case_at_the_fine_step(reference):
    assert reference["dt_s"] == accuracy.REFERENCE_DT_S
    assert set(reference["cases"]) == {c.name for c in accuracy.cases()}
    assert all(len(numbers) == len(accuracy.NUMBERS[c.manoeuvre])
               for c in accuracy.cases() for numbers in [reference["cases"][c.name]])


@pytest.mark.parametrize("name", SAMPLE)
def test_a_case_is_within_its_budget(reference, name):
    case = next(c for c in accuracy.cases() if c.name == name)
    judged = accuracy.judge(case, reference["cases"][name])
    assert not all(math.isnan(j.value) for j in judged)  # a run that finished
    assert [j.name for j in judged if not j.ok] == []


def test_the_budget():
    """1 ms for a time, 0.01 m/s^2 for a lateral limit, else 0.5 % with a floor of 0.002."""
    assert accuracy.allowed("lap_time_s", 97.0) == 1e-3
    assert accuracy.allowed("lateral_acceleration_limit_mps2", 15.0) == 0.01
    assert accuracy.allowed("liftoff_yaw_velocity_ratio", 1.04) == pytest.approx(0.0052)
    assert accuracy.allowed("liftoff_sideslip_change_rad", -0.005) == 0.002
