"""What a sweep varied and what came out of it: the analysis the notebook and the report share.

Works on any sweep the project writes (the paper's corner and skid pan sweeps, the standard
tests, a sweep over any parameter): the swept parameters are read off the job rows (a
``diff`` or ``manoeuvre`` that takes more than one value, and the column of each swept
override, named by its key), the headline numbers are the run summary's
(:class:`lsd_core.simulate.Summary`) that apply to the runs at hand. Reads only stored
results, through :func:`pipeline.results.load_study` (every time series checked against its
sha256); plots go to whatever matplotlib backend is active.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from lsd_core.simulate import SUMMARY_NUMBERS
from pipeline.job.row import KINDS, Status
from pipeline.report.kit import DIFF_COLOURS, diffs_in_order, fmt
from pipeline.results import Study, swept

#: The project's folder: a sweep path relative to it is found wherever Python was started.
PROJECT_ROOT = Path(__file__).resolve().parent.parent
#: A run's headline numbers, in the summary's order (end_time_s is bookkeeping).
HEADLINES = tuple(name for name in SUMMARY_NUMBERS if name != "end_time_s")


def sweep_dir(path: str | Path, root: Path = PROJECT_ROOT) -> Path:
    """A sweep (or characteristics) directory: ``path`` as given if it exists (absolute, or
    relative to the working directory), else relative to the project's folder, as the README
    writes them (``outputs/paper/table1``). A directory found in neither is a
    FileNotFoundError naming both places."""
    given = Path(path).expanduser()
    for candidate in (given, root / given):
        if candidate.is_dir():
            return candidate.resolve()
    raise FileNotFoundError(f"sweep directory {path}: not found as given ({given.resolve()}) "
                            f"nor in the project ({root / given})")


def headlines(runs: pd.DataFrame) -> list[str]:
    """The headline numbers that apply to the runs (some run has a value)."""
    ok = runs[runs["status"] == Status.OK]
    return [n for n in HEADLINES if n in ok and ok[n].notna().any()]


def summary(runs: pd.DataFrame) -> pd.DataFrame:
    """One row per job: its number, status, the kind of run, what was swept and the headline
    numbers that apply (the reason where a run failed)."""
    columns = ["job", "status", *[k for k in KINDS if k not in swept(runs)], *swept(runs),
               *headlines(runs), "error", "run_id"]
    return runs[list(dict.fromkeys(c for c in columns if c in runs))].reset_index(drop=True)


#: Panels per swept parameter at most: one per combination of the other swept values.
MAX_CUTS = 3


def plot_headlines(runs: pd.DataFrame, plt: Any = None) -> Any:
    """Each headline number (rows) against each swept parameter (columns), one line per
    differential. A parameter swept with others gets a panel per combination of their values
    (the first :data:`MAX_CUTS`; the table has every run). With nothing swept but the
    differential, one bar per differential. None if no run finished."""
    if plt is None:
        import matplotlib.pyplot as plt
    ok = runs[runs["status"] == Status.OK]
    metrics = headlines(runs)
    if ok.empty or not metrics:
        return None
    parameters = [p for p in swept(runs) if p not in KINDS]
    panels = [(x, cut) for x in parameters
              for cut in _cuts(ok, [p for p in parameters if p != x])] or [(None, {})]
    fig, axes = plt.subplots(len(metrics), len(panels), squeeze=False, constrained_layout=True,
                             figsize=(3.6 * len(panels) + 1.0, 2.4 * len(metrics) + 0.4))
    for row, metric in enumerate(metrics):
        for col, (parameter, cut) in enumerate(panels):
            ax = axes[row][col]
            ax.set_ylabel(metric, fontsize=8)
            if parameter is None:
                kinds = diffs_in_order(ok)
                values = [ok[ok["diff"] == d][metric].mean() for d in kinds]
                ax.bar(kinds, values, color=[DIFF_COLOURS.get(d, "#999999") for d in kinds])
                continue
            selected = ok
            for name, value in cut.items():
                selected = selected[selected[name] == value]
            for kind in diffs_in_order(selected):
                line = (selected[selected["diff"] == kind].groupby(parameter)[metric].mean()
                        .dropna().sort_index())
                ax.plot(line.index, line.values, "o-", ms=3, label=kind,
                        color=DIFF_COLOURS.get(kind))
            ax.set_xlabel(parameter, fontsize=8)
            ax.ticklabel_format(axis="y", useOffset=False)
            if row == 0:
                ax.set_title(", ".join(f"{k}={v:g}" for k, v in cut.items()), fontsize=8)
                if col == 0:
                    ax.legend(fontsize=7)
    return fig


def _cuts(runs: pd.DataFrame, others: list[str]) -> list[dict[str, Any]]:
    """The first :data:`MAX_CUTS` combinations of the ``others`` swept values ([{}] if none)."""
    if not others:
        return [{}]
    combos = runs[others].drop_duplicates().sort_values(others).head(MAX_CUTS)
    return [dict(zip(others, values, strict=True)) for values in combos.itertuples(index=False)]


def channels_figure(study: Study, jobs: list[int], channels: tuple[str, ...],
                    plt: Any = None) -> Any:
    """``channels`` of the chosen jobs (their ``job`` numbers) against time, one panel per
    channel, one line per job."""
    if plt is None:
        import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(channels), figsize=(5.0 * len(channels), 3.6),
                             squeeze=False, constrained_layout=True)
    for job in jobs:
        row = run_of(study, job)
        series = study.series(row)
        for ax, channel in zip(axes[0], channels, strict=True):
            ax.plot(series["time_s"], series[channel], label=label(study.runs, row),
                    color=DIFF_COLOURS.get(row["diff"]))
            ax.set(xlabel="time (s)", ylabel=channel)
    axes[0][0].legend(fontsize=7)
    return fig


def one_change_pair(runs: pd.DataFrame) -> tuple[int, int] | None:
    """Two finished jobs that differ in one swept parameter only, the differential first if
    it was swept (same manoeuvre, speed and the rest): the first such pair in job order;
    None if there is none."""
    ok = runs[runs["status"] == Status.OK]
    parameters = swept(ok)
    for changed in parameters:
        same = [p for p in parameters if p != changed]
        for _, group in (ok.groupby(same, dropna=False, sort=False) if same
                         else [(None, ok)]):
            if group[changed].nunique(dropna=False) > 1:
                first = group.iloc[0]
                other = group[group[changed] != first[changed]].iloc[0]
                return int(first["job"]), int(other["job"])
    return None


def run_of(study: Study, job: int) -> pd.Series:
    """The job row of job number ``job`` that finished (KeyError naming the jobs that did)."""
    ok = study.runs[study.runs["status"] == Status.OK]
    rows = ok[ok["job"] == job]
    if rows.empty:
        raise KeyError(f"job {job}: no finished run of that number; finished jobs: "
                       f"{', '.join(str(j) for j in ok['job'])}")
    return rows.iloc[0]


def label(runs: pd.DataFrame, row: pd.Series) -> str:
    """``job N: diff, parameter=value ...``: what sets the run apart in its sweep."""
    parts = [f"{p}={row[p]:g}" if isinstance(row[p], int | float) else f"{p}={row[p]}"
             for p in swept(runs) if p != "diff"]
    return f"job {row['job']}: {row['diff']}" + (", " + ", ".join(parts) if parts else "")


def compare(study: Study, job_a: int, job_b: int) -> pd.DataFrame:
    """Two runs side by side: what differs in their setup, and their headline numbers with
    the difference B - A."""
    a, b = run_of(study, job_a), run_of(study, job_b)
    rows = [{"": key, "A": a[key], "B": b[key], "B - A": ""}
            for key in dict.fromkeys([*KINDS, *swept(study.runs)])
            if key in a and a[key] != b[key]]
    for metric in headlines(study.runs):
        va, vb = float(a[metric]), float(b[metric])
        rows.append({"": metric, "A": fmt(va, 4), "B": fmt(vb, 4),
                     "B - A": fmt(vb - va, 4, sign=True)})
    return pd.DataFrame(rows).set_index("")


def difference_figure(study: Study, job_a: int, job_b: int, channel: str,
                      plt: Any = None) -> Any:
    """``channel`` of job B minus job A over the distance along the path (or over time for a
    run that does not cover distance), interpolated onto a common grid."""
    if plt is None:
        import matplotlib.pyplot as plt
    a, b = (study.series(run_of(study, j)) for j in (job_a, job_b))
    along = "distance_m" if min(a["distance_m"].max(), b["distance_m"].max()) > 1.0 \
        else "time_s"
    grid = np.linspace(0.0, min(a[along].max(), b[along].max()), 500)
    diff = (np.interp(grid, b[along], b[channel]) - np.interp(grid, a[along], a[channel]))
    fig, ax = plt.subplots(figsize=(6.5, 3.4), constrained_layout=True)
    ax.plot(grid, diff, color="#333333")
    ax.axhline(0.0, color="#999999", lw=0.8)
    ax.set(xlabel=along, ylabel=f"{channel}: job {job_b} - job {job_a}")
    return fig
