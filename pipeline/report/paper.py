"""The paper's parts of the report: Figs. 2-4 (the differentials' characteristics), Figs.
6-11 (the skid pan and the corner), Table 1 and the skid pan limits against the paper.

Sign conventions in the figures: steer and yaw moments are multiplied by the turn direction,
so positive means into the turn; a negative differential yaw moment opposes the turn
(understeer), as in the paper's figures. Builds on :mod:`pipeline.report.kit` and
:mod:`pipeline.results`.
"""

from __future__ import annotations

import html
import math
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pandas as pd

from lsd_core.units import RPM_PER_RADPS
from pipeline.job import storage
from pipeline.report.kit import (
    DIFF_COLOURS,
    direction,
    figure_html,
    fmt,
    html_table,
    legend,
    panels,
    save,
)
from pipeline.results import Study

REFERENCE = Path(__file__).resolve().parent.parent / "reference"


#: The differentials of the paper's study (the columns of its Table 1), in its order.
PAPER_DIFFS = tuple(pd.read_csv(REFERENCE / "paper_table1.csv", comment="#", nrows=0).columns[2:])


T_D_PLOT_NM = 1500.0  # input torque range of the characteristic plots (~ first-gear maximum)


#: The manoeuvres of the paper's study (its figures and tables).
PAPER_MANOEUVRES = ("corner", "skidpan")


def _missing(ax, names: list[str], study: Study, what: str) -> None:
    if names:
        text = f"missing: {', '.join(names)}"
        ax.text(0.02, 0.02, text, transform=ax.transAxes, color="#b00000", fontsize=8)
        study.gaps.append(f"{what}: {text}")


def _characteristics_panels(study: Study, what: str, second: str):
    """Two side-by-side axes and the locking table and ``second`` characteristics table, or
    None for the tables (marked on the figure as a gap) when either is missing."""
    fig, axes = panels(1, 2, (10, 4))
    tables = (study.characteristics.get(storage.LOCKING),
              study.characteristics.get(second))
    if any(t is None for t in tables):
        _missing(axes[0], ["characteristics"], study, what)
        return fig, axes, None
    return fig, axes, tables


def fig_plate(study: Study, out: Path) -> list[Path]:
    """Fig. 2: (a) normalised plate locking torque vs input torque, (b) normalised mu_p."""
    fig, (ax_a, ax_b), tables = _characteristics_panels(study, "Fig. 2",
                                                        storage.FRICTION)
    if tables is not None:
        table, friction = tables
        plate = table[(table["diff"] == "plate") & (table["t_d_nm"].abs() <= T_D_PLOT_NM)]
        t_max = plate["t_lock_nm"].max()
        t_d_max = plate["t_d_nm"].abs().max()
        for rpm, style in ((0.0, "-"), (10.0, "--"), (50.0, ":")):
            w = plate["omega_d_radps"].unique()
            w_sel = w[np.argmin(np.abs(w - rpm / RPM_PER_RADPS))]
            cut = plate[plate["omega_d_radps"] == w_sel]
            ax_a.plot(cut["t_d_nm"] / t_d_max, cut["t_lock_nm"] / t_max, style,
                      color=DIFF_COLOURS["plate"],
                      label=f"omega_d = {w_sel * RPM_PER_RADPS:.0f} rpm")
        fr = friction[friction["diff"] == "plate"]
        t_dd, t_dc = fr["t_dd_nm"].iloc[0], fr["t_dc_nm"].iloc[0]
        ax_a.axvspan(t_dc / t_d_max, t_dd / t_d_max, color="0.85", label="preload region")
        ax_a.set(xlabel=f"input torque T_d / {t_d_max:.0f} N m (drive > 0, coast < 0)",
                 ylabel=f"locking torque T_p / {t_max:.0f} N m",
                 title="(a) plate locking characteristic")
        legend(ax_a)
        rpm = fr["omega_d_radps"] * RPM_PER_RADPS
        keep = rpm <= 300.0
        ax_b.plot(rpm[keep], fr["mu_p"][keep] / fr["mu_p"].max(), color=DIFF_COLOURS["plate"])
        ax_b.set(xlabel="speed difference omega_d (rpm)",
                 ylabel=f"mu_p / {fr['mu_p'].max():.3f}",
                 title="(b) plate friction coefficient, Eq. 3", ylim=(0, 1.05))
    return save(fig, study, out, "fig02")


