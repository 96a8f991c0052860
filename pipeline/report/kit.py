"""The report's shared kit: the differentials' colours, the summary numbers' labels, number
formatting, figure files, tables (CSV, Markdown and HTML) and the record of a written section.

Imports only the standard library, numpy, pandas, matplotlib (lazily, :func:`pyplot`), the
lsd_core registries and :mod:`pipeline.job.storage` and :mod:`pipeline.results`: every report
module may build on it.
"""

from __future__ import annotations

import base64
import html
import math
import re
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import pandas as pd

from lsd_core.differentials import DIFFERENTIALS
from lsd_core.simulate import Summary
from pipeline.job import storage
from pipeline.results import Study

#: One colour per differential (its model's own), used by every figure.
DIFF_COLOURS = {kind: model.colour for kind, model in DIFFERENTIALS.items()}
SUMMARY_FIELDS = {f.name: f for f in fields(Summary)}
#: A summary unit as the figures draw it: (the plotted unit, the factor from SI).
PLOTTED_UNITS = {"rad": ("deg", math.degrees(1.0)), "rad/s": ("deg/s", math.degrees(1.0))}


def number_label(name: str) -> tuple[str, float]:
    """A summary number's axis label (its description and plotted unit) and the factor from
    its SI unit to the plotted one, from the :data:`lsd_core.simulate.Summary` field."""
    meta = SUMMARY_FIELDS[name].metadata
    unit, factor = PLOTTED_UNITS.get(meta["unit"], (meta["unit"], 1.0))
    return meta["description"] + (f" ({unit})" if unit else ""), factor


def diffs_in_order(runs: pd.DataFrame) -> list[str]:
    """The differentials of ``runs``, the colour table's order first."""
    present = list(dict.fromkeys(runs["diff"]))
    return [d for d in DIFF_COLOURS if d in present] + [d for d in present
                                                        if d not in DIFF_COLOURS]


@dataclass(frozen=True)
class Section:
    """A written section: its files, its part of the HTML page and what it read (for the
    page's list of what was read, beside the sweeps)."""

    paths: list[Path]
    html: str
    read: tuple[str, ...] = ()


def fmt(value: float, digits: int, sign: bool = False, missing: str = "-") -> str:
    """``value`` to ``digits`` decimals (with its sign if ``sign``), ``missing`` for NaN; a
    value that rounds to zero prints as 0 (never -0.00)."""
    if value is None or math.isnan(value):
        return missing
    text = f"{value:+.{digits}f}" if sign else f"{value:.{digits}f}"
    return text.replace("-", "+" if sign else "", 1) if float(text) == 0.0 else text


def pyplot():
    import matplotlib

    matplotlib.use("Agg")
    matplotlib.rcParams.update({"svg.hashsalt": "lsd-study", "axes.grid": True,
                                "grid.alpha": 0.3, "font.size": 9})
    import matplotlib.pyplot as plt

    return plt


#: A panel figure's fixed margins (inches): room for a y axis's tick labels (five characters)
#: and label, an x axis's and a title; a suptitle's row above.
PANEL_MARGINS_IN = {"left": 0.8, "right": 0.12, "bottom": 0.5, "top": 0.3, "suptitle": 0.28,
                    "col_gap": 0.85, "row_gap": 0.38}


def panels(rows: int, cols: int, size_in: tuple[float, float], suptitle: bool = False,
           **subplot_kw: Any):
    """A figure of ``rows`` x ``cols`` axes (``pyplot().subplots``) on the fixed margins of
    :data:`PANEL_MARGINS_IN`, the top widened for a suptitle if ``suptitle``. The look of a
    constrained layout without its layout pass, which costs a third of a figure's drawing
    (a report draws on the same shapes each time, so its margins are set once, by eye)."""
    m = PANEL_MARGINS_IN
    width_in, height_in = size_in
    top_in = m["top"] + (m["suptitle"] if suptitle else 0.0)
    axes_w = (width_in - m["left"] - m["right"] - (cols - 1) * m["col_gap"]) / cols
    axes_h = (height_in - m["bottom"] - top_in - (rows - 1) * m["row_gap"]) / rows
    return pyplot().subplots(rows, cols, figsize=size_in, gridspec_kw={
        "left": m["left"] / width_in, "right": 1.0 - m["right"] / width_in,
        "bottom": m["bottom"] / height_in, "top": 1.0 - top_in / height_in,
        "wspace": m["col_gap"] / axes_w, "hspace": m["row_gap"] / axes_h}, **subplot_kw)


