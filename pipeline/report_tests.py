"""The report's sections on the tests beyond the paper: lift-off in a turn (ISO 9816), split
friction and the steady-state circle (ISO 4138), from stored results only.

Each section is written when the study holds runs of its manoeuvre: its figures (PNG and
SVG), its table (CSV and Markdown) and an HTML part for ``report.html``. What the tests are
and what they show for this car: docs/standard_tests.md.
"""

from __future__ import annotations

import html
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from lsd_core.units import GRAVITY_MPS2, RPM_PER_RADPS
from pipeline.report import (
    DIFF_COLOURS,
    Study,
    _direction,
    _html_table,
    _legend,
    _pyplot,
    _save,
    figure_html,
    table_cells,
    write_table_files,
)

#: The liftoff level whose time histories the traces figure shows (m/s^2).
TRACE_LEVEL_MPS2 = 12.0


@dataclass(frozen=True)
class Section:
    """A written section: its files and its part of the HTML page."""

    paths: list[Path]
    html: str


def _ok_runs(study: Study, manoeuvre: str) -> pd.DataFrame:
    runs = study.runs
    return runs[(runs["manoeuvre"] == manoeuvre) & (runs["status"] == "ok")]


def _diffs(runs: pd.DataFrame) -> list[str]:
    """The differentials of ``runs``, the colour table's order first."""
    present = list(dict.fromkeys(runs["diff"]))
    return [d for d in DIFF_COLOURS if d in present] + [d for d in present
                                                        if d not in DIFF_COLOURS]


def _html(title: str, intro: str, table: pd.DataFrame, digits: dict[str, int],
          figures: dict[str, str], out: Path) -> str:
    parts = [f"<h2>{html.escape(title)}</h2><p>{html.escape(intro)}</p>",
             _html_table(list(table.columns), table_cells(table, digits))]
    parts += [figure_html(out, name, caption) for name, caption in figures.items()]
    return "\n".join(parts)


def liftoff_section(study: Study, out: Path) -> Section | None:
    """ISO 9816 plots (yaw-rate ratio and path deviation against the initial lateral
    acceleration) and the traces at :data:`TRACE_LEVEL_MPS2`."""
    runs = _ok_runs(study, "liftoff")
    if runs.empty:
        return None
    runs = runs.sort_values("initial_lateral_acceleration_mps2")
    plt = _pyplot()
    fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    for diff in _diffs(runs):
        rows = runs[runs["diff"] == diff]
        ay = rows["initial_lateral_acceleration_mps2"]
        ax_a.plot(ay, rows["liftoff_yaw_rate_ratio"], "o-", ms=3, color=DIFF_COLOURS.get(diff),
                  label=diff)
        ax_b.plot(ay, rows["liftoff_path_deviation_m"], "o-", ms=3, color=DIFF_COLOURS.get(diff),
                  label=diff)
    ax_a.axhline(1.0, color="0.5", lw=0.8)
    ax_b.axhline(0.0, color="0.5", lw=0.8)
    ax_a.set(xlabel="initial lateral acceleration (m/s^2)",
             ylabel="yaw rate at t0 + 1 s / yaw rate at t0",
             title="(a) yaw-rate ratio (> 1: tuck-in)")
    ax_b.set(xlabel="initial lateral acceleration (m/s^2)",
             ylabel="path deviation at t0 + 1 s (m, > 0 outwards)",
             title="(b) path deviation")
    for ax in (ax_a, ax_b):
        _legend(ax, fontsize=7)
    fig.suptitle("Lift-off in a turn, 40 m circle, ISO 9816 constant-radius method")
    paths = _save(fig, study, out, "liftoff_reaction")

    fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    level = runs[np.isclose(runs["initial_lateral_acceleration_mps2"], TRACE_LEVEL_MPS2,
                            atol=0.25)]
    for diff in _diffs(level):
        ts = study.series(level[level["diff"] == diff].iloc[0])
        sign = _direction(ts)
        r0 = float(np.interp(3.0, ts["time_s"], ts["yaw_rate_radps"]))
        ax_a.plot(ts["time_s"], ts["yaw_rate_radps"] / r0, color=DIFF_COLOURS.get(diff), label=diff)
        ax_b.plot(ts["time_s"], np.degrees(ts["road_wheel_angle_rad"] * sign),
                  color=DIFF_COLOURS.get(diff), label=diff)
    ax_a.set(xlabel="time (s)", ylabel="yaw rate / yaw rate at t0",
             title="(a) yaw rate (throttle released at t0 = 3 s)")
    ax_b.set(xlabel="time (s)", ylabel="road wheel angle (deg, into the turn)",
             title="(b) steer: driven on the circle, held from t0")
    for ax in (ax_a, ax_b):
        ax.axvline(3.0, color="0.5", lw=0.8)
        _legend(ax, fontsize=7)
    fig.suptitle(f"Lift-off at {TRACE_LEVEL_MPS2:g} m/s^2 initial lateral acceleration")
    paths += _save(fig, study, out, "liftoff_traces")

    table = runs[["diff", "initial_lateral_acceleration_mps2", "liftoff_yaw_rate_ratio",
                  "liftoff_sideslip_change_rad", "liftoff_path_deviation_m"]]
    digits = {"initial_lateral_acceleration_mps2": 2, "liftoff_yaw_rate_ratio": 3,
              "liftoff_sideslip_change_rad": 4, "liftoff_path_deviation_m": 3}
    paths += write_table_files(table, out, "liftoff", digits)
    return Section(paths, _html(
        "Lift-off in a turn (ISO 9816)",
        "Steady on a 40 m circle in second gear, the throttle released at t0 with the steering "
        "held; the reaction 1 s later. Sideslip change > 0: the rear steps out; path deviation "
        "> 0: the car runs wide.", table, digits,
        {"liftoff_reaction": "Yaw-rate ratio and path deviation 1 s after the release against "
                             "the initial lateral acceleration.",
         "liftoff_traces": f"Yaw rate and steer through the release at "
                           f"{TRACE_LEVEL_MPS2:g} m/s^2."}, out))


