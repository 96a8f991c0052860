"""The report's section on flying laps (``manoeuvre=lap``), one per circuit, from stored results
only: the lap and sector table; the time to the reference differential (open, where the study
has it) along the lap, the plot a race engineer reads first; speed against distance; a track
map of where each differential gains; and the gain corner by corner, split into the entry
(braking and turn-in, to the apex) and the exit.

Corners are found from the reference run's stored path: its curvature a_y / v^2, smoothed over
``SMOOTHING_M``, tighter than ``CORNER_RADIUS_M`` over at least ``MIN_CORNER_M``. Each corner's
stretch runs from the reference's greatest speed before it (where its braking starts) through
its apex to its greatest speed after it, so a straight's time goes to the exit it follows.
"""

from __future__ import annotations

import html
import re
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pandas as pd

from pipeline.job.row import Status
from pipeline.report.kit import (
    DIFF_COLOURS,
    Section,
    diffs_in_order,
    figure_html,
    html_table,
    legend,
    pyplot,
    save,
    table_cells,
    write_table_files,
)
from pipeline.results import Study

#: The lap's distance grid (m) on which runs are compared.
GRID_M = 1.0
#: A bend of a smaller radius than this (m) is a corner ...
CORNER_RADIUS_M = 250.0
#: ... over at least this length (m), its curvature smoothed over this window (m).
MIN_CORNER_M = 15.0
SMOOTHING_M = 25.0
#: The track map's stretches (m): each is coloured by the differential that gains most on it.
MAP_STRETCH_M = 50.0
#: A gain on a stretch smaller than this (s) is no gain (the map leaves it grey).
MAP_GAIN_S = 0.002
REFERENCE_DIFF = "open"


class Corner(NamedTuple):
    """A corner of the lap: its number, where its stretch starts, its apex and where its
    stretch ends (m from the line), and its least radius (m)."""

    number: int
    start_m: float
    apex_m: float
    end_m: float
    radius_m: float


class LapRun(NamedTuple):
    """One stored lap on the lap's distance grid: the time since the line, speed, position and
    curvature at each point."""

    diff: str
    time_s: np.ndarray
    speed_mps: np.ndarray
    target_mps: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    curvature_1pm: np.ndarray


def circuit_name(study: Study, row: pd.Series) -> str:
    """The circuit of a stored lap: its track file's name without ``_track.csv`` (the files'
    names start ``lap_<it>``)."""
    track = study.provenance(row)["config"]["manoeuvre"]["track_csv"]
    return Path(track).name.removesuffix(".csv").removesuffix("_track")


def _title(name: str) -> str:
    """A circuit's name with its words apart (``BrandsHatch``: Brands Hatch)."""
    return re.sub(r"(?<=[a-z])(?=[A-Z])", " ", name)


def on_grid(study: Study, row: pd.Series) -> LapRun:
    """A stored lap's channels at every ``GRID_M`` of the lap (distance from the line; the
    logged distance's running maximum, so the projection's jitter cannot step back)."""
    ts = study.series(row)
    lap_m = np.maximum.accumulate(ts["distance_m"].to_numpy() - row["lap_line_distance_m"])
    grid = np.arange(0.0, row["lap_length_m"] + GRID_M / 2, GRID_M)

    def at(name: str) -> np.ndarray:
        return np.interp(grid, lap_m, ts[name].to_numpy())

    speed = at("speed_mps")
    curvature = at("lateral_acceleration_mps2") / np.maximum(speed, 1.0) ** 2
    return LapRun(row["diff"], at("time_s") - at("time_s")[0], speed, at("target_speed_mps"),
                  at("x_m"), at("y_m"), curvature)


