"""The report's sections on the tests beyond the paper: lift-off in a turn (ISO 9816), split
friction, the steady-state circle (ISO 4138) and the flying lap (:mod:`pipeline.report.lap`),
from stored results only.

Each section is written when the study holds runs of its manoeuvre: its figures (PNG and
SVG), its table (CSV and Markdown) and an HTML part for ``report.html``. What the tests are
and what they show for this car: docs/standard_tests.md.
"""

from __future__ import annotations

import html
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd

from lsd_core.manoeuvres.liftoff import PowerOffReaction, power_off_reaction
from lsd_core.manoeuvres.steady_circle import SteadyStateGradients
from lsd_core.units import GRAVITY_MPS2, RPM_PER_RADPS
from pipeline.job.row import Status
from pipeline.report.kit import (
    DIFF_COLOURS,
    Section,
    diffs_in_order,
    direction,
    figure_html,
    html_table,
    legend,
    number_label,
    pyplot,
    save,
    table_cells,
    write_table_files,
)
from pipeline.report.lap import lap_section
from pipeline.results import Study

#: The liftoff level whose time histories the traces figure shows (m/s^2).
TRACE_LEVEL_MPS2 = 12.0


def _ok_runs(study: Study, manoeuvre: str) -> pd.DataFrame:
    runs = study.runs
    return runs[(runs["manoeuvre"] == manoeuvre) & (runs["status"] == Status.OK)]


def _html(title: str, intro: str, table: pd.DataFrame, digits: dict[str, int],
          figures: dict[str, str], out: Path) -> str:
    parts = [f"<h2>{html.escape(title)}</h2><p>{html.escape(intro)}</p>",
             html_table(list(table.columns), table_cells(table, digits))]
    parts += [figure_html(out, name, caption) for name, caption in figures.items()]
    return "\n".join(parts)


#: ISO 9816's characteristic values (Annex B's and the path deviation), as summary numbers.
LIFTOFF_VALUES = tuple(f"liftoff_{name}" for name in PowerOffReaction._fields)