def fig_vc(study: Study, out: Path) -> list[Path]:
    """Fig. 3: (a) normalised VC locking torque vs omega_d, (b) viscosity vs shear rate."""
    fig, (ax_a, ax_b), tables = _characteristics_panels(study, "Fig. 3",
                                                        storage.VISCOSITY)
    if tables is not None:
        table, viscosity = tables
        vc = table[(table["diff"] == "vc") & (table["t_d_nm"] == table["t_d_nm"].abs().min())]
        rpm = vc["omega_d_radps"] * RPM_PER_RADPS
        keep = rpm <= 300.0
        t_max = vc["t_lock_nm"][keep].max()
        ax_a.plot(rpm[keep], vc["t_lock_nm"][keep] / t_max, color=DIFF_COLOURS["vc"])
        ax_a.set(xlabel="speed difference omega_d (rpm)",
                 ylabel=f"locking torque T_vc / {t_max:.0f} N m",
                 title="(a) viscous coupling locking characteristic, Eq. 4")
        v = viscosity[viscosity["diff"] == "vc"]
        ax_b.loglog(v["shear_rate_1ps"], v["viscosity_m2ps"] * 1e6, color=DIFF_COLOURS["vc"])
        ax_b.set(xlabel="shear rate (1/s)", ylabel="kinematic viscosity (mm^2/s)",
                 title="(b) VC fluid at 25 degC (Cross model)")
    return save(fig, study, out, "fig03")


def fig_vcp(study: Study, out: Path) -> list[Path]:
    """Fig. 4b: normalised VCP locking torque against omega_d at several input torques."""
    fig, ax = panels(1, 1, (10, 4))  # the others' width
    table = study.characteristics.get(storage.LOCKING)
    if table is None:
        _missing(ax, ["characteristics"], study, "Fig. 4")
    else:
        vcp = table[table["diff"] == "vcp"]
        grid = np.sort(vcp["t_d_nm"].unique())
        rpm_limit = 300.0 / RPM_PER_RADPS
        t_max = vcp[(vcp["omega_d_radps"] <= rpm_limit)
                    & (vcp["t_d_nm"].abs() <= 1000.0)]["t_lock_nm"].max()
        for t_in, style in ((-500.0, "-."), (0.0, ":"), (300.0, "--"), (1000.0, "-")):
            t_sel = grid[np.argmin(np.abs(grid - t_in))]
            cut = vcp[(vcp["t_d_nm"] == t_sel) & (vcp["omega_d_radps"] <= rpm_limit)]
            ax.plot(cut["omega_d_radps"] * RPM_PER_RADPS, cut["t_lock_nm"] / t_max, style,
                    color=DIFF_COLOURS["vcp"], label=f"T_d = {t_sel:.0f} N m")
        ax.set(xlabel="speed difference omega_d (rpm)",
               ylabel=f"locking torque T_vcp / {t_max:.0f} N m",
               title="(b) VCP locking characteristic, Eqs. 5-6")
        legend(ax)
    return save(fig, study, out, "fig04")


def _accelerating(ts: pd.DataFrame) -> pd.DataFrame:
    """The skid pan's acceleration phase (after the steady hold at the initial speed)."""
    return ts[ts["target_speed_mps"] > ts["target_speed_mps"].iloc[0]]


def fig_skidpan(study: Study, out: Path) -> list[Path]:
    """Fig. 6: (a) road wheel angle and (b) front wheel speed difference vs lateral accel."""
    fig, (ax_a, ax_b) = panels(1, 2, (10, 4))
    missing = []
    for kind in PAPER_DIFFS:
        row = study.run("skidpan", kind)
        if row is None:
            missing.append(kind)
            continue
        ts = _accelerating(study.series(row))
        sign = direction(ts)
        ay = ts["lateral_acceleration_mps2"] * sign
        ax_a.plot(ay, np.degrees(ts["road_wheel_angle_rad"] * sign), color=DIFF_COLOURS[kind],
                  label=kind)
        dw = (ts["wheel_speed_fl_radps"] - ts["wheel_speed_fr_radps"]) * RPM_PER_RADPS
        ax_b.plot(ay, dw * -sign, color=DIFF_COLOURS[kind], label=kind)
    ax_a.set(xlabel="lateral acceleration (m/s^2)", ylabel="road wheel angle (deg)",
             title="(a) steer needed on the 30 m skid pan")
    ax_b.set(xlabel="lateral acceleration (m/s^2)",
             ylabel="outer - inner front wheel speed (rpm)",
             title="(b) front wheel speed difference")
    for ax in (ax_a, ax_b):
        ax.set_xlim(left=0.0)
        legend(ax)
    _missing(ax_a, missing, study, "Fig. 6")
    return save(fig, study, out, "fig06")


