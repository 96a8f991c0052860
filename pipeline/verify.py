"""Reproducibility check: re-simulate every stored run of a sweep and compare it channel by channel.

``python -m pipeline.verify SWEEP_DIR [--tolerance X]`` checks each job's files against the
sha256 in its provenance, rebuilds its inputs from the stored config, simulates again and
compares every time-series channel (largest absolute difference) and the summary numbers.
Identical code and config give identical numbers, so the default tolerance is 0. It prints
one line per run with its worst channel and exits 1 on any mismatch or corrupt file.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import OmegaConf

from lsd_core.simulate import SUMMARY_NUMBERS
from pipeline.build import build_inputs, manoeuvre_files, tir_path
from pipeline.job import storage
from pipeline.job.identity import code_digest
from pipeline.results import timeseries_file


@dataclass(frozen=True)
class Check:
    """The outcome for one job."""

    job: int
    run_id: str
    ok: bool
    worst_channel: str
    max_difference: float
    note: str


def verify_run(job_dir: Path, tolerance: float) -> tuple[bool, str, float, str]:
    """(ok, worst channel, its max |difference|, note) for one job directory."""
    try:
        provenance = storage.load_provenance(job_dir)
        stored = storage.read_table(job_dir / storage.TIMESERIES,
                                    provenance["sha256"][storage.TIMESERIES]).to_pydict()
        result_row = storage.read_table(job_dir / storage.RESULT,
                                        provenance["sha256"][storage.RESULT]).to_pylist()[0]
    except storage.StoreError as err:
        return False, "-", math.nan, f"corrupt: {err}"
    physics: dict[str, Any] = {k: dict(v) for k, v in provenance["config"].items()}
    tir_sha = physics["tyre"].pop("tir_sha256")
    if storage.sha256_file(tir_path(physics["tyre"])) != tir_sha:
        return False, "-", math.nan, f"tyre file {physics['tyre']['tir_file']} has changed"
    for key, path in manoeuvre_files(physics["manoeuvre"]).items():
        stored_sha = physics["manoeuvre"].pop(f"{key}_sha256", None)  # None: stored before
        if stored_sha is not None and storage.sha256_file(path) != stored_sha:
            return False, "-", math.nan, f"manoeuvre file {path} has changed"
    result = build_inputs(OmegaConf.create(physics)).simulate()
    worst, worst_diff = "-", 0.0
    for name, values in result.channels.items():
        if name not in stored:  # a channel the stored run predates
            continue
        old = np.asarray(stored[name], dtype=float)
        new = np.asarray(values, dtype=float)
        diff = math.inf if old.shape != new.shape else float(
            np.max(np.abs(np.nan_to_num(new - old, nan=0.0)), initial=0.0))
        if diff > worst_diff or worst == "-":
            worst, worst_diff = name, diff
    for name in SUMMARY_NUMBERS:
        if name not in result_row:  # a number the stored run predates
            continue
        a, b = result_row[name], getattr(result.summary, name)
        diff = 0.0 if (math.isnan(a) and math.isnan(b)) else abs(a - b)
        if diff > worst_diff:
            worst, worst_diff = name, diff
    note = "" if provenance.get("code_digest") in (None, code_digest()) else \
        "code changed since the run was stored"
    return worst_diff <= tolerance, worst, worst_diff, note


def verify_sweep(sweep_dir: Path, tolerance: float = 0.0) -> list[Check]:
    """Check every job of a sweep that has a stored run."""
    checks = []
    summary = sweep_dir / storage.SUMMARY
    for row in storage.read_table(summary).to_pylist():
        series = timeseries_file(summary, row)
        if not row["run_id"] or series is None:
            checks.append(Check(row["job"], "-", True, "-", math.nan,
                                f"no stored run ({row['error']})"))
            continue
        ok, worst, diff, note = verify_run(series.parent, tolerance)
        checks.append(Check(row["job"], row["run_id"], ok, worst, diff, note))
    return checks


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep_dir", type=Path)
    parser.add_argument("--tolerance", type=float, default=0.0,
                        help="largest allowed absolute difference per channel (default 0)")
    args = parser.parse_args(argv)
    checks = verify_sweep(args.sweep_dir, args.tolerance)
    print(f"{'job':>4} {'run id':16} {'result':8} {'worst channel':34} {'max |diff|':>11}  note")
    for c in checks:
        print(f"{c.job:>4} {c.run_id:16} {'ok' if c.ok else 'MISMATCH':8} "
              f"{c.worst_channel:34} {c.max_difference:11.3g}  {c.note}")
    bad = [c for c in checks if not c.ok]
    print(f"{len(checks)} runs, {len(bad)} mismatched or corrupt")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
