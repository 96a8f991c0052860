"""Result storage: Parquet files written atomically, a content-addressed run store, checksums.

Store layout (``store_dir``, a config key; shared storage on a cluster)::

    <store_dir>/<run_id>/timeseries.parquet   one row per logged step, SI units in names
                         result.parquet       the run's summary numbers, one row
                         provenance.json      config, versions, git, sha256 of both files

A run directory is first written under a temporary name in ``store_dir`` and then renamed in
one step, so a reader sees a complete run or none; ``provenance.json`` is its last file and
carries the checksums that :func:`load_run` verifies. Two processes storing the same run id
at once both succeed: the first rename wins and the second discards its copy.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import socket
import tempfile
from collections.abc import Mapping
from dataclasses import asdict, fields
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from lsd_core.channels import CHANNELS, UNITS
from lsd_core.simulate import SimulationResult, Summary
from pipeline.job.arrow import array_from_numpy, table_from_pylist

#: The file names of a stored run, of a job or sweep summary, of a job's provenance.
TIMESERIES, RESULT, PROVENANCE = "timeseries.parquet", "result.parquet", "provenance.json"
SUMMARY = "summary.parquet"
#: The files of a characteristics folder (pipeline.characteristics).
CHARACTERISTICS = LOCKING, FRICTION, VISCOSITY = (
    "locking_tables.parquet", "plate_friction.parquet", "vc_viscosity.parquet")
#: The files of a setup optimisation's sweep folder (pipeline.optimise); its log holds what
#: its last finish printed.
STUDY_DB, TRIALS, RESULTS, REFERENCES, OPTIMISE_LOG = (
    "optuna.db", "trials.parquet", "optimization_results.yaml", "references.parquet",
    "optimise.log")
#: Hex digits of a run id (its directory name in the store; pipeline.job.identity makes them).
RUN_ID_LENGTH = 16
#: Units of the named columns (channels and summary numbers); other columns (swept overrides)
#: get theirs from the suffix of their name.
_UNITS = {**UNITS, **{f.name: f.metadata["unit"] for f in fields(Summary)}}
_UNIT_SUFFIXES = (("_mps2", "m/s^2"), ("_radps", "rad/s"), ("_mps", "m/s"), ("_rad", "rad"),
                  ("_nm", "N m"), ("_n", "N"), ("_s", "s"), ("_m", "m"))


class StoreError(RuntimeError):
    """A stored file that is missing, unreadable, fails its checksum or cannot be written;
    the message names the path."""

    reason: str = ""


def unit_of(column: str) -> str:
    """The SI unit of a column: from the channel and summary specs, else from the suffix of its
    name ('1' for a ratio)."""
    if column in _UNITS:
        return _UNITS[column]
    for suffix, unit in _UNIT_SUFFIXES:
        if column.rsplit(".", 1)[-1].endswith(suffix):
            return unit
    return "1"


def sha256_file(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _tmp_path(path: Path) -> Path:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    return Path(tmp)


def _cannot_write(path: Path, err: OSError | StoreError, what: str = "write") -> StoreError:
    """The one-line error for a failed write; ``reason`` keeps the system's words."""
    reason = getattr(err, "reason", "") or getattr(err, "strerror", "") or str(err)
    error = StoreError(f"{path}: cannot {what} ({reason})")
    error.reason = reason
    return error


def write_atomic(path: Path, write: Any) -> None:
    """Call ``write(tmp_path)``, fsync, then rename onto ``path``; no partial file remains.

    A failure to write (unwritable directory, full disk) is a :class:`StoreError` naming
    ``path``.
    """
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = _tmp_path(path)
    except OSError as err:
        raise _cannot_write(path, err) from None
    try:
        write(tmp)
        os.chmod(tmp, 0o644)
        with open(tmp, "rb") as handle:
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except OSError as err:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise _cannot_write(path, err) from None
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise


def write_bytes(path: Path, data: bytes | memoryview, sync: bool = True) -> None:
    """:func:`write_atomic` of bytes in memory: one open, written, fsynced, renamed.

    ``sync=False`` skips the fsync, for a file that is a view of results stored elsewhere
    (a job's summary row: after a power loss the sweep's rerun rewrites it); it is still
    renamed into place whole, so no process ever reads it half-written."""
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    except FileNotFoundError:
        write_atomic(path, lambda tmp: Path(tmp).write_bytes(data))  # makes the folder
        return
    except OSError as err:
        raise _cannot_write(path, err) from None
    try:
        try:
            _write_all(fd, data)
            os.fchmod(fd, 0o644)
            if sync:
                os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, path)
    except OSError as err:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise _cannot_write(path, err) from None
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def _write_all(fd: int, data: bytes | memoryview) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]