def fig_skidpan_vcp(study: Study, out: Path) -> list[Path]:
    """Fig. 7: VCP on the skid pan, (a) front tyre loads, (b) front wheel speeds."""
    fig, (ax_a, ax_b) = panels(1, 2, (10, 4))
    row = study.run("skidpan", "vcp")
    if row is None:
        _missing(ax_a, ["vcp"], study, "Fig. 7")
    else:
        ts = _accelerating(study.series(row))
        ay = ts["lateral_acceleration_mps2"] * direction(ts)
        for wheel, style in (("fl", "-"), ("fr", "--")):
            ax_a.plot(ay, ts[f"fz_{wheel}_n"], style, color=DIFF_COLOURS["vcp"],
                      label=f"{wheel.upper()}")
            ax_b.plot(ay, ts[f"wheel_speed_{wheel}_radps"] * RPM_PER_RADPS, style,
                      color=DIFF_COLOURS["vcp"], label=f"{wheel.upper()}")
        ax_a.set(xlabel="lateral acceleration (m/s^2)", ylabel="tyre load (N)",
                 title="(a) front tyre loads, VCP")
        ax_b.set(xlabel="lateral acceleration (m/s^2)", ylabel="wheel speed (rpm)",
                 title="(b) front wheel speeds, VCP")
        for ax in (ax_a, ax_b):
            ax.set_xlim(left=0.0)
            legend(ax)
    return save(fig, study, out, "fig07")


def fig_corner(study: Study, out: Path, speed: float, name: str) -> list[Path]:
    """Figs. 8/10: steer, throttle, differential and total yaw moment vs time."""
    fig, axes = panels(2, 2, (10, 7), suptitle=True, sharex=True)
    missing = []
    for kind in PAPER_DIFFS:
        row = study.run("corner", kind, speed)
        if row is None:
            missing.append(kind)
            continue
        ts = study.series(row)
        sign = direction(ts)
        t = ts["time_s"]
        colour = DIFF_COLOURS[kind]
        axes[0, 0].plot(t, np.degrees(ts["road_wheel_angle_rad"] * sign), color=colour,
                        label=kind)
        axes[0, 1].plot(t, ts["throttle"], color=colour, label=kind)
        axes[1, 0].plot(t, ts["diff_yaw_moment_nm"] * sign, color=colour, label=kind)
        axes[1, 1].plot(t, ts["total_yaw_moment_nm"] * sign / 1000.0, color=colour, label=kind)
    labels = (("road wheel angle (deg)", "(a) road wheel angle"),
              ("throttle (0-1)", "(b) throttle"),
              ("differential yaw moment (N m)", "(c) differential yaw moment"),
              ("total yaw moment (kN m)", "(d) total yaw moment"))
    for ax, (ylabel, title) in zip(axes.flat, labels, strict=True):
        ax.set(ylabel=ylabel, title=title)
        legend(ax, fontsize=7)
    for ax in axes[1]:
        ax.set_xlabel("time (s)")
    fig.suptitle(f"Constant velocity corner, 50 m radius, {speed:g} m/s "
                 "(moments > 0 into the turn)")
    _missing(axes[0, 0], missing, study, f"Fig. {name[-2:]}")
    return save(fig, study, out, name)


