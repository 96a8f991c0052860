"""The catalogue of every run: sweeps and stored runs under a folder, queried with DuckDB.

    python -m pipeline.runs [--root DIR] list
    python -m pipeline.runs [--root DIR] query "SELECT diff, min(manoeuvre_time_s) FROM jobs
                                                GROUP BY diff"
    python -m pipeline.runs [--root DIR] compare RUN_A RUN_B

``DIR`` (default ``outputs/``, found as :func:`pipeline.explore.sweep_dir` finds a sweep) is
searched for sweep summaries (a ``summary.parquet`` beside numbered job folders) and run
stores (``<run_id>/result.parquet`` with its ``provenance.json``). DuckDB reads the Parquet
files where they lie, into two views:

- ``jobs``: every job row of every sweep (the sweep summary's columns, missing ones NULL),
  with ``sweep`` (its folder) and ``timeseries_file`` (the run's time series, absolute);
- ``runs``: every stored run once, its summary numbers with ``run_id`` and ``run_dir``;

and the table macro ``series(path)`` reads a time series: ``SELECT time_s, speed_mps FROM
series('<timeseries_file>')``. The same run in two sweeps is one run id in both. Read only:
nothing under ``DIR`` is written. A bad query or an unknown run id is one line, exit 2.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import duckdb
import pandas as pd

from lsd_core.simulate import SUMMARY_NUMBERS
from pipeline.explore import sweep_dir
from pipeline.job import storage
from pipeline.results import overrides

#: The columns ``list`` shows of a job row, where the sweeps have them (the overrides come
#: after the run's kind).
LIST_COLUMNS = ("sweep", "job", "run_id", "status", "diff", "manoeuvre", "speed_mps")
#: What the ``jobs`` view adds to a job row.
VIEW_COLUMNS = ("sweep", "timeseries_file")


class CatalogueError(Exception):
    """A catalogue request that cannot be answered; ``str()`` is one line."""


def sweep_summaries(root: Path) -> list[Path]:
    """The sweep summaries under ``root``: a ``summary.parquet`` whose folder holds numbered
    job folders (a job's own one-row summary lies beside its time series)."""
    return sorted(p for p in root.rglob(storage.SUMMARY)
                  if not (p.parent / storage.TIMESERIES).exists()
                  and any(d.is_dir() and d.name.isdigit() for d in p.parent.iterdir()))


def stored_results(root: Path) -> list[Path]:
    """The ``result.parquet`` of every run in a store under ``root`` (a run folder named by
    its id, with its provenance)."""
    return sorted(p for p in root.rglob(storage.RESULT)
                  if len(p.parent.name) == storage.RUN_ID_LENGTH
                  and (p.parent / storage.PROVENANCE).is_file()
                  and not (p.parent / storage.SUMMARY).exists())


def _sql_list(paths: list[Path]) -> str:
    return "[" + ", ".join("'" + str(p).replace("'", "''") + "'" for p in paths) + "]"


def connect(root: Path) -> duckdb.DuckDBPyConnection:
    """An in-memory DuckDB with the ``jobs`` and ``runs`` views and the ``series`` macro."""
    sweeps, results = sweep_summaries(root), stored_results(root)
    if not sweeps and not results:
        raise CatalogueError(f"{root}: no sweep summary and no stored run under it")
    con = duckdb.connect()
    if sweeps:
        con.execute(f"""
            CREATE VIEW jobs AS SELECT * EXCLUDE (filename),
                parse_dirpath(filename) AS sweep,
                CASE WHEN timeseries <> '' THEN parse_dirpath(filename) || '/' || timeseries
                END AS timeseries_file
            FROM read_parquet({_sql_list(sweeps)}, union_by_name = true, filename = true)""")
    else:
        con.execute("CREATE VIEW jobs AS SELECT NULL::VARCHAR AS run_id WHERE false")
    if results:
        con.execute(f"""
            CREATE VIEW runs AS SELECT parse_filename(parse_dirpath(filename)) AS run_id,
                * EXCLUDE (filename), parse_dirpath(filename) AS run_dir
            FROM read_parquet({_sql_list(results)}, union_by_name = true, filename = true)""")
    else:
        con.execute("CREATE VIEW runs AS SELECT NULL::VARCHAR AS run_id WHERE false")
    con.execute("CREATE MACRO series(path) AS TABLE SELECT * FROM read_parquet(path)")
    return con


def query(con: duckdb.DuckDBPyConnection, sql: str) -> pd.DataFrame:
    """The result of ``sql`` as a frame; DuckDB's error as a one-line CatalogueError."""
    try:
        return con.execute(sql).df()
    except duckdb.Error as err:
        raise CatalogueError(str(err).splitlines()[0]) from None


def listing(con: duckdb.DuckDBPyConnection) -> pd.DataFrame:
    """Every job row: where it is, its run, what was swept, the headline numbers it has."""
    frame = query(con, "SELECT * FROM jobs ORDER BY sweep, job")
    swept = [c for c in overrides(frame.columns)
             if c not in VIEW_COLUMNS and frame[c].notna().any()]
    numbers = [n for n in SUMMARY_NUMBERS if n in frame and frame[n].notna().any()
               and n != "end_time_s"]
    columns = [c for c in LIST_COLUMNS if c in frame] + swept + numbers
    return frame[columns]


def _run_dir(con: duckdb.DuckDBPyConnection, run_id: str, root: Path) -> tuple[str, Path]:
    """The full id and a folder holding the run's provenance: a job folder or the store's."""
    found = query(con, f"""
        SELECT DISTINCT run_id, parse_dirpath(timeseries_file) AS dir FROM jobs
            WHERE starts_with(run_id, '{run_id.replace("'", "''")}') AND timeseries_file IS NOT NULL
        UNION ALL SELECT DISTINCT run_id, run_dir AS dir FROM runs
            WHERE starts_with(run_id, '{run_id.replace("'", "''")}')""")
    ids = sorted(set(found["run_id"])) if not found.empty and run_id else []
    if not ids:
        raise CatalogueError(f"run id {run_id!r}: not found in the sweeps or stores under "
                             f"{root}")
    if len(ids) > 1:
        raise CatalogueError(f"run id {run_id!r}: ambiguous under {root} ({', '.join(ids)})")
    return ids[0], Path(found[found["run_id"] == ids[0]]["dir"].iloc[0])


def _flatten(config: Mapping[str, Any], prefix: str = "") -> Iterator[tuple[str, Any]]:
    for key, value in config.items():
        if isinstance(value, Mapping):
            yield from _flatten(value, f"{prefix}{key}.")
        else:
            yield f"{prefix}{key}", value


def compare(con: duckdb.DuckDBPyConnection, run_a: str, run_b: str,
            root: Path) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Two runs side by side: the config keys whose values differ, and every summary number
    either has (with B - A)."""
    (id_a, dir_a), (id_b, dir_b) = _run_dir(con, run_a, root), _run_dir(con, run_b, root)
    configs = [dict(_flatten(storage.read_provenance(d)["config"])) for d in (dir_a, dir_b)]
    keys = sorted(set(configs[0]) | set(configs[1]))
    config = pd.DataFrame(
        [(k, json.dumps(configs[0].get(k)), json.dumps(configs[1].get(k))) for k in keys
         if configs[0].get(k) != configs[1].get(k)], columns=["key", id_a, id_b])
    rows = [storage.read_table(d / storage.RESULT).to_pylist()[0] for d in (dir_a, dir_b)]
    numbers = pd.DataFrame(
        [(n, rows[0].get(n), rows[1].get(n)) for n in SUMMARY_NUMBERS
         if pd.notna(rows[0].get(n)) or pd.notna(rows[1].get(n))],
        columns=["number", id_a, id_b])
    numbers["B - A"] = numbers[id_b] - numbers[id_a]
    return config, numbers


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--root", default="outputs",
                        help="folder searched for sweeps and stores (default: outputs)")
    commands = parser.add_subparsers(dest="command", required=True)
    commands.add_parser("list", help="every job of every sweep")
    sql = commands.add_parser("query", help="SQL over the jobs and runs views")
    sql.add_argument("sql")
    pair = commands.add_parser("compare", help="two runs' configs and numbers")
    pair.add_argument("run_a")
    pair.add_argument("run_b")
    args = parser.parse_args(argv)
    try:
        root = sweep_dir(args.root)
        con = connect(root)
        if args.command == "list":
            tables = [listing(con)]
        elif args.command == "query":
            tables = [query(con, args.sql)]
        else:
            tables = list(compare(con, args.run_a, args.run_b, root))
    except (CatalogueError, FileNotFoundError, storage.StoreError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    with pd.option_context("display.max_rows", None, "display.max_columns", None,
                           "display.width", 200):
        for table in tables:
            print(table.to_string(index=False) if not table.empty else "(no rows)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
