"""A job row's spec: its columns and its outcome, as :mod:`pipeline.launch.jobs` writes it and
:mod:`pipeline.results` reads it (the columns beyond the spec are the job's overrides)."""

from __future__ import annotations

from dataclasses import fields
from enum import StrEnum

from lsd_core.simulate import Summary


class Status(StrEnum):
    """A job row's outcome (a ``str``: it compares equal to the stored text)."""

    OK = "ok"  # the run finished
    FAILED = "failed"  # bad input or a failed simulation: ``error`` says why
    CORRUPT = "corrupt"  # read side only: an ok run whose time series fails its checksum


#: Job-row columns that name a run's kind rather than a swept value.
KINDS = ("diff", "manoeuvre")
#: The numbers and texts of a run's summary in a job row (all of :class:`Summary` but the
#: status and error, which the row has in its own place).
RESULT_COLUMNS = tuple(f.name for f in fields(Summary) if f.name not in ("status", "error"))
#: Its text columns ("" in the row of a job that did not run); the others are numbers (NaN).
TEXT_COLUMNS = tuple(f.name for f in fields(Summary) if f.type is str
                     and f.name in RESULT_COLUMNS)
#: A job row's columns, in order, before its overrides: the job's number, run id, status and
#: error, its kind and target speed, the summary, its time series (relative to the summary's
#: folder, :func:`pipeline.results.timeseries_file`) and whether the run was reused from the
#: store.
ROW_COLUMNS = ("job", "run_id", "status", "error", *KINDS, "speed_mps", *RESULT_COLUMNS,
               "timeseries", "cache_hit")