def fig_saturation(study: Study, out: Path, speed: float, name: str) -> list[Path]:
    """Figs. 9/11: front tyre force saturation, open and VCP: each force over its pure-slip
    limit (mu Fz at the current load), and their combination, sqrt((Fx/Fx,peak)^2 +
    (Fy/Fy,peak)^2), the use of the friction ellipse (1 = the tyre gives all it can)."""
    fig, axes = panels(2, 2, (10, 7), suptitle=True, sharex=True, sharey=True)
    missing = []
    for r, kind in enumerate(("open", "vcp")):
        row = study.run("corner", kind, speed)
        if row is None:
            missing.append(kind)
            continue
        ts = study.series(row)
        for c, wheel in enumerate(("fl", "fr")):
            ax = axes[r, c]
            lat = ts[f"fy_{wheel}_n"].abs() / ts[f"fy_peak_{wheel}_n"].clip(lower=1.0)
            lon = ts[f"fx_{wheel}_n"].abs() / ts[f"fx_peak_{wheel}_n"].clip(lower=1.0)
            ax.plot(ts["time_s"], lat, color=DIFF_COLOURS[kind], label="lateral |Fy| / Fy,peak")
            ax.plot(ts["time_s"], lon, "--", color=DIFF_COLOURS[kind],
                    label="longitudinal |Fx| / Fx,peak")
            # combined-slip use: the force's place on the friction ellipse with these axes
            ax.plot(ts["time_s"], np.hypot(lat, lon), ":", color="black", lw=1.8,
                    label="combined: friction ellipse use")
            ax.axhline(1.0, color="0.3", lw=0.8)
            ax.set(title=f"({'abcd'[2 * r + c]}) {wheel.upper()} tyre, {kind}",
                   ylabel="force / friction limit", ylim=(0, 1.3))
            legend(ax, fontsize=7, loc="upper left")
    for ax in axes[1]:
        ax.set_xlabel("time (s)")
    fig.suptitle(f"Front tyre force saturation, {speed:g} m/s (FR is the inner tyre)")
    _missing(axes[0, 0], missing, study, f"Fig. {name[-2:]}")
    return save(fig, study, out, name)


def table1(study: Study) -> pd.DataFrame:
    """Table 1, long form: metric, speed, diff, ours, paper, ours - paper, and the run's
    maximum path error (a car that runs wide drives a longer path) (NaN = missing)."""
    paper = pd.read_csv(REFERENCE / "paper_table1.csv", comment="#")
    rows = []
    for _, ref in paper.iterrows():
        for kind in PAPER_DIFFS:
            run = study.run("corner", kind, ref["speed_mps"])
            ours = math.nan if run is None else float(run[ref["metric"]])
            rows.append({"metric": ref["metric"], "speed_mps": ref["speed_mps"], "diff": kind,
                         "ours": ours, "paper": float(ref[kind]),
                         "difference": ours - float(ref[kind]),
                         "max_path_error_m": math.nan if run is None
                         else float(run["max_path_error_m"])})
    return pd.DataFrame(rows)


def skidpan_limits(study: Study) -> pd.DataFrame:
    paper = pd.read_csv(REFERENCE / "paper_skidpan.csv", comment="#").set_index("diff")
    rows = []
    for kind in PAPER_DIFFS:
        run = study.run("skidpan", kind)
        ours = math.nan if run is None else float(run["lateral_acceleration_limit_mps2"])
        ref = float(paper["lateral_acceleration_limit_mps2"].get(kind, math.nan))
        rows.append({"diff": kind, "ours": ours, "paper": ref, "difference": ours - ref})
    return pd.DataFrame(rows)


def _cell(value: float, digits: int) -> str:
    return fmt(value, digits, missing="missing")


def _wide(table: pd.DataFrame) -> list[list[str]]:
    """Rows of the paper's layout: one line per metric and speed, ours (paper, diff) cells."""
    lines = []
    for (metric, speed), group in table.groupby(["metric", "speed_mps"], sort=False):
        digits = 3 if metric == "manoeuvre_time_s" else 2
        name = ("Manoeuvre time (s)" if metric == "manoeuvre_time_s"
                else "Peak lateral acceleration (m/s^2)")
        cells = [f"{_cell(r.ours, digits)} ({r.paper:.{digits}f}, "
                 f"{fmt(r.difference, digits, sign=True)})"
                 for r in group.itertuples()]
        lines.append([f"{name}, {speed:g} m/s", *cells])
        if metric == "manoeuvre_time_s":  # beside the time: how far off the line it ran
            lines.append([f"Maximum path error (m), {speed:g} m/s",
                          *(_cell(r.max_path_error_m, 2) for r in group.itertuples())])
    return lines


