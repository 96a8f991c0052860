"""One study job (compose -> build -> simulate or reuse -> store) and the end-of-sweep summary.

A job never raises in a multirun: bad input and failed simulations become a ``failed`` row,
so every other job completes and the sweep summary is written (Hydra skips
``on_multirun_end`` after a raising job). In a single run, bad input is one line on stderr and
exit status 2 (the traceback with ``HYDRA_FULL_ERROR=1``); a failed simulation exits 1.
"""

from __future__ import annotations

import logging
import math
import os
import sys
import time
from pathlib import Path
from typing import Any

from hydra.core.hydra_config import HydraConfig
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.experimental.callback import Callback
from hydra.types import RunMode
from hydra.utils import to_absolute_path
from omegaconf import DictConfig, OmegaConf

from pipeline.build import PHYSICS_GROUPS
from pipeline.job import aggregate, storage
from pipeline.job.identity import physics_config
from pipeline.job.row import RESULT_COLUMNS, ROW_COLUMNS, TEXT_COLUMNS, Status
from pipeline.job.run import INPUT_ERRORS, stored_run
from pipeline.job.storage import SUMMARY
from pipeline.launch import cli
from pipeline.launch.launcher import task_plain
from pipeline.launch.sweeper import parse_override

log = logging.getLogger("lsd_study")
def swept_overrides(cfg: DictConfig, task_overrides: list[str]) -> dict[str, Any]:
    """The job's physics overrides, each with its value as composed (typed by the schema).

    Group choices (``diff=vcp``) give the option name; presets, Hydra and storage keys are
    left out.
    """
    values: dict[str, Any] = {}
    for override in map(parse_override, task_overrides):
        key = override.key_or_group
        if key.split(".")[0] not in PHYSICS_GROUPS or override.is_delete():
            continue
        if "." in key:
            value = OmegaConf.select(cfg, key)
            values[key] = value if isinstance(value, int | float | str | bool) else str(value)
        else:
            values[key] = str(override.value())
    return values


def run_job(cfg: DictConfig) -> dict[str, Any]:
    """Run or reuse one simulation, store it and write the job's ``summary.parquet`` row."""
    started = time.perf_counter()
    hydra_cfg = HydraConfig.get()
    multirun = hydra_cfg.mode == RunMode.MULTIRUN
    out_dir = Path(hydra_cfg.runtime.output_dir)
    sweep_dir = Path(to_absolute_path(hydra_cfg.sweep.dir)) if multirun else out_dir
    overrides = swept_overrides(cfg, hydra_cfg.overrides.task)
    row: dict[str, Any] = {
        "job": hydra_cfg.job.num if multirun else 0, "run_id": "", "status": Status.FAILED.value,
        "error": "", "diff": cfg.diff.get("kind"), "manoeuvre": cfg.manoeuvre.get("kind"),
        "speed_mps": _target_speed(cfg),
        **{name: "" if name in TEXT_COLUMNS else math.nan for name in RESULT_COLUMNS},
        "timeseries": "", "cache_hit": False,
        **{k: v for k, v in overrides.items() if k not in ROW_COLUMNS},
    }
    try:
        row.update(_simulate_or_reuse(cfg, out_dir))
    except INPUT_ERRORS as err:
        if not multirun:
            if os.environ.get("HYDRA_FULL_ERROR") == "1":
                raise
            print(f"error: {err}", file=sys.stderr)
            sys.exit(2)
        row["error"] = str(err).splitlines()[0]
    except Exception as err:  # a sweep must survive one bad point; the log has the trace
        if not multirun:
            raise
        log.exception("job %s failed", row["job"])
        row["error"] = f"internal error: {type(err).__name__}: {err}".splitlines()[0]
    # a view of the stored run (rewritten by a rerun), so not fsynced (storage.write_bytes)
    storage.write_table(storage.table_from_rows([row], row["run_id"]), out_dir / SUMMARY,
                        sync=False)
    line = _progress_line(row, overrides, sweep_dir if multirun else None,
                          time.perf_counter() - started)
    # a single run says where its files are (a sweep's are its numbered folders)
    log.info(line if multirun else f"{line}; files in {out_dir}")
    if not multirun and row["status"] != Status.OK:
        print(f"run failed: {row['error']}", file=sys.stderr)
        sys.exit(1)
    return row


def _target_speed(cfg: DictConfig) -> float:
    speed = cfg.manoeuvre.get("speed_mps")  # a held-speed manoeuvre's target speed
    return math.nan if speed is None else float(speed)


