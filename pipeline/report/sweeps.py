"""The report's section for a sweep beyond the paper's: its jobs, what it varied, and each
headline number against each swept parameter (:mod:`pipeline.explore`'s analysis)."""

from __future__ import annotations

import html
from pathlib import Path

import pandas as pd

from pipeline import explore
from pipeline.report.kit import (
    figure_html,
    html_table,
    pyplot,
    save,
    table_cells,
    write_table_files,
)
from pipeline.results import Study

#: What the paper's parts and the standard tests' sections already present against: a sweep
#: over anything else gets a section of its own (:func:`swept_section`).
PRESENTED = ("diff", "manoeuvre", "manoeuvre.speed_mps",
             "manoeuvre.initial_lateral_acceleration_mps2", "manoeuvre.gear_above_rule")


def swept_figure(study: Study, out: Path, runs: pd.DataFrame, name: str) -> list[Path]:
    """A sweep beyond the paper's (its ``runs``): each headline number against each swept
    parameter."""
    fig = explore.plot_headlines(runs, pyplot())
    return [] if fig is None else save(fig, study, out, name)


def swept_section(study: Study, sweep: str, runs: pd.DataFrame, out: Path,
                  name: str) -> tuple[list[Path], str]:
    """A sweep beyond the paper's (its ``runs``): its jobs with what it varied and the
    headline numbers (table files) and its figure (:func:`swept_figure`, drawn with the
    others)."""
    table = explore.summary(runs)
    digits = {c: 4 for c in explore.headlines(runs)}
    paths = write_table_files(table, out, name, digits)
    varied = ", ".join(explore.swept(runs)) or "nothing"
    text = (f"<h2>What was swept: {html.escape(sweep)}</h2><p>{len(runs)} runs varying "
            f"{html.escape(varied)}; one row per job (its number as in the sweep's folders "
            f"and summary), the headline numbers that apply (SI units).</p>"
            + html_table(list(map(str, table.columns)), table_cells(table, digits))
            + figure_html(out, name, "Each headline number against each swept parameter, "
                          "one line per differential; a parameter swept with others has a "
                          "panel per combination of their values (titled)."))
    return paths, text