def write_tables(study: Study, out: Path) -> dict[str, pd.DataFrame]:
    t1, sp = table1(study), skidpan_limits(study)
    for frame, name in ((t1, "table1"), (sp, "skidpan_limits")):
        text = frame.to_csv(index=False, lineterminator="\n")  # shortest exact repr
        storage.write_atomic(out / f"{name}.csv", lambda tmp, t=text: Path(tmp).write_text(t))
    header = ["ours (paper, ours - paper)", *PAPER_DIFFS]
    md = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    md += ["| " + " | ".join(line) + " |" for line in _wide(t1)]
    tex = ["\\begin{tabular}{l" + "r" * len(PAPER_DIFFS) + "}", " & ".join(header) + " \\\\",
           "\\hline"]
    tex += [" & ".join(line).replace("^2", "$^2$") + " \\\\" for line in _wide(t1)]
    tex.append("\\end{tabular}")
    sp_md = ["| diff | ours (m/s^2) | paper (m/s^2) | ours - paper |", "|---|---|---|---|"]
    sp_md += [f"| {r.diff} | {_cell(r.ours, 2)} | "
              f"{'not stated' if math.isnan(r.paper) else f'{r.paper:.1f}'} | "
              f"{fmt(r.difference, 2, sign=True)} |"
              for r in sp.itertuples()]
    for name, lines in (("table1.md", md), ("table1.tex", tex), ("skidpan_limits.md", sp_md)):
        text = "\n".join(lines) + "\n"
        storage.write_atomic(out / name, lambda tmp, t=text: Path(tmp).write_text(t))
    for frame, what in ((t1, "Table 1"), (sp, "skid pan limits")):
        for r in frame[frame["ours"].isna()].itertuples():
            study.gaps.append(f"{what}: no ok run for {r.diff}"
                              + (f" at {r.speed_mps:g} m/s" if hasattr(r, "speed_mps") else ""))
    return {"table1": t1, "skidpan": sp}


CAPTIONS = {
    "fig02": "The paper's Fig. 2: (a) normalised plate locking characteristic against input "
             "torque, drive and coast, preload region shaded; (b) normalised plate friction "
             "against speed difference.",
    "fig03": "The paper's Fig. 3: (a) normalised viscous coupling locking characteristic; "
             "(b) viscosity of the VC fluid against shear rate.",
    "fig04": "The paper's Fig. 4: (b) normalised VCP locking characteristic at several input "
             "torques.",
    "fig06": "The paper's Fig. 6: (a) road wheel angle and (b) front wheel speed difference "
             "against lateral acceleration on the 30 m skid pan (0.2 g acceleration request).",
    "fig07": "The paper's Fig. 7: (a) front tyre loads and (b) front wheel speeds of the VCP "
             "differential on the skid pan.",
    "fig08": "The paper's Fig. 8: road wheel angle, throttle, differential and total yaw "
             "moment, 15 m/s corner (sub-limit).",
    "fig09": "The paper's Fig. 9: front tyre force saturation, open and VCP, 15 m/s: each "
             "force over its pure-slip limit at the current load, and (dotted) their "
             "combination on the friction ellipse, sqrt((Fx/Fx,peak)^2 + (Fy/Fy,peak)^2): 1 "
             "is all the tyre can give.",
    "fig10": "The paper's Fig. 10: as Fig. 8 at 27.5 m/s (on the limit).",
    "fig11": "The paper's Fig. 11: as Fig. 9 at 27.5 m/s.",
}


#: The paper's figures that are drawings, not results.
NOT_REPRODUCED = ("Figs. 2-4 are the differentials' characteristics, Figs. 6-11 the "
                  "simulated manoeuvres. The paper's Fig. 4(a) (the VCP's layout) and Fig. 5 "
                  "(the vehicle model's block structure) are diagrams, not results: "
                  "docs/architecture.md and docs/equations.md in the project describe them.")


#: Where this car differs from the paper, qualitatively (docs/reproduction.md has the numbers).
KNOWN_GAPS = (
    "The open car's peak road wheel angle at 27.5 m/s is smaller than the paper's, and only a "
    "little larger than the locked car's: its inner front stays loaded enough to hold the line.",
    "Through the 27.5 m/s bend the biasing differentials' steer swings once after turn-in, "
    "and the total turn-in yaw moment is smaller than the paper's.",
    "The plate and VCP differentials release the front wheels before the skid pan limit; the "
    "paper has them locked until the inner tyre loses traction.",
)


#: Table 1's agreement bands: a cell within these of the paper's counts as matched.
AGREEMENT = {"manoeuvre_time_s": 0.010, "peak_lateral_acceleration_mps2": 0.15}