def find_corners(curvature_1pm: np.ndarray, speed_mps: np.ndarray) -> list[Corner]:
    """The corners of a lap from its curvature and speed on the grid (module docstring)."""
    window = max(int(SMOOTHING_M / GRID_M), 1)
    smooth = np.convolve(np.abs(curvature_1pm), np.ones(window) / window, mode="same")
    tight = smooth > 1.0 / CORNER_RADIUS_M
    edges = np.flatnonzero(np.diff(np.r_[0, tight.astype(int), 0]))
    bends = [(a, b) for a, b in zip(edges[::2], edges[1::2], strict=True)
             if (b - a) * GRID_M >= MIN_CORNER_M]
    apexes = [a + int(np.argmax(smooth[a:b])) for a, b in bends]
    bounds = [0, *(apexes[k] + int(np.argmax(speed_mps[apexes[k]:apexes[k + 1]]))
                   for k in range(len(apexes) - 1)), len(curvature_1pm) - 1]
    return [Corner(k + 1, bounds[k] * GRID_M, apex * GRID_M, bounds[k + 1] * GRID_M,
                   1.0 / smooth[apex]) for k, apex in enumerate(apexes)]


def corner_gains(runs: list[LapRun], reference: LapRun, corners: list[Corner]) -> pd.DataFrame:
    """Each differential's time against the reference (s, < 0: quicker) on each corner's
    entry (its stretch's start to the apex) and exit (the apex to its stretch's end)."""
    rows = []
    delta = {run.diff: run.time_s - reference.time_s for run in runs}
    for corner in corners:
        a, apex, b = (round(v / GRID_M) for v in (corner.start_m, corner.apex_m,
                                                        corner.end_m))
        for diff, d in delta.items():
            rows.append({"corner": corner.number, "apex_m": corner.apex_m,
                         "radius_m": corner.radius_m,
                         "apex_speed_mps": reference.speed_mps[apex], "diff": diff,
                         "entry_gain_s": d[apex] - d[a], "exit_gain_s": d[b] - d[apex]})
    return pd.DataFrame(rows)


def _corner_lines(ax, corners: list[Corner]) -> None:
    for corner in corners:
        ax.axvline(corner.apex_m, color="0.75", lw=0.6, ls=":")
        ax.text(corner.apex_m, 1.0, f"T{corner.number}", transform=ax.get_xaxis_transform(),
                ha="center", va="bottom", fontsize=7, color="0.35")


def _delta_and_speed(study: Study, runs: list[LapRun], reference: LapRun,
                     corners: list[Corner], out: Path, name: str) -> list[Path]:
    plt = pyplot()
    grid = np.arange(reference.time_s.size) * GRID_M
    fig, (ax_t, ax_v) = plt.subplots(2, 1, figsize=(12, 7.5), sharex=True,
                                     constrained_layout=True)
    for run in runs:
        colour = DIFF_COLOURS.get(run.diff)
        ax_t.plot(grid, run.time_s - reference.time_s, color=colour, lw=1.2, label=run.diff)
        ax_v.plot(grid, run.speed_mps, color=colour, lw=0.9, label=run.diff)
    ax_v.plot(grid, reference.target_mps, color="0.3", lw=0.8, ls="--",
              label="quasi-steady profile (the target, read ahead)")
    ax_t.set(ylabel=f"time against {reference.diff} (s, < 0: ahead)")
    ax_t.set_title(f"(a) time to the {reference.diff} differential along the lap", pad=14)
    ax_v.set(xlabel="distance from the line (m)", ylabel="speed (m/s)")
    ax_v.set_title("(b) speed", pad=14)
    for ax in (ax_t, ax_v):
        _corner_lines(ax, corners)
        legend(ax, fontsize=7, ncol=4)
    fig.suptitle(f"A flying lap of {_title(name)}: where the differentials gain and lose")
    return save(fig, study, out, f"lap_{name}_delta")


