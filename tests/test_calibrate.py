"""Calibration: parsing, config edits and a round trip (targets made by the simulator)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from pipeline import calibrate
from pipeline.build import CONF_DIR, compose_config

#: The grip level, identifiable from the two skid pan limits (both rise with it). The front roll
#: share is not, once the inner rear wheel lifts: the limits then vary by < 0.3 m/s^2 and not
#: monotonically over 0.4-0.7, so the corner targets are what fit it (docs/reproduction.md).
ROUND_TRIP = {"tyre.scaling.LMUY": 1.50}


def test_parameter_parse_and_its_errors():
    p = calibrate.Parameter.parse("tyre.scaling.LMUY:1.3:1.5")
    assert (p.key, p.lower, p.upper) == ("tyre.scaling.LMUY", 1.3, 1.5)
    for bad in ("tyre.scaling.LMUY", "tyre.scaling.LMUY:a:2", "k:2:1"):
        with pytest.raises(ValueError, match=rf"--param={bad}: must be KEY:LO:HI"):
            calibrate.Parameter.parse(bad)


def test_fitted_parameters_stay_inside_their_priors():
    """Every default parameter has a prior; bounds outside it are one clear line; a value at
    a bound is named."""
    assert {p.split(":")[0] for p in calibrate.DEFAULT_PARAMS} == set(calibrate.PRIORS)
    for text in calibrate.DEFAULT_PARAMS:
        calibrate.Parameter.parse(text)  # the defaults are the priors themselves
    with pytest.raises(ValueError, match=r"--param=vehicle.roll_stiffness_front_fraction:0.3:"
                                         r"0.6: the bounds must lie within the prior .* 0.35 "):
        calibrate.Parameter.parse("vehicle.roll_stiffness_front_fraction:0.3:0.6")
    p = calibrate.Parameter.parse("vehicle.roll_stiffness_front_fraction:0.4:0.5")
    assert (p.bound_reached(0.4), p.bound_reached(0.5), p.bound_reached(0.45)) == (
        "lower", "upper", "")


def test_edited_text_replaces_only_the_value():
    text = "scaling:\n  LMUX: 1.15   # longitudinal\n  LMUY: 1.45   # lateral, keep me\n"
    new = calibrate.edited_text(text, "tyre.scaling.LMUY", 1.5234, Path("slick.yaml"))
    assert new == "scaling:\n  LMUX: 1.15   # longitudinal\n  LMUY: 1.523  # lateral, keep me\n"
    assert calibrate.edited_text("a: 1\n", "x.a", 2.0, Path("x.yaml")) == "a: 2.000\n"
    with pytest.raises(ValueError, match=r"tyre.scaling.LMUZ: expected one 'LMUZ:' line in "
                                         r"slick.yaml, found 0"):
        calibrate.edited_text(text, "tyre.scaling.LMUZ", 1.0, Path("slick.yaml"))


def test_targets_are_read_from_the_reference_csvs(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text("# comment\ndiff,lateral_acceleration_limit_mps2\nopen,14.0\nvc,15.5\n")
    targets = calibrate.read_targets(path)
    assert {t.diff: t.value for t in targets} == {"open": 14.0, "vc": 15.5}
    assert {t.manoeuvre for t in targets} == {"skidpan"}
    paper = {(t.diff, t.metric): t.value for t in calibrate.read_targets(calibrate.REFERENCE)}
    assert paper == {("open", "lateral_acceleration_limit_mps2"): 14.9,
                     ("locked", "lateral_acceleration_limit_mps2"): 16.1,
                     ("plate", "lock_lateral_acceleration_mps2"): 12.0,
                     ("vcp", "lock_lateral_acceleration_mps2"): 12.0}  # empty cells: none
    table1 = calibrate.read_targets(calibrate.REFERENCES[1])
    assert len(table1) == 30 and {t.speed_mps for t in table1} == {15.0, 27.5, 28.0}
    cell = next(t for t in table1 if t.diff == "vcp" and t.speed_mps == 28.0
                and t.metric == "manoeuvre_time_s")
    assert cell.run == ("manoeuvre=corner", "diff=vcp", "manoeuvre.speed_mps=28.0")
    assert cell.in_set("corner@28") and not cell.in_set("corner@27.5")
    assert not cell.in_set("skidpan")
    bad = tmp_path / "bad.csv"
    bad.write_text("a,b\n1,2\n")
    with pytest.raises(ValueError, match=r"--targets .*bad.csv: needs the columns"):
        calibrate.read_targets(bad)


OPEN_LIMIT = calibrate.Target("skidpan", "open", math.nan, "lateral_acceleration_limit_mps2",
                              14.0)


def test_start_outside_the_bounds_is_one_clear_error():
    with pytest.raises(ValueError, match=r"tyre.scaling.LMUY=.*must be between 3.0 and 4.0"):
        calibrate.calibrate([calibrate.Parameter("tyre.scaling.LMUY", 3.0, 4.0)],
                            [OPEN_LIMIT], ("skidpan",))
    with pytest.raises(ValueError, match=r"--train corner@28: selects none of the targets"):
        calibrate.calibrate([calibrate.Parameter("tyre.scaling.LMUY", 1.0, 2.0)],
                            [OPEN_LIMIT], ("corner@28",))


def test_a_key_missing_from_the_config_is_one_clear_error():
    with pytest.raises(ValueError, match=r"--param tyre.scaling.LYKA: not a number in the "
                                         r"composed config \(None\); set a start value, e.g. "
                                         r"with the override \+tyre.scaling.LYKA=1.0"):
        calibrate.calibrate([calibrate.Parameter("tyre.scaling.LYKA", 0.5, 2.0)],
                            [OPEN_LIMIT], ("skidpan",))


def test_round_trip_recovers_the_parameters_that_made_the_targets():
    """Targets simulated at known values; the fit from the defaults must find those values.
    A corner target is held out: it is reported with the fitted values, not fitted."""
    made = {d: calibrate.simulated_summary(compose_config("manoeuvre=skidpan", f"diff={d}"),
                                           ROUND_TRIP)["lateral_acceleration_limit_mps2"]
            for d in ("open", "locked")}
    targets = [calibrate.Target("skidpan", d, math.nan, "lateral_acceleration_limit_mps2", v)
               for d, v in made.items()]
    held = calibrate.Target("corner", "open", 15.0, "manoeuvre_time_s", 13.24)
    params = [calibrate.Parameter.parse("tyre.scaling.LMUY:1.25:1.55")]
    result, rows = calibrate.calibrate(params, [*targets, held], ("skidpan",))
    for key, value in zip(result.keys, result.fitted, strict=True):
        assert value == pytest.approx(ROUND_TRIP[key], abs=0.005), key
    assert all(abs(r["residual"]) < 0.02 and r["within"] for r in result.training)
    assert [r["label"] for r in result.held_out] == [held.label]
    assert result.held_out[0]["simulated"] == pytest.approx(13.23, abs=0.02)
    assert {row["target"] for row in rows} >= {t.label for t in targets}
    assert rows[-1]["evaluation"] + 1 == result.evaluations


def test_a_failed_skidpan_is_one_clear_error():
    base = compose_config("manoeuvre=skidpan", "diff=open")
    with pytest.raises(ValueError, match=r"skidpan \(open\) failed at .*narrow the --param"):
        calibrate.simulated_summary(base, {"manoeuvre.laps": 0.5})  # circle ends first


def test_config_diff_names_the_files_and_changes_nothing_without_write():
    before = (CONF_DIR / "tyre" / "slick.yaml").read_text()
    result = calibrate.Calibration(
        keys=["tyre.scaling.LMUY"], start=[1.0], fitted=[1.234], training=[], held_out=[],
        evaluations=0, optimizer_status="", at_bound={})
    diff = calibrate.config_diff(result, write=False)
    assert "b/conf/tyre/slick.yaml" in diff and "+  LMUY: 1.234  # [CAL]" in diff
    assert (CONF_DIR / "tyre" / "slick.yaml").read_text() == before