#: Parquet encoding (measured in benchmarks/: a 1,300-row run writes in half the time of zstd
#: with dictionaries, in a smaller file): LZ4 pages, no dictionaries (measured values seldom
#: repeat) and BYTE_STREAM_SPLIT for floating-point columns (their bytes grouped, so the
#: compressor sees the slowly varying exponents together); no column statistics (a file is
#: one row group, read whole, so a reader has nothing to skip with them: they were a quarter
#: of a run's write time). Readable by pyarrow, pandas, DuckDB and polars.
COMPRESSION = "lz4"


def parquet_bytes(table: pa.Table) -> memoryview:
    """A table as a Parquet file in memory (one row group, see :data:`COMPRESSION`); it is
    written in one call (pyarrow's many small writes to a file cost more than encoding)."""
    floats = [f.name for f in table.schema if pa.types.is_floating(f.type)]
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink, compression=COMPRESSION, use_dictionary=False,
                   column_encoding=dict.fromkeys(floats, "BYTE_STREAM_SPLIT"),
                   write_statistics=False)
    return memoryview(sink.getvalue())


def write_table(table: pa.Table, path: Path, sync: bool = True) -> None:
    """Write a Parquet file atomically (:func:`parquet_bytes`, :func:`write_bytes`)."""
    write_bytes(path, parquet_bytes(table), sync)


def json_bytes(data: Mapping[str, Any]) -> bytes:
    return (json.dumps(data, indent=2, sort_keys=True, default=str) + "\n").encode()


def write_json(data: Mapping[str, Any], path: Path) -> None:
    write_bytes(path, json_bytes(data))


def units_json(columns: list[str]) -> bytes:
    """The ``units`` Parquet metadata entry: {column: SI unit} as JSON."""
    return json.dumps({name: unit_of(name) for name in columns}).encode()


def _metadata(run_id: str, config: Mapping[str, Any], columns: list[str]) -> dict:
    return {b"run_id": run_id.encode(), b"units": _units_json(tuple(columns)),
            b"config": json.dumps(config, sort_keys=True).encode()}


@lru_cache(maxsize=64)
def _units_json(columns: tuple[str, ...]) -> bytes:
    return units_json(list(columns))


#: The stored time series' columns and types (lsd_core.channels)
TIMESERIES_SCHEMA = pa.schema([(c.name, pa.from_numpy_dtype(np.dtype(c.dtype)))
                               for c in CHANNELS])


def timeseries_table(result: SimulationResult, run_id: str,
                     config: Mapping[str, Any]) -> pa.Table:
    """The time series as an Arrow table with units, run id and config in its metadata."""
    schema = TIMESERIES_SCHEMA.with_metadata(
        _metadata(run_id, config, TIMESERIES_SCHEMA.names))
    return pa.Table.from_arrays([array_from_numpy(result.channels[c.name]) for c in CHANNELS],
                                schema=schema)


def result_row(result: SimulationResult) -> dict[str, Any]:
    """The run's summary numbers and counters as one flat row."""
    row = asdict(result.summary)
    row.update(steps=result.steps, derivative_evaluations=result.derivative_evaluations,
               events=json.dumps(result.events))
    return row


def table_from_rows(rows: list[dict[str, Any]], run_id: str = "",
                    config: Mapping[str, Any] | None = None) -> pa.Table:
    table = table_from_pylist(rows)
    return table.replace_schema_metadata(_metadata(run_id, config or {}, table.column_names))


def store_run(store_dir: Path, run_id: str, result: SimulationResult,
              config: Mapping[str, Any], provenance: Mapping[str, Any]) -> Path:
    """Store one run under ``store_dir/run_id`` (atomically, see module docstring)."""
    final = store_dir / run_id
    try:
        store_dir.mkdir(parents=True, exist_ok=True)
        _discard_stale_staging(store_dir)
        staging = Path(tempfile.mkdtemp(dir=store_dir, prefix=_staging_prefix(run_id),
                                        suffix=".tmp"))
    except OSError as err:
        raise _cannot_write(final, err, "store the run") from None
    try:
        files = {TIMESERIES: parquet_bytes(timeseries_table(result, run_id, config)),
                 RESULT: parquet_bytes(table_from_rows([result_row(result)], run_id, config))}
        checksums = {name: hashlib.sha256(data).hexdigest() for name, data in files.items()}
        files[PROVENANCE] = json_bytes({**provenance, "run_id": run_id, "config": config,
                                        "sha256": checksums})
        _write_synced(staging, files)
        try:
            os.rename(staging, final)
        except OSError:
            if not (final / PROVENANCE).is_file():
                raise
            shutil.rmtree(staging)  # stored meanwhile by another process
    except (OSError, StoreError) as err:
        shutil.rmtree(staging, ignore_errors=True)
        raise _cannot_write(final, err, "store the run") from None
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return final