def _track_map(study: Study, runs: list[LapRun], reference: LapRun, corners: list[Corner],
               out: Path, name: str) -> list[Path]:
    """The race line, each stretch coloured by the differential that gains most there."""
    plt = pyplot()
    shape = np.ptp(reference.y_m) / max(np.ptp(reference.x_m), 1.0)  # the circuit's
    fig, ax = plt.subplots(figsize=(10, min(max(10 * shape, 3.0), 10.0) + 1.2),
                           constrained_layout=True)
    ax.plot(reference.x_m, reference.y_m, color="0.8", lw=5, solid_capstyle="round")
    step = int(MAP_STRETCH_M / GRID_M)
    shown: set[str] = set()
    for a in range(0, reference.time_s.size - 1, step):
        b = min(a + step, reference.time_s.size - 1)
        gains = {run.diff: (run.time_s[b] - run.time_s[a]) - (reference.time_s[b]
                                                              - reference.time_s[a])
                 for run in runs if run.diff != reference.diff}
        if not gains:
            continue
        best = min(gains, key=gains.get)
        if gains[best] < -MAP_GAIN_S:
            ax.plot(reference.x_m[a:b + 1], reference.y_m[a:b + 1], lw=4,
                    color=DIFF_COLOURS.get(best), solid_capstyle="butt",
                    label=None if best in shown else best)
            shown.add(best)
    for corner in corners:
        k = round(corner.apex_m / GRID_M)
        ax.annotate(f"T{corner.number}", (reference.x_m[k], reference.y_m[k]), fontsize=8,
                    xytext=(6, 6), textcoords="offset points", color="0.2")
    ax.plot(reference.x_m[0], reference.y_m[0], "ks", ms=6, label="line")
    ax.set(aspect="equal", xlabel="x (m)", ylabel="y (m)",
           title=f"{_title(name)}: the differential that gains most on each "
                 f"{MAP_STRETCH_M:g} m against {reference.diff} (grey: none by "
                 f"{1e3 * MAP_GAIN_S:g} ms)")
    legend(ax, fontsize=8, loc="best")
    return save(fig, study, out, f"lap_{name}_map")


def _gain_bars(study: Study, gains: pd.DataFrame, reference: str, out: Path,
               name: str) -> list[Path]:
    plt = pyplot()
    fig, axes = plt.subplots(2, 1, figsize=(12, 6.5), sharex=True, constrained_layout=True)
    diffs = [d for d in diffs_in_order(gains) if d != reference]
    corners = sorted(gains["corner"].unique())
    width = 0.8 / max(len(diffs), 1)
    for ax, column, title in ((axes[0], "entry_gain_s", "(a) entry: braking and turn-in"),
                              (axes[1], "exit_gain_s", "(b) exit: from the apex")):
        for k, diff in enumerate(diffs):
            rows = gains[gains["diff"] == diff].set_index("corner").reindex(corners)
            ax.bar(np.arange(len(corners)) + (k - (len(diffs) - 1) / 2) * width,
                   rows[column], width, color=DIFF_COLOURS.get(diff), label=diff)
        ax.axhline(0.0, color="0.3", lw=0.8)
        ax.set(ylabel=f"time against {reference} (s, < 0: gained)", title=title)
        legend(ax, fontsize=7, ncol=len(diffs))
    axes[1].set_xticks(np.arange(len(corners)), [f"T{c}" for c in corners])
    axes[1].set_xlabel("corner (numbered from the line)")
    fig.suptitle(f"{_title(name)}: the time each differential gains corner by corner")
    return save(fig, study, out, f"lap_{name}_corners")