def split_mu_section(study: Study, out: Path) -> Section | None:
    """Speed and steer traces of the split-friction acceleration, and its table."""
    runs = _ok_runs(study, "split_mu")
    if runs.empty:
        return None
    plt = _pyplot()
    fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    for diff in _diffs(runs):
        ts = study.series(runs[runs["diff"] == diff].iloc[0])
        ax_a.plot(ts["time_s"], ts["speed_mps"], color=DIFF_COLOURS.get(diff), label=diff)
        ax_b.plot(ts["time_s"], np.degrees(ts["road_wheel_angle_rad"]),
                  color=DIFF_COLOURS.get(diff), label=diff)
    ax_a.set(xlabel="time (s)", ylabel="speed (m/s)", title="(a) speed")
    ax_b.set(xlabel="time (s)", ylabel="road wheel angle (deg, > 0 left)",
             title="(b) steering correction (the left wheels on the low side)")
    for ax in (ax_a, ax_b):
        _legend(ax, fontsize=7)
    fig.suptitle("Split-friction acceleration over 100 m from 5 m/s")
    paths = _save(fig, study, out, "split_mu")
    table = runs[["diff", "manoeuvre_time_s", "max_steer_correction_rad",
                  "max_yaw_rate_radps"]].sort_values("manoeuvre_time_s")
    digits = {"manoeuvre_time_s": 3, "max_steer_correction_rad": 4, "max_yaw_rate_radps": 4}
    paths += write_table_files(table, out, "split_mu", digits)
    return Section(paths, _html(
        "Split-friction acceleration",
        "The left wheels on a surface of 0.3 of the tyre's friction, full throttle but for the "
        "slip saturation, the driver holding the lane.", table, digits,
        {"split_mu": "Speed and steering correction against time."}, out))


def steady_circle_section(study: Study, out: Path) -> Section | None:
    """Steer, sideslip and front wheel speed difference against lateral acceleration."""
    runs = _ok_runs(study, "steady_circle")
    if runs.empty:
        return None
    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(13, 4), constrained_layout=True)
    for diff in _diffs(runs):
        ts = study.series(runs[runs["diff"] == diff].iloc[0])
        ts = ts[ts["time_s"] >= 2.0]
        sign = _direction(ts)
        ay = ts["lateral_acceleration_mps2"] * sign
        axes[0].plot(ay, np.degrees(ts["road_wheel_angle_rad"] * sign),
                     color=DIFF_COLOURS.get(diff), label=diff)
        axes[1].plot(ay, np.degrees(ts["sideslip_rad"] * sign), color=DIFF_COLOURS.get(diff),
                     label=diff)
        dw = (ts["wheel_speed_fl_radps"] - ts["wheel_speed_fr_radps"]) * -sign
        axes[2].plot(ay, dw * RPM_PER_RADPS, color=DIFF_COLOURS.get(diff), label=diff)
    labels = (("road wheel angle (deg)", "(a) steer"),
              ("sideslip (deg, > 0 nose out)", "(b) body sideslip"),
              ("outer - inner front wheel speed (rpm)", "(c) front wheel speed difference"))
    for ax, (ylabel, title) in zip(axes, labels, strict=True):
        ax.set(xlabel="lateral acceleration (m/s^2)", ylabel=ylabel, title=title)
        ax.set_xlim(left=0.0)
        _legend(ax, fontsize=7)
    fig.suptitle("Steady-state circular driving, 40 m radius, ISO 4138 constant radius")
    paths = _save(fig, study, out, "steady_circle")
    table = runs[["diff", "understeer_gradient_degpg", "lateral_acceleration_limit_mps2"]]
    digits = {"understeer_gradient_degpg": 3, "lateral_acceleration_limit_mps2": 2}
    paths += write_table_files(table, out, "steady_circle", digits)
    return Section(paths, _html(
        "Steady-state circular driving (ISO 4138)",
        f"Speed raised at 0.1 m/s^2 on a 40 m circle; the understeer gradient is the slope of "
        f"the road wheel angle against lateral acceleration over 1-4 m/s^2 (deg per "
        f"{GRAVITY_MPS2:g} m/s^2).", table, digits,
        {"steady_circle": "Steer, sideslip and front wheel speed difference against lateral "
                          "acceleration."}, out))


SECTIONS: tuple[Callable[[Study, Path], Section | None], ...] = (
    liftoff_section, split_mu_section, steady_circle_section)


def write_sections(study: Study, out: Path) -> list[Section]:
    """Every section whose manoeuvre the study holds."""
    return [s for s in (section(study, out) for section in SECTIONS) if s is not None]