def _liftoff_gears(runs: pd.DataFrame) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The runs in clause 8.2's gear (the lowest run at each differential and level) and the
    second runs clause 8.2 asks for: a higher gear at a level whose next level's rule gear
    is higher."""
    level = runs["initial_lateral_acceleration_mps2"].round(1)
    rule_gear = runs.groupby([runs["diff"], level])["liftoff_gear"].transform("min")
    rule = runs[runs["liftoff_gear"] == rule_gear]
    both = []
    for _, rows in rule.groupby("diff"):
        rows = rows.sort_values("initial_lateral_acceleration_mps2")
        changes = rows["liftoff_gear"].diff().shift(-1) > 0
        both += [(row["diff"], round(row["initial_lateral_acceleration_mps2"], 1))
                 for _, row in rows[changes].iterrows()]
    upper = runs[(runs["liftoff_gear"] > rule_gear)
                 & pd.Series(list(zip(runs["diff"], level, strict=True)),
                             index=runs.index).isin(both)]
    return rule, upper


def reaction_at(study: Study, runs: pd.DataFrame, response_s: float) -> pd.DataFrame:
    """Annex B's values of ``runs`` at tn = t0 + ``response_s``, from their stored time
    series and manoeuvre config (the summary holds only the first response time)."""
    values = []
    for _, row in runs.iterrows():
        config = study.provenance(row)["config"]
        man = config["manoeuvre"]
        reaction = power_off_reaction(
            {k: v.to_numpy() for k, v in study.series(row).items()}, man["hold_time_s"],
            response_s, man["observation_period_s"], man["direction"])
        values.append({f"liftoff_{k}": v for k, v in reaction._asdict().items()})
    return runs.assign(**pd.DataFrame(values, index=runs.index))


def _response_times(study: Study, runs: pd.DataFrame) -> list[float]:
    """Every response time the runs' configs ask for, the first (the summary's) first."""
    times: dict[float, None] = {}
    for _, row in runs.iterrows():
        config = study.provenance(row)["config"]
        times.update(dict.fromkeys(config["manoeuvre"]["response_times_s"]))
    return list(times)


def _liftoff_figure(study: Study, runs: pd.DataFrame, out: Path, name: str,
                    response_s: float) -> list[Path]:
    """The standard's plots: each characteristic value against the initial lateral
    acceleration, one line per differential in clause 8.2's gear, open markers for the
    level before a gear change in the gear above."""
    rule, upper = _liftoff_gears(runs)
    plt = pyplot()
    fig, axes = plt.subplots(2, 4, figsize=(16, 7.5), constrained_layout=True)
    for ax, column in zip(axes.flat, LIFTOFF_VALUES, strict=True):
        label, factor = number_label(column)
        for diff in diffs_in_order(rule):
            colour = DIFF_COLOURS.get(diff)
            rows = rule[rule["diff"] == diff].sort_values("initial_lateral_acceleration_mps2")
            ax.plot(rows["initial_lateral_acceleration_mps2"], rows[column] * factor, "o-",
                    ms=3, color=colour, label=diff)
            extra = upper[upper["diff"] == diff]
            ax.plot(extra["initial_lateral_acceleration_mps2"], extra[column] * factor, "o",
                    ms=6, mfc="none", color=colour)
        ax.set(xlabel="initial lateral acceleration a_Y,0 (m/s^2)", title=label)
        ax.grid(alpha=0.3)
    legend(axes.flat[0], fontsize=7)
    fig.suptitle(f"Lift-off in a turn, ISO 9816 constant radius: tn = t0 + {response_s:g} s "
                 "(open markers: the level before a gear change, in the gear above)")
    return save(fig, study, out, name)


def liftoff_section(study: Study, out: Path) -> Section | None:
    """ISO 9816's plots (Annex B's values against the initial lateral acceleration) at each
    response time the runs ask for, the traces at :data:`TRACE_LEVEL_MPS2` and the table."""
    runs = _ok_runs(study, "liftoff")
    if runs.empty:
        return None
    runs = runs.sort_values("initial_lateral_acceleration_mps2")
    times = _response_times(study, runs)
    paths, figures = [], {}
    for i, response_s in enumerate(times):
        name = "liftoff_reaction" if i == 0 else f"liftoff_reaction_{response_s:g}s"
        frame = runs if i == 0 else reaction_at(study, runs, response_s)
        paths += _liftoff_figure(study, frame, out, name, response_s)
        figures[name] = (f"Annex B's characteristic values {response_s:g} s after the release "
                         "against the initial lateral acceleration.")
    plt = pyplot()
    fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    rule, _ = _liftoff_gears(runs)
    level = rule[np.isclose(rule["initial_lateral_acceleration_mps2"], TRACE_LEVEL_MPS2,
                            atol=0.25)]
    for diff in diffs_in_order(level):
        ts = study.series(level[level["diff"] == diff].iloc[0])
        sign = direction(ts)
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
        legend(ax, fontsize=7)
    fig.suptitle(f"Lift-off at {TRACE_LEVEL_MPS2:g} m/s^2 initial lateral acceleration")
    paths += save(fig, study, out, "liftoff_traces")
    figures["liftoff_traces"] = (f"Yaw rate and steer through the release at "
                                 f"{TRACE_LEVEL_MPS2:g} m/s^2, in clause 8.2's gear.")

    columns = ["diff", "initial_lateral_acceleration_mps2", "liftoff_gear",
               "liftoff_engine_speed_radps", *LIFTOFF_VALUES]
    table = runs[columns].sort_values(["diff", "initial_lateral_acceleration_mps2",
                                       "liftoff_gear"])
    digits = {"initial_lateral_acceleration_mps2": 2, "liftoff_gear": 0,
              "liftoff_engine_speed_radps": 1, **dict.fromkeys(LIFTOFF_VALUES, 4)}
    paths += write_table_files(table, out, "liftoff", digits)
    return Section(paths, _html(
        "Lift-off in a turn (ISO 9816)",
        "Steady on a 40 m circle in the gear of clause 8.2 (the lowest but first that keeps "
        "the engine at most 80 % of its maximum-power speed), the throttle released at t0 "
        "with the steering and gear held; Annex B's characteristic values at tn, against the "
        "reference motion (the initial circle at the actual speed). Sideslip > 0: the body "
        "points into the turn (the rear out); yaw angle difference and yaw velocity ratio "
        "above 0 and 1: tuck-in; path deviation > 0: the car runs wide.", table, digits,
        figures, out))


def split_mu_section(study: Study, out: Path) -> Section | None:
    """Speed and steer traces of the split-friction acceleration, and its table."""
    runs = _ok_runs(study, "split_mu")
    if runs.empty:
        return None
    plt = pyplot()
    fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    for diff in diffs_in_order(runs):
        ts = study.series(runs[runs["diff"] == diff].iloc[0])
        ax_a.plot(ts["time_s"], ts["speed_mps"], color=DIFF_COLOURS.get(diff), label=diff)
        ax_b.plot(ts["time_s"], np.degrees(ts["road_wheel_angle_rad"]),
                  color=DIFF_COLOURS.get(diff), label=diff)
    ax_a.set(xlabel="time (s)", ylabel="speed (m/s)", title="(a) speed")
    ax_b.set(xlabel="time (s)", ylabel="road wheel angle (deg, > 0 left)",
             title="(b) steering correction (the left wheels on the low side)")
    for ax in (ax_a, ax_b):
        legend(ax, fontsize=7)
    fig.suptitle("Split-friction acceleration over 100 m from 5 m/s")
    paths = save(fig, study, out, "split_mu")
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
    plt = pyplot()
    fig, axes = plt.subplots(1, 4, figsize=(17, 4), constrained_layout=True)
    for diff in diffs_in_order(runs):
        ts = study.series(runs[runs["diff"] == diff].iloc[0])
        ts = ts[ts["time_s"] >= 2.0]
        sign = direction(ts)
        ay = ts["lateral_acceleration_mps2"] * sign
        axes[0].plot(ay, np.degrees(ts["road_wheel_angle_rad"] * sign),
                     color=DIFF_COLOURS.get(diff), label=diff)
        axes[1].plot(ay, np.degrees(ts["sideslip_rad"] * sign), color=DIFF_COLOURS.get(diff),
                     label=diff)
        axes[2].plot(ay, np.degrees(ts["roll_rad"] * sign), color=DIFF_COLOURS.get(diff),
                     label=diff)
        dw = (ts["wheel_speed_fl_radps"] - ts["wheel_speed_fr_radps"]) * -sign
        axes[3].plot(ay, dw * RPM_PER_RADPS, color=DIFF_COLOURS.get(diff), label=diff)
    labels = (("road wheel angle (deg)", "(a) steer"),
              ("sideslip (deg, > 0 nose out)", "(b) body sideslip"),
              ("roll angle (deg, > 0 out of the turn)", "(c) body roll"),
              ("outer - inner front wheel speed (rpm)", "(d) front wheel speed difference"))
    for ax, (ylabel, title) in zip(axes, labels, strict=True):
        ax.set(xlabel="lateral acceleration (m/s^2)", ylabel=ylabel, title=title)
        ax.set_xlim(left=0.0)
        legend(ax, fontsize=7)
    fig.suptitle("Steady-state circular driving, 40 m radius, ISO 4138 constant radius")
    paths = save(fig, study, out, "steady_circle")
    values = [*SteadyStateGradients._fields, "lateral_acceleration_limit_mps2"]
    table = runs[["diff", *values]]
    digits = dict.fromkeys(values, 3)
    paths += write_table_files(table, out, "steady_circle", digits)
    return Section(paths, _html(
        "Steady-state circular driving (ISO 4138)",
        f"Speed raised at 0.1 m/s^2 on a 40 m circle. ISO 4138's steady-state values are the "
        f"slopes against lateral acceleration over 1-4 m/s^2 (deg per {GRAVITY_MPS2:g} m/s^2, "
        f"a left turn's signs) of the road wheel angle (the understeer gradient), the body "
        f"sideslip and the roll angle, and the characteristic speed of an understeering car "
        f"(the critical speed of an oversteering one) from the steer line.", table, digits,
        {"steady_circle": "Steer, sideslip, roll and front wheel speed difference against "
                          "lateral acceleration."}, out))


#: Each standard test's section, by its manoeuvre.
SECTIONS: dict[str, Callable[[Study, Path], Section | None]] = {
    "liftoff": liftoff_section, "split_mu": split_mu_section,
    "steady_circle": steady_circle_section, "lap": lap_section}


def write_sections(study: Study, out: Path) -> list[Section]:
    """Every section whose manoeuvre the study holds."""
    return [s for s in (section(study, out) for section in SECTIONS.values()) if s is not None]

