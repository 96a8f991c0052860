"""Sweep aggregation: the job rows of a sweep directory as one ``summary.parquet``.

``python -m pipeline.job.aggregate SWEEP_DIR`` rebuilds it by hand (e.g. after a killed sweep).
Rows are sorted by job number (the numbered job directories, not their string order).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pyarrow as pa

from pipeline.job import storage
from pipeline.job.arrow import array_from_list
from pipeline.job.storage import SUMMARY

#: The file in a sweep folder that holds the job count of the sweep that last started there.
JOBS_TOTAL = ".jobs_total"


def sweep_jobs(sweep_dir: Path) -> int | None:
    """The job count of the sweep that last started in ``sweep_dir`` (None: not recorded)."""
    path = sweep_dir / JOBS_TOTAL
    text = path.read_text().strip() if path.is_file() else ""
    return int(text) if text.isdigit() else None


def job_dirs(sweep_dir: Path) -> list[Path]:
    """The sweep's job directories in job-number order: those of the jobs 0 .. n - 1 of the
    sweep that last started there (:func:`sweep_jobs`; higher-numbered folders are an earlier,
    larger sweep's into the same folder), or every one where the count is not recorded."""
    jobs = sweep_jobs(sweep_dir)
    dirs = [p for p in sweep_dir.iterdir() if p.is_dir() and p.name.isdigit()
            and (jobs is None or int(p.name) < jobs)]
    return sorted(dirs, key=lambda p: int(p.name))


def _in_sweep(folders: list[str], table: pa.Table) -> pa.Table:
    """The jobs' rows as the sweep's, ``folders`` naming each row's job folder: each time
    series path relative to the sweep folder (a job's own summary gives it relative to the
    job's folder; one written before that gave it relative to the sweep's already,
    ``<job>/timeseries.parquet``, and is kept)."""
    paths = [f"{folder}/{p}" if p and "/" not in p else p
             for folder, p in zip(folders, table["timeseries"].to_pylist(), strict=True)]
    return table.set_column(table.schema.get_field_index("timeseries"), "timeseries",
                            array_from_list(paths).cast(pa.string()))


def collect(sweep_dir: Path) -> pa.Table:
    """Every job's summary row (jobs without one, e.g. killed, are absent; the sweep's own jobs
    alone: :func:`job_dirs`), its time series path relative to the sweep folder."""
    dirs = [d for d in job_dirs(sweep_dir) if (d / SUMMARY).is_file()]
    if not dirs:
        raise storage.StoreError(f"{sweep_dir}: no job summaries")
    tables = [storage.read_table(d / SUMMARY).replace_schema_metadata(None) for d in dirs]
    folders = [d.name for d, t in zip(dirs, tables, strict=True) for _ in range(t.num_rows)]
    table = _in_sweep(folders, pa.concat_tables(tables, promote_options="default"))
    return table.sort_by("job")


def write_sweep_summary(sweep_dir: Path) -> pa.Table:
    table = collect(sweep_dir)
    storage.write_table(table, sweep_dir / SUMMARY)
    return table


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep_dir", type=Path)
    table = write_sweep_summary(parser.parse_args(argv).sweep_dir)
    print(f"{table.num_rows} jobs")


if __name__ == "__main__":
    main()
