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


def job_dirs(sweep_dir: Path) -> list[Path]:
    """The sweep's job directories in job-number order."""
    dirs = [p for p in sweep_dir.iterdir() if p.is_dir() and p.name.isdigit()]
    return sorted(dirs, key=lambda p: int(p.name))


def _in_sweep(job_dir: Path, table: pa.Table) -> pa.Table:
    """A job's row as the sweep's: its time series path relative to the sweep folder (the
    job's own summary gives it relative to the job's folder; one written before that gave it
    relative to the sweep's already, ``<job>/timeseries.parquet``, and is kept)."""
    paths = [f"{job_dir.name}/{p}" if p and "/" not in p else p
             for p in table["timeseries"].to_pylist()]
    return table.set_column(table.schema.get_field_index("timeseries"), "timeseries",
                            array_from_list(paths).cast(pa.string()))


def collect(sweep_dir: Path) -> pa.Table:
    """Every job's summary row (jobs without one, e.g. killed, are absent), its time series
    path relative to the sweep folder."""
    tables = [_in_sweep(d, storage.read_table(d / SUMMARY)) for d in job_dirs(sweep_dir)
              if (d / SUMMARY).is_file()]
    if not tables:
        raise storage.StoreError(f"{sweep_dir}: no job summaries")
    table = pa.concat_tables([t.replace_schema_metadata(None) for t in tables],
                             promote_options="default")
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