def _simulate_or_reuse(cfg: DictConfig, out_dir: Path) -> dict[str, Any]:
    store = Path(to_absolute_path(cfg.store_dir))
    rid, stored, cache_hit = stored_run(physics_config(cfg, task_plain(cfg)), store,
                                        cfg.force)
    run_dir = store / rid
    for name in (storage.TIMESERIES, storage.RESULT, storage.PROVENANCE):
        storage.link_or_copy(run_dir / name, out_dir / name)
    return {
        "run_id": rid, "status": stored["status"], "error": stored["error"],
        **{name: stored[name] for name in RESULT_COLUMNS},
        "timeseries": storage.TIMESERIES,  # beside this row; a sweep's summary prefixes the job
        "cache_hit": cache_hit,
    }


def _progress_line(row: dict[str, Any], overrides: dict[str, Any], sweep_dir: Path | None,
                   wall_s: float) -> str:
    jobs = ""  # a single run is job 0; a sweep's jobs are numbered from 0, as its folders
    if sweep_dir is not None:
        total = aggregate.sweep_jobs(sweep_dir)
        jobs = f" (jobs 0-{total - 1})" if total is not None else " (jobs 0-?)"
    swept = " ".join(f"{k}={v}" for k, v in overrides.items())
    if row["status"] == Status.OK:
        if not math.isnan(row["manoeuvre_time_s"]):
            outcome = f"time {row['manoeuvre_time_s']:.3f} s"
        elif not math.isnan(row["lateral_acceleration_limit_mps2"]):
            outcome = f"limit {row['lateral_acceleration_limit_mps2']:.2f} m/s^2"
        else:  # a test with neither (the lift-off): why it ended
            outcome = row["end_reason"]
    else:
        outcome = row["error"]
    cache = " (cache hit)" if row["cache_hit"] else ""
    return (f"job {row['job']}{jobs} run_id={row['run_id'] or '-'} {swept}: "
            f"{row['status']}, {outcome}{cache}, wall {wall_s:.2f} s")


def count_jobs(config: DictConfig) -> int:
    """Number of jobs of the basic sweeper: the product of the sweep lengths."""
    params = {str(k): str(v) for k, v in (config.hydra.sweeper.get("params") or {}).items()}
    parsed = OverridesParser.create().parse_overrides(
        [f"{k}={v}" for k, v in params.items()])
    sweeps = {o.key_or_group: o for o in parsed}
    for o in OverridesParser.create().parse_overrides(list(config.hydra.overrides.task)):
        sweeps[o.key_or_group] = o
    lengths = [len(list(o.sweep_string_iterator())) if o.is_sweep_override() else 1
               for o in sweeps.values()]
    return math.prod(lengths) if lengths else 1


def _ranges(numbers: list[int]) -> str:
    """``0-3, 7, 9-10`` for sorted job numbers."""
    spans: list[list[int]] = []
    for n in numbers:
        if spans and n == spans[-1][1] + 1:
            spans[-1][1] = n
        else:
            spans.append([n, n])
    return ", ".join(f"{a}" if a == b else f"{a}-{b}" for a, b in spans)


def failed_jobs(rows: list[dict[str, Any]]) -> list[str]:
    """One line per job of a sweep summary that did not end ``ok``."""
    return [f"job {r['job']} (run_id={r['run_id'] or '-'}): {r['error']}"
            for r in rows if r["status"] != Status.OK]


class SweepSummary(Callback):
    """Counts the jobs at the start of a multirun; at its end writes the sweep summary and,
    if any job failed, lists them on stderr and ends the process with exit status 1."""

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        cli.refuse_optimisation(config)
        cli.refuse_bad_slurm_launch(config)
        sweep_dir = Path(to_absolute_path(config.hydra.sweep.dir))
        sweep_dir.mkdir(parents=True, exist_ok=True)
        storage.write_atomic(sweep_dir / aggregate.JOBS_TOTAL,
                             lambda tmp: Path(tmp).write_text(f"{count_jobs(config)}\n"))

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        sweep_dir = Path(to_absolute_path(config.hydra.sweep.dir))
        rows = []
        if any((d / SUMMARY).is_file() for d in aggregate.job_dirs(sweep_dir)):  # else lost
            rows = aggregate.write_sweep_summary(sweep_dir).to_pylist()
        failed = failed_jobs(rows)
        missing = sorted(set(range(count_jobs(config))) - {r["job"] for r in rows})
        log.info("sweep summary: %s (%d jobs, %d failed)", sweep_dir / SUMMARY, len(rows),
                 len(failed))
        if failed:
            print(f"{len(failed)} job(s) failed:", *failed, sep="\n  ", file=sys.stderr)
        if missing:  # e.g. their array task was cancelled: nothing of theirs was stored
            print(f"{len(missing)} job(s) have no result (jobs {_ranges(missing)}): run the "
                  "same command again to complete the sweep; finished jobs are reused",
                  file=sys.stderr)
        if failed or missing:
            sys.exit(1)
