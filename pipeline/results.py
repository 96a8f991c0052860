"""The read side: a study's stored results as the report, the notebook and the catalogue read
them, every time series checked against its sha256 before use.

A job row (:mod:`pipeline.job.row`, written by :mod:`pipeline.launch.jobs`) is the run's kind,
its :class:`lsd_core.simulate.Summary` numbers and where its files are, then one column per
override the job was given (``diff.preload_n``): the columns beyond the spec are what was set,
and those taking more than one value are what was swept (:func:`swept`).

Imports only :mod:`pipeline.job` (and numpy, pandas): every reader builds on it.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from pipeline.job import storage
from pipeline.job.row import KINDS, ROW_COLUMNS, Status

#: What :func:`load_study` adds to each row: the verified time series and the sweep's folder.
READ_COLUMNS = ("timeseries_path", "timeseries_sha256", "sweep")


def overrides(columns: Iterable[str]) -> list[str]:
    """The override columns among a job table's ``columns``: every column beyond the row's
    spec and what the read side adds (in a study written by an older version, a summary
    number it no longer has is one too; it takes one value, NaN, so it is never swept)."""
    known = {*ROW_COLUMNS, *READ_COLUMNS}
    return [c for c in columns if c not in known]


def timeseries_file(summary: str | Path, row: Mapping[str, Any]) -> Path | None:
    """The time series of a row of ``summary`` (a sweep's ``summary.parquet`` or a job's
    own), whatever the working directory: its ``timeseries`` is relative to the summary's
    folder. None for a row without one (a failed job)."""
    path = row["timeseries"]
    return (Path(summary).resolve().parent / path) if path else None


def swept(runs: pd.DataFrame) -> list[str]:
    """The parameters the runs vary: ``diff`` and ``manoeuvre`` if they take more than one
    value, then each override column (:func:`overrides`) that does."""
    names = [k for k in KINDS if k in runs and runs[k].nunique() > 1]
    return names + [c for c in overrides(runs.columns) if runs[c].nunique(dropna=True) > 1]


@dataclass
class Study:
    """What the report reads: run rows, their time series, characteristics, and gaps."""

    runs: pd.DataFrame
    characteristics: dict[str, pd.DataFrame] = field(default_factory=dict)
    gaps: list[str] = field(default_factory=list)
    #: where several runs could fill a Table 1 cell or a figure's line: which one does
    choices: list[str] = field(default_factory=list)
    figure_formats: tuple[str, ...] = ("png",)
    _series: dict[str, pd.DataFrame] = field(default_factory=dict)
    #: each readable run's provenance, by its time series path (read once, by load_study)
    _provenance: dict[str, dict[str, Any]] = field(default_factory=dict)

    def run(self, manoeuvre: str, diff: str, speed: float | None = None) -> pd.Series | None:
        """The first ok run of a kind (and corner speed), or None (recorded as a gap). Where
        several ok runs qualify (a sweep over another parameter), the first in sweep and job
        order is used and the choice is recorded in :attr:`choices`."""
        rows = self.runs[(self.runs["manoeuvre"] == manoeuvre) & (self.runs["diff"] == diff)]
        if speed is not None:
            rows = rows[np.isclose(rows["speed_mps"], speed)]
        ok = rows[rows["status"] == Status.OK]
        if ok.empty:
            return None
        if len(ok) > 1:
            self.choices.append(choice_text(ok, manoeuvre, diff, speed))
        return ok.iloc[0]

    def series(self, row: pd.Series) -> pd.DataFrame:
        """The time series of a run, read once (its checksum was verified by
        :func:`load_study`)."""
        key = row["timeseries_path"]
        if key not in self._series:
            self._series[key] = storage.read_table(Path(key)).to_pandas()
        return self._series[key]

    def provenance(self, row: pd.Series) -> dict[str, Any]:
        """The provenance of a run with a time series (its config, code version, host)."""
        return self._provenance[row["timeseries_path"]]


def choice_text(ok: pd.DataFrame, manoeuvre: str, diff: str, speed: float | None) -> str:
    """The sentence that says which of several qualifying runs the paper's parts use."""
    where = f"{diff}, {manoeuvre}" + ("" if speed is None else f" at {speed:g} m/s")
    differing = [p for p in swept(ok) if p not in KINDS]
    first = ok.iloc[0]
    setup = ", ".join(f"{p}={first[p]:g}" if isinstance(first[p], int | float)
                      else f"{p}={first[p]}" for p in differing)
    varied = (f"differ in {', '.join(differing)}" if differing
              else f"have the same setup in {ok['sweep'].nunique()} sweeps")
    return (f"{where}: {len(ok)} runs {varied}; the paper's table and figures use job "
            f"{first['job']} of {first['sweep']}" + (f" ({setup})" if setup else "")
            + ", the first")


def load_study(dirs: list[Path]) -> Study:
    """Read sweep directories and a characteristics directory; verify what is read."""
    frames, gaps, chars, provenance = [], [], {}, {}
    for directory in dirs:
        if (directory / storage.LOCKING).is_file():
            chars.update(_load_characteristics(directory, gaps))
            continue
        if (directory / storage.TRIALS).is_file():
            continue  # a setup optimisation: its own section (pipeline/report/optimisation.py)
        summary = directory / storage.SUMMARY
        if not summary.is_file():
            gaps.append(f"{directory}: no {storage.SUMMARY} (not a sweep or characteristics "
                        "directory)")
            continue
        frame = storage.read_table(summary).to_pandas()
        paths, checksums = [], []
        for _, row in frame.iterrows():
            series = timeseries_file(summary, row)
            sha = None
            if series is not None:
                try:  # every file of the run checked against its checksum, once
                    prov = storage.load_provenance(series.parent)
                    sha = prov["sha256"][storage.TIMESERIES]
                    provenance[str(series)] = prov
                except storage.StoreError as err:
                    gaps.append(f"corrupt run {row['run_id']} ({row['diff']}, "
                                f"{row['manoeuvre']}): {err}")
            paths.append(str(series) if sha else "")
            checksums.append(sha)
        frame["timeseries_path"], frame["timeseries_sha256"] = paths, checksums
        frame.loc[frame["timeseries_sha256"].isna() & (frame["status"] == Status.OK),
                  "status"] = Status.CORRUPT.value
        frame["sweep"] = str(directory)
        for _, row in frame[frame["status"] != Status.OK].iterrows():
            if row["status"] == Status.FAILED:
                gaps.append(f"failed run {row['run_id'] or '-'} ({row['diff']}, "
                            f"{row['manoeuvre']}, {row['speed_mps']} m/s): {row['error']}")
        frames.append(frame)
    runs = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(
        columns=["manoeuvre", "diff", "speed_mps", "status"])
    return Study(runs, chars, gaps, _provenance=provenance)


def _load_characteristics(directory: Path, gaps: list[str]) -> dict[str, pd.DataFrame]:
    try:
        checksums = storage.read_provenance(directory)["sha256"]
        return {name: storage.read_table(directory / name, checksums[name]).to_pandas()
                for name in storage.CHARACTERISTICS}
    except (KeyError, storage.StoreError) as err:
        gaps.append(f"characteristics in {directory}: {err}")
        return {}