def _circuit_section(study: Study, rows: pd.DataFrame, name: str, out: Path
                     ) -> tuple[list[Path], str]:
    rows = rows.set_index("diff", drop=False).loc[diffs_in_order(rows)]
    reference_diff = REFERENCE_DIFF if REFERENCE_DIFF in set(rows["diff"]) else rows["diff"].iloc[0]
    runs = [on_grid(study, row) for _, row in rows.iterrows()]
    reference = next(run for run in runs if run.diff == reference_diff)
    corners = find_corners(reference.curvature_1pm, reference.speed_mps)
    gains = corner_gains(runs, reference, corners)
    table = rows[["diff", "lap_time_s", "sector_1_time_s", "sector_2_time_s", "sector_3_time_s",
                  "lap_min_speed_mps", "lap_max_speed_mps", "lap_tyre_work_j",
                  "lap_brake_work_j", "max_path_error_m"]].reset_index(drop=True)
    table.insert(2, f"against_{reference_diff}_s",
                 table["lap_time_s"] - float(rows.loc[reference_diff, "lap_time_s"]))
    digits = {c: 3 for c in table.columns if c.endswith("_s")}
    digits.update({"lap_min_speed_mps": 1, "lap_max_speed_mps": 1, "lap_tyre_work_j": 0,
                   "lap_brake_work_j": 0, "max_path_error_m": 2})
    paths = write_table_files(table, out, f"lap_{name}", digits)
    others = [d for d in diffs_in_order(rows) if d != reference_diff]
    corner_table = gains.pivot_table(index=["corner", "apex_m", "radius_m", "apex_speed_mps"],
                                     columns="diff", values=["entry_gain_s", "exit_gain_s"])
    corner_table = corner_table[[(value, diff) for value in ("entry_gain_s", "exit_gain_s")
                                 for diff in others]]
    corner_table.columns = [f"{diff}_{value.removesuffix('_gain_s')}_s"
                            for value, diff in corner_table.columns]
    corner_table = corner_table.reset_index()
    corner_digits = {c: 3 for c in corner_table.columns if c.endswith("_s")}
    corner_digits.update({"corner": 0, "apex_m": 0, "radius_m": 0, "apex_speed_mps": 1})
    paths += write_table_files(corner_table, out, f"lap_{name}_corners", corner_digits)
    paths += _delta_and_speed(study, runs, reference, corners, out, name)
    paths += _track_map(study, runs, reference, corners, out, name)
    paths += _gain_bars(study, gains, reference_diff, out, name)
    quickest = table.loc[table["lap_time_s"].idxmin()]
    text = "\n".join([
        f"<h3>{html.escape(_title(name))}</h3><p>Quickest: {html.escape(quickest['diff'])}, "
        f"{quickest['lap_time_s']:.3f} s, {quickest[f'against_{reference_diff}_s']:+.3f} s "
        f"against {html.escape(reference_diff)}. Times in s, speeds in m/s, work in J; the "
        f"sectors are the lap's thirds by distance.</p>",
        html_table(list(table.columns), table_cells(table, digits)),
        figure_html(out, f"lap_{name}_delta", "Time to the reference differential and speed "
                    "against the distance from the line, corners marked at their apexes; the "
                    "dashed line is the quasi-steady speed profile the driver follows."),
        figure_html(out, f"lap_{name}_map", "The race line, each stretch coloured by the "
                    "differential that gains most on it against the reference."),
        f"<p>Corners (from the reference run's path, radius below {CORNER_RADIUS_M:g} m): "
        "each differential's time against the reference on the entry (from the reference's "
        "greatest speed before the corner, through the braking, to the apex) and on the exit "
        "(from the apex down the straight to the greatest speed after it); negative is time "
        "gained. The first corner's entry carries the speed each car brings over the line "
        "from the last corner of the lap before.</p>",
        html_table(list(corner_table.columns), table_cells(corner_table, corner_digits)),
        figure_html(out, f"lap_{name}_corners", "The time gained on each corner's entry and "
                    "exit against the reference differential.")])
    return paths, text


def lap_section(study: Study, out: Path) -> Section | None:
    """A part for each circuit of the study's finished laps."""
    runs = study.runs
    runs = runs[(runs["manoeuvre"] == "lap") & (runs["status"] == Status.OK)]
    if runs.empty:
        return None
    names = pd.Series([circuit_name(study, row) for _, row in runs.iterrows()], index=runs.index)
    paths, parts = [], []
    for name in sorted(set(names)):
        circuit_paths, text = _circuit_section(study, runs[names == name], name, out)
        paths += circuit_paths
        parts.append(text)
    intro = ("<h2>A flying lap</h2><p>Each differential on the same car, tyre and driver over "
             "a flying lap of the race line at the car's quasi-steady speed profile, with "
             "brakes and gears, timed line to line (docs/lap.md in the project: what the lap "
             "is, and what it does not do yet).</p>")
    return Section(paths, intro + "\n" + "\n".join(parts))