def _write_synced(folder: Path, files: dict[str, bytes | memoryview]) -> None:
    """Write new files into ``folder`` (a staging directory: the rename of the directory is
    the atomic step), then fsync them one after another (no file created between the
    fsyncs, so the journal commits once)."""
    fds = []
    try:
        for name, data in files.items():
            fds.append(os.open(folder / name, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644))
            _write_all(fds[-1], data)
        for fd in fds:
            os.fsync(fd)
    finally:
        for fd in fds:
            os.close(fd)


def _staging_prefix(run_id: str, pid: int | None = None) -> str:
    """Staging directories are named after the run, host and process that write them."""
    return f".{run_id}.{socket.gethostname()}.{os.getpid() if pid is None else pid}."


def _discard_stale_staging(store_dir: Path) -> None:
    """Remove the staging directories left in ``store_dir`` by processes of this host that no
    longer run (a killed sweep); those of live processes and other hosts are left alone.
    Once per store in a process (a listing of a large store is not free)."""
    if store_dir in _CLEANED:
        return
    _CLEANED.add(store_dir)
    host = socket.gethostname()
    for staging in store_dir.glob(".*.tmp"):
        # .<run id>.<host>.<pid>.<random>.tmp (_staging_prefix and mkdtemp)
        parts = staging.name[1:-len(".tmp")].split(".", 1)
        if len(parts) != 2 or len(parts[0]) != RUN_ID_LENGTH:
            continue
        rest = parts[1].rsplit(".", 2)
        if len(rest) == 3 and rest[0] == host and rest[1].isdigit() \
                and not _alive(int(rest[1])):
            shutil.rmtree(staging, ignore_errors=True)


_CLEANED: set[Path] = set()


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    return True


def read_provenance(run_dir: Path) -> dict[str, Any]:
    """The provenance of a stored run as written (its checksums not checked)."""
    path = run_dir / PROVENANCE
    try:
        provenance = json.loads(path.read_text())
        provenance["sha256"]
    except (OSError, ValueError, KeyError, TypeError) as err:
        raise StoreError(f"{path}: unreadable provenance ({err})") from None
    return provenance


def load_provenance(run_dir: Path) -> dict[str, Any]:
    """The provenance of a stored run, after checking its files against its checksums."""
    provenance = read_provenance(run_dir)
    checksums = provenance["sha256"]
    for name, expected in checksums.items():
        file = run_dir / name
        if not file.is_file():
            raise StoreError(f"{file}: missing")
        if sha256_file(file) != expected:
            raise StoreError(f"{file}: checksum mismatch (altered or truncated)")
    return provenance


def verified_provenance(run_dir: Path) -> dict[str, Any] | None:
    """The provenance of a stored run that passes its checksums; None if absent or corrupt."""
    if not (run_dir / PROVENANCE).is_file():
        return None
    try:
        return load_provenance(run_dir)
    except StoreError:
        return None


def discard_run(store_dir: Path, run_id: str) -> None:
    """Move a corrupt stored run aside (renamed, kept for inspection) so it can be redone."""
    run_dir = store_dir / run_id
    if run_dir.exists():
        aside = Path(tempfile.mkdtemp(dir=store_dir, prefix=f".{run_id}.corrupt."))
        os.rename(run_dir, aside / run_id)


def read_table(path: Path, checksum: str | None = None) -> pa.Table:
    """Read a Parquet file, checking its sha256 first when given; errors name the path.

    The file is read directly, not through pyarrow's dataset layer, which costs 2-3x more per
    small file (a sweep summary reads one per job); its one row group (:func:`parquet_bytes`)
    as such, a quarter quicker than the whole file's read of a one-row table."""
    if checksum is not None and (not path.is_file() or sha256_file(path) != checksum):
        raise StoreError(f"{path}: missing or checksum mismatch (altered or truncated)")
    try:
        with pq.ParquetFile(path) as file:
            if file.num_row_groups == 1:
                return file.read_row_group(0, use_threads=False)
            return file.read(use_threads=False)
    except (OSError, pa.ArrowException) as err:
        raise StoreError(f"{path}: unreadable ({err})") from None


def link_or_copy(source: Path, target: Path) -> None:
    """Place ``source`` at ``target`` atomically (hard link where possible, else a copy).

    A target that already is ``source`` (a rerun's cache hit) is left alone: renaming a hard
    link onto another link of the same file does nothing (POSIX rename), which would leave
    the temporary link behind.
    """
    with contextlib.suppress(OSError):
        if target.exists() and os.path.samefile(source, target):
            return
    try:
        os.link(source, target)  # the usual case: a new job directory
        return
    except FileExistsError:
        pass
    except OSError:
        write_atomic(target, lambda tmp: shutil.copyfile(source, tmp))  # no hard links here
        return
    tmp = target.with_name(f".{target.name}.{os.getpid()}.tmp")  # replace what is there
    try:
        os.link(source, tmp)
        os.replace(tmp, target)
    except OSError as err:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise _cannot_write(target, err) from None