#: Figure metadata left out so the same results give the same bytes.
FIGURE_METADATA = {"png": {"Software": None}, "svg": {"Date": None}}


def save(fig, study: Study, out: Path, name: str) -> list[Path]:
    """Write ``fig`` as ``name`` in the study's formats (PNG; SVG too with ``--svg``)."""
    paths = []
    for ext in study.figure_formats:
        path = out / f"{name}.{ext}"
        storage.write_atomic(path, lambda tmp, e=ext: fig.savefig(
            tmp, format=e, dpi=120, metadata=FIGURE_METADATA[e]))
        paths.append(path)
    pyplot().close(fig)
    return paths


def legend(ax, **kwargs) -> None:
    """A legend if the axes hold a labelled line (a figure whose runs are missing has none)."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend(**kwargs)


def figure_html(out: Path, name: str, caption: str) -> str:
    """A figure of ``out`` embedded in the page (a data URI: the page stands alone)."""
    path = out / f"{name}.png"
    if not path.is_file():
        return ""
    data = base64.b64encode(path.read_bytes()).decode()
    return (f"<figure><img src='data:image/png;base64,{data}' alt='{html.escape(name)}' "
            f"width='100%'><figcaption>{html.escape(caption)}</figcaption></figure>")


def table_cells(frame: pd.DataFrame, digits: dict[str, int]) -> list[list[str]]:
    """Rows of ``frame`` as text: the columns of ``digits`` rounded (:func:`fmt`), '-' for
    a missing value."""
    return [[fmt(float(r[c]), digits[c]) if c in digits else ("-" if pd.isna(r[c]) else str(r[c]))
             for c in frame.columns] for _, r in frame.iterrows()]


def write_table_files(frame: pd.DataFrame, out: Path, name: str,
                      digits: dict[str, int]) -> list[Path]:
    """``name``.csv (full precision) and ``name``.md (rounded, :func:`table_cells`)."""
    csv_path, md_path = out / f"{name}.csv", out / f"{name}.md"
    storage.write_atomic(csv_path, lambda tmp: frame.to_csv(tmp, index=False))
    lines = ["| " + " | ".join(map(str, frame.columns)) + " |", "|" + "---|" * len(frame.columns)]
    lines += ["| " + " | ".join(row) + " |" for row in table_cells(frame, digits)]
    text = "\n".join(lines) + "\n"
    storage.write_atomic(md_path, lambda tmp: Path(tmp).write_text(text))
    return [csv_path, md_path]


def provenance_cells(provenance: dict[str, Any]) -> list[str]:
    """A stored run's git commit (12 digits, "(dirty)" if the tree was) and the time it was
    simulated, as table cells; "-" for what a provenance (or an empty one) lacks."""
    commit = provenance.get("git_commit", "-")[:12]
    return [commit + (" (dirty)" if provenance.get("git_dirty") else ""),
            provenance.get("started_utc", "-")]


def html_table(header: list[str], rows: list[list[str]]) -> str:
    """A table of text cells (escaped) for the page; a heading may break after a dot or an
    underscore (long key names), so a table of many columns fits the page."""
    esc = html.escape
    head = "".join("<th>" + re.sub(r"([._])", r"\1<wbr>", esc(h)) + "</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{esc(str(c))}</td>" for c in row) + "</tr>"
                   for row in rows)
    # in a scrolling box: a wide table scrolls inside the page instead of widening it
    return f"<div class='table'><table><tr>{head}</tr>{body}</table></div>"


def direction(ts: pd.DataFrame) -> float:
    """+1 for a left-hand manoeuvre, -1 for a right-hand one (from the yaw rate)."""
    return 1.0 if ts["yaw_rate_radps"].mean() >= 0.0 else -1.0