def _times(t1: pd.DataFrame, speed: float, column: str) -> pd.Series:
    rows = t1[(t1["metric"] == "manoeuvre_time_s") & (t1["speed_mps"] == speed)]
    return rows.set_index("diff")[column].dropna()


def _slowest(times: pd.Series) -> str:
    """'<diff>, <loss> s behind the quickest (<diff>)' of a speed's corner times."""
    slow, quick = times.idxmax(), times[times == times.min()].index
    return (f"{slow}, {times[slow] - times.min():.3f} s behind the quickest "
            f"({', '.join(quick)})")


def result_part(tables: dict[str, pd.DataFrame]) -> str:
    """The page's first section: what was compared, the finding with its numbers (from our
    runs), and how it compares with the paper (Table 1's agreement, the paper's own finding
    from its table)."""
    t1, sp = tables["table1"], tables["skidpan"]
    speeds = sorted(t1["speed_mps"].unique())
    low, high = speeds[0], speeds[1:]
    sentences = []
    for speed in high:
        ours, paper = _times(t1, speed, "ours"), _times(t1, speed, "paper")
        if len(ours) > 1:
            sentences.append(f"At {speed:g} m/s on the limit the slowest is {_slowest(ours)}; "
                             f"the paper's slowest is {_slowest(paper)}.")
    ours = _times(t1, low, "ours")
    if len(ours) > 1:
        sentences.append(f"At {low:g} m/s, inside the grip, the {len(ours)} corner times lie "
                         f"within {ours.max() - ours.min():.3f} s of each other.")
    limits = sp.dropna(subset=["ours", "paper"])
    if not limits.empty:
        sentences.append("Skid pan limits: " + ", ".join(
            f"{r.diff} {r.ours:.2f} m/s^2 (paper {r.paper:.1f})" for r in limits.itertuples())
            + ".")
    cells = t1.dropna(subset=["ours"])
    within = sum(abs(r.difference) <= AGREEMENT[r.metric] for r in cells.itertuples())
    sentences.append(f"Table 1: {within} of {len(t1)} cells within "
                     f"{AGREEMENT['manoeuvre_time_s']:.3f} s or "
                     f"{AGREEMENT['peak_lateral_acceleration_mps2']:.2f} m/s^2 of the paper's"
                     + (f" ({len(t1) - len(cells)} missing)" if len(cells) < len(t1) else "")
                     + ".")
    compared = ", ".join(sorted(set(t1["diff"]), key=PAPER_DIFFS.index))
    return (f"<h2>The result</h2><p>The {compared} differentials in the same front-drive car, "
            f"through the paper's constant-velocity corner (a 50 m radius bend at "
            f"{', '.join(f'{v:g}' for v in speeds)} m/s) and on its 30 m skid pan:</p><ul>"
            + "".join(f"<li>{html.escape(s)}</li>" for s in sentences) + "</ul>")


def paper_parts(tables: dict[str, pd.DataFrame], out: Path) -> list[str]:
    """Table 1, the skid pan limits and the paper's figures, as HTML."""
    parts = ["<h2>Table 1: constant-velocity corner</h2><p>Each cell: ours (paper, "
             "ours - paper).</p>" + html_table(["", *PAPER_DIFFS], _wide(tables["table1"]))]
    sp = tables["skidpan"]
    parts.append("<h2>Skid pan lateral acceleration limits (m/s^2)</h2>" + html_table(
        ["diff", "ours", "paper", "ours - paper"],
        [[r.diff, _cell(r.ours, 2), "not stated" if math.isnan(r.paper) else f"{r.paper:.1f}",
          fmt(r.difference, 2, sign=True)]
         for r in sp.itertuples()]))
    parts.append(f"<p>{html.escape(NOT_REPRODUCED)}</p>")
    parts += [figure_html(out, name, caption) for name, caption in CAPTIONS.items()]
    return parts


class Figure(NamedTuple):
    """A figure to draw: ``draw(study, out, *args)`` writes it and returns its files."""

    draw: Callable[..., list[Path]]
    args: tuple = ()


#: The paper's figures.
PAPER_FIGURES = (
    Figure(fig_plate), Figure(fig_vc), Figure(fig_vcp), Figure(fig_skidpan),
    Figure(fig_skidpan_vcp), Figure(fig_corner, (15.0, "fig08")),
    Figure(fig_saturation, (15.0, "fig09")), Figure(fig_corner, (27.5, "fig10")),
    Figure(fig_saturation, (27.5, "fig11")))
