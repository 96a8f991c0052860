"""The Hydra pipeline end to end: sweeps, stored results, failures, cache, resume, launchers."""

from __future__ import annotations

import math
import os
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pyarrow.parquet as pq
import pytest
from helpers import ROOT, TEST_CAR, run, summary

from lsd_core.channels import NAMES as CHANNELS
from lsd_core.simulate import SUMMARY_NUMBERS
from pipeline.build import compose_config
from pipeline.job import storage
from pipeline.job.identity import physics_config, run_id
from pipeline.job.row import ROW_COLUMNS
from pipeline.results import overrides, swept


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("sweep")
    done = run(["-m", "diff=open,vcp", "manoeuvre.speed_mps=15,27.5", *TEST_CAR,
                f"hydra.sweep.dir={tmp / 'sweep'}"], tmp)
    return tmp, done


def test_two_by_two_sweep_rows_columns_dtypes(sweep):
    tmp, done = sweep
    sweep_dir = tmp / "sweep"
    table = pq.read_table(sweep_dir / "summary.parquet")
    rows = table.to_pylist()
    assert [r["job"] for r in rows] == [0, 1, 2, 3]
    assert [(r["diff"], r["speed_mps"]) for r in rows] == [
        ("open", 15.0), ("open", 27.5), ("vcp", 15.0), ("vcp", 27.5)]
    assert all(r["status"] == "ok" and r["error"] == "" for r in rows)
    assert all(r["manoeuvre"] == "corner" and r["manoeuvre.speed_mps"] == r["speed_mps"]
               for r in rows)
    for name, kind in (("manoeuvre_time_s", "double"), ("speed_mps", "double"),
                       ("run_id", "string"), ("cache_hit", "bool"), ("job", "int64")):
        assert str(table.schema.field(name).type) == kind, name
    assert all(12.0 < r["manoeuvre_time_s"] < 14.0 for r in rows if r["speed_mps"] == 15.0)
    # the row's spec, then the job's overrides: what was swept is read off the spec
    assert table.column_names[:len(ROW_COLUMNS)] == list(ROW_COLUMNS)
    assert overrides(table.column_names) == ["manoeuvre.speed_mps", "tyre.scaling.LMUX",
                                             "tyre.scaling.LMUY",
                                             "vehicle.roll_stiffness_front_fraction"]
    assert swept(table.to_pandas()) == ["diff", "manoeuvre.speed_mps"]
    assert len({r["run_id"] for r in rows}) == 4
    for r in rows:
        ts = pq.read_table(sweep_dir / r["timeseries"])
        assert tuple(ts.column_names) == CHANNELS
        assert ts.num_rows > 500
        assert all(math.isfinite(v) for v in ts.column("speed_mps").to_pylist())
        meta = ts.schema.metadata
        assert meta[b"run_id"].decode() == r["run_id"]
        assert b'"speed_mps": "m/s"' in meta[b"units"]
    # one numbering: log lines, folders and the summary's job column count from 0
    logged = re.findall(r"\] - job (\d+) \(jobs 0-3\) run_id=(\w+)", done.stderr + done.stdout)
    assert sorted(logged) == sorted((str(r["job"]), r["run_id"]) for r in rows)
    for r in rows:
        assert (sweep_dir / str(r["job"]) / "run.log").read_text().count(
            f"job {r['job']} (jobs 0-3) run_id={r['run_id']}") == 1


def test_every_summary_row_opens_its_time_series_from_anywhere(sweep, tmp_path, monkeypatch):
    """results.timeseries_file: the path of a row of the sweep's summary or of a job's own
    one, relative to that summary's folder, opens with pandas whatever the working folder."""
    import pandas as pd

    from pipeline.results import timeseries_file

    tmp, _ = sweep
    sweep_dir = tmp / "sweep"
    monkeypatch.chdir(tmp_path)  # neither the project nor the sweep
    summaries = [sweep_dir / "summary.parquet",
                 *sorted(sweep_dir.glob("[0-9]*/summary.parquet"))]
    assert len(summaries) == 5
    opened = []
    for path in summaries:
        for row in pd.read_parquet(path).to_dict("records"):
            series = pd.read_parquet(timeseries_file(path, row))
            opened.append((row["run_id"], len(series)))
    # each job's run twice: once from the sweep's summary, once from its own
    assert sorted(opened[:4]) == sorted(opened[4:])
    job_row = pd.read_parquet(sweep_dir / "2" / "summary.parquet").iloc[0]
    assert job_row["timeseries"] == "timeseries.parquet"


def test_a_group_swept_is_swept(tmp_path):
    """A sweep over a config group's options (the tyre) is a swept parameter like a value
    override, though its name has no dot."""
    done = run(["-m", "tyre=slick,passenger", "manoeuvre.speed_mps=15",
                f"hydra.sweep.dir={tmp_path / 'sweep'}"], tmp_path)
    assert done.returncode == 0, done.stderr
    runs = pq.read_table(tmp_path / "sweep" / "summary.parquet").to_pandas()
    assert list(runs["tyre"]) == ["slick", "passenger"]
    assert swept(runs) == ["tyre"]


def test_job_dirs_hold_results_and_provenance(sweep):
    tmp, _ = sweep
    job = tmp / "sweep" / "1"
    for name in ("timeseries.parquet", "summary.parquet", "provenance.json", ".hydra"):
        assert (job / name).exists(), name
    provenance = storage.load_provenance(job)
    assert provenance["run_id"] == summary(tmp / "sweep")[1]["run_id"]
    # in a git checkout the commit is known and is the checkout's HEAD
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True,
                          text=True)
    if head.returncode == 0:
        assert provenance["git_commit"] == head.stdout.strip()
    else:
        assert provenance["git_commit"] == "unknown"
    assert {"numpy", "numba", "pyarrow"} <= set(provenance["packages"])
    assert provenance["config"]["diff"]["kind"] == "open"


def test_rerun_hits_the_cache_and_force_recomputes(sweep):
    tmp, _ = sweep
    run(["-m", "diff=open,vcp", "manoeuvre.speed_mps=15,27.5", *TEST_CAR,
         f"hydra.sweep.dir={tmp / 'again'}"], tmp)
    first, again = summary(tmp / "sweep"), summary(tmp / "again")
    assert all(r["cache_hit"] for r in again)
    assert [r["run_id"] for r in again] == [r["run_id"] for r in first]
    assert [r["manoeuvre_time_s"] for r in again] == [r["manoeuvre_time_s"] for r in first]
    forced = run(["diff=open", "manoeuvre.speed_mps=15", *TEST_CAR, "force=true",
                  f"hydra.run.dir={tmp / 'forced'}"], tmp)
    row = pq.read_table(tmp / "forced" / "summary.parquet").to_pylist()[0]
    assert not row["cache_hit"] and row["run_id"] == first[0]["run_id"]
    assert row["manoeuvre_time_s"] == first[0]["manoeuvre_time_s"]
    assert "cache hit" not in forced.stderr
    assert len(list((tmp / "store").glob("[!.]*"))) == 4
    # the same sweep again into its own folder: its files are already the stored ones, and
    # no temporary file is left behind (renaming a link onto itself would not remove it)
    run(["-m", "diff=open,vcp", "manoeuvre.speed_mps=15,27.5", *TEST_CAR,
         f"hydra.sweep.dir={tmp / 'again'}"], tmp)
    assert not list(tmp.rglob("*.tmp"))


def test_a_smaller_sweep_into_a_used_folder_summarises_its_own_jobs(sweep):
    """A sweep of fewer jobs into the folder of an earlier, larger one: its summary holds its
    own jobs alone, not the earlier sweep's higher-numbered job folders left beside them."""
    tmp, _ = sweep
    folder = tmp / "smaller"
    run(["-m", "diff=open,vcp", "manoeuvre.speed_mps=15", *TEST_CAR,
         f"hydra.sweep.dir={folder}"], tmp)
    run(["-m", "diff=vcp", "manoeuvre.speed_mps=15", *TEST_CAR, f"hydra.sweep.dir={folder}"],
        tmp)
    assert (folder / "1" / "summary.parquet").is_file()  # the earlier sweep's job is left
    assert [(r["job"], r["diff"]) for r in summary(folder)] == [(0, "vcp")]


@pytest.mark.parametrize("damage", ["truncate", "alter"])
def test_corrupt_stored_run_is_set_aside_and_recomputed(tmp_path, damage):
    """A stored file that fails its checksum is not a cache hit: the run is moved aside and
    simulated again, and the new result is bit-identical to the original."""
    store = tmp_path / "store"
    args = ["diff=open", "manoeuvre.speed_mps=15", *TEST_CAR, f"store_dir={store}"]
    run([*args, f"hydra.run.dir={tmp_path / 'first'}"], tmp_path)
    rid = summary(tmp_path / "first")[0]["run_id"]
    original = storage.load_provenance(store / rid)["sha256"]
    first_result = storage.read_table(store / rid / storage.RESULT).to_pylist()[0]
    series = store / rid / storage.TIMESERIES
    data = series.read_bytes()
    os.unlink(series)  # the job directory keeps its own link to the intact file
    series.write_bytes(data[: len(data) // 2] if damage == "truncate"
                       else data[:100] + bytes([data[100] ^ 1]) + data[101:])
    run([*args, f"hydra.run.dir={tmp_path / 'second'}"], tmp_path)
    row = summary(tmp_path / "second")[0]
    assert row["run_id"] == rid and not row["cache_hit"] and row["status"] == "ok"
    aside = list(store.glob(f".{rid}.corrupt.*/{rid}"))
    assert len(aside) == 1 and storage.verified_provenance(aside[0]) is None
    # the same bits again: the time series, and every physics number of the result (the
    # result file also holds the wall time, which is the machine's)
    assert storage.load_provenance(store / rid)["sha256"][storage.TIMESERIES] == \
        original[storage.TIMESERIES]
    new = storage.read_table(store / rid / storage.RESULT).to_pylist()[0]
    np.testing.assert_equal([new[k] for k in SUMMARY_NUMBERS],
                            [first_result[k] for k in SUMMARY_NUMBERS])  # NaN equals NaN


def test_internal_error_is_a_failed_row_in_a_multirun(tmp_path, monkeypatch):
    """A bug inside a job (not bad input) becomes that job's failed row, named as an internal
    error, and the sweep goes on."""
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode
    from omegaconf import open_dict

    from pipeline.launch import jobs

    cfg = compose_config("diff=open", f"store_dir={tmp_path / 'store'}",
                         return_hydra_config=True)
    with open_dict(cfg):
        cfg.hydra.mode = RunMode.MULTIRUN
        cfg.hydra.runtime.output_dir = str(tmp_path / "sweep" / "0")
        cfg.hydra.sweep.dir = str(tmp_path / "sweep")
        cfg.hydra.job.num = 0
    HydraConfig.instance().set_config(cfg)

    def broken(*args, **kwargs):
        raise KeyError("a bug")

    monkeypatch.setattr(jobs, "_simulate_or_reuse", broken)
    row = jobs.run_job(cfg)
    assert row["status"] == "failed"
    assert row["error"] == "internal error: KeyError: 'a bug'"
    assert summary(tmp_path / "sweep" / "0")[0]["error"] == row["error"]


def test_failing_job_gives_failed_row_and_exit_status(tmp_path):
    done = run(["-m", "diff=open", "manoeuvre.speed_mps=15,40", *TEST_CAR,
                f"hydra.sweep.dir={tmp_path / 'sweep'}"], tmp_path, check=False)
    assert done.returncode == 1
    rows = summary(tmp_path / "sweep")
    assert [r["status"] for r in rows] == ["ok", "failed"]
    assert rows[1]["error"] == "path error exceeded manoeuvre.max_path_error_m=5 m"
    assert math.isnan(rows[1]["manoeuvre_time_s"])
    assert "1 job(s) failed" in done.stderr
    assert "job 1 (run_id=" in done.stderr and "path error exceeded manoeuvre." in done.stderr
    # the preload override is not a plate diff parameter of 'open': a failed row, not a crash
    bad = run(["-m", "diff=open,plate", "diff.preload_n=-5", *TEST_CAR,
               f"hydra.sweep.dir={tmp_path / 'bad'}"], tmp_path, check=False)
    rows = summary(tmp_path / "bad")
    assert bad.returncode == 1 and [r["status"] for r in rows] == ["failed", "failed"]
    assert rows[0]["error"].startswith("diff.preload_n=-5.0: not a parameter of diff kind")
    assert rows[1]["error"].startswith("diff.preload_n=-5.0: must be between 0 and 100000 N")


def test_single_run_bad_value_is_one_line_exit_2(tmp_path):
    done = run(["diff.ramp_angle_drive_deg=95", f"hydra.run.dir={tmp_path / 'r'}"], tmp_path,
               check=False)
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        "error: diff.ramp_angle_drive_deg=95.0: must be between 0 and 84.2894 degrees "
        "(excluding 0, excluding 84.2894)"]


def test_full_traceback_only_with_hydra_full_error(tmp_path):
    done = run(["diff.ramp_angle_drive_deg=95", f"hydra.run.dir={tmp_path / 'r'}"], tmp_path,
               check=False, env={**os.environ, "HYDRA_FULL_ERROR": "1"})
    assert done.returncode == 1
    assert "Traceback (most recent call last)" in done.stderr
    assert "ParameterError: diff.ramp_angle_drive_deg=95.0: must be between" in done.stderr


def test_wrong_type_and_unknown_option_keep_hydras_message_without_traceback(tmp_path):
    wrong = run(["vehicle.mass_kg=abc", f"hydra.run.dir={tmp_path / 'r'}"], tmp_path,
                check=False)
    assert wrong.returncode == 1 and "Traceback" not in wrong.stderr
    assert "Value 'abc' of type 'str' could not be converted to Float" in wrong.stderr
    assert "full_key: vehicle.mass_kg" in wrong.stderr
    unknown = run(["diff=foo", f"hydra.run.dir={tmp_path / 'r'}"], tmp_path, check=False)
    assert unknown.returncode == 1 and "Traceback" not in unknown.stderr
    assert "Could not find 'diff/foo'" in unknown.stderr and "\tvcp" in unknown.stderr


def test_resume_after_a_killed_sweep(tmp_path):
    """Kill a sweep after its first job, re-run it into the same directory: nothing lost."""
    sweep_dir = tmp_path / "sweep"
    args = [sys.executable, "run.py", "-m", "diff=open,locked,plate,vc",
            "manoeuvre.speed_mps=15", *TEST_CAR, f"hydra.sweep.dir={sweep_dir}",
            f"store_dir={tmp_path / 'store'}"]
    proc = subprocess.Popen(args, cwd=ROOT, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 300
    while not (sweep_dir / "0" / "summary.parquet").exists():
        assert proc.poll() is None and time.time() < deadline, "sweep ended before the kill"
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not (sweep_dir / "summary.parquet").exists()
    stored_before = {p.name for p in (tmp_path / "store").glob("[!.]*")}
    assert stored_before  # the first job's run is in the store, complete
    for stored in stored_before:
        storage.load_provenance(tmp_path / "store" / stored)
    done = subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    rows = summary(sweep_dir)
    assert [r["job"] for r in rows] == [0, 1, 2, 3]
    assert all(r["status"] == "ok" for r in rows)
    assert {r["run_id"] for r in rows if r["cache_hit"]} >= stored_before
    assert len({r["run_id"] for r in rows}) == 4
    assert not list((tmp_path / "store").glob(".*.tmp"))


def test_staging_left_by_a_killed_writer_is_removed(tmp_path):
    """A process killed while storing leaves its staging directory; the next store of that
    run removes it if its process (named in it) is gone, and leaves a live writer's."""
    from pipeline.build import build_inputs

    cfg = compose_config("diff=open", "manoeuvre.speed_mps=15", "solver.dt_s=0.002")
    physics = physics_config(cfg)
    rid = run_id(physics)
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True).stdout.strip()
    left = tmp_path / f"{storage._staging_prefix(rid, int(dead))}abc.tmp"
    live = tmp_path / f"{storage._staging_prefix(rid)}def.tmp"
    for staging in (left, live):
        staging.mkdir()
        (staging / storage.TIMESERIES).write_bytes(b"partial")
    storage.store_run(tmp_path, rid, build_inputs(cfg).simulate(), physics, {})
    assert not left.exists() and live.exists()
    storage.load_provenance(tmp_path / rid)


@pytest.mark.parametrize("launcher", [
    ["hydra/launcher=joblib_local", "hydra.launcher.n_jobs=2"],
    ["hydra/launcher=submitit_local", "hydra.launcher.timeout_min=10"],
])
def test_parallel_launchers(tmp_path, launcher):
    run(["-m", "diff=open,vcp", "manoeuvre.speed_mps=15", *TEST_CAR, *launcher,
         f"hydra.sweep.dir={tmp_path / 'sweep'}"], tmp_path)
    rows = summary(tmp_path / "sweep")
    assert [(r["job"], r["diff"], r["status"]) for r in rows] == [(0, "open", "ok"),
                                                                    (1, "vcp", "ok")]


def test_run_id_follows_physics_not_paths():
    base = compose_config()
    same = compose_config("store_dir=/elsewhere", "force=true")
    other = compose_config("diff.preload_n=1500")
    ids = [run_id(physics_config(c)) for c in (base, same, other)]
    assert ids[0] == ids[1] != ids[2]
    # every physics group counts, the solver and the driver too
    for override in ("solver.dt_s=0.002", "driver.speed_kp_per_mps=0.4",
                     "tyre.scaling.LMUX=1.1", "manoeuvre.radius_m=51", "vehicle.mass_kg=1151"):
        assert run_id(physics_config(compose_config(override))) != ids[0], override
    assert len(ids[0]) == 16


def test_physics_config_from_the_launchers_plain_data():
    """The physics of a job from the plain data the project's launcher keeps is the config's
    own conversion, a copy (the launcher's data serves later jobs), and an interpolation in
    it is resolved from the config instead."""
    from omegaconf import OmegaConf

    from pipeline.launch.launcher import task_plain

    cfg = compose_config("diff=vcp", "tyre.scaling.LMUX=1.1")
    plain = OmegaConf.to_container(cfg, resolve=False)
    physics = physics_config(cfg, plain)
    assert physics == physics_config(cfg) and physics["tyre"]["scaling"]["LMUX"] == 1.1
    physics["tyre"]["scaling"]["LMUX"] = 2.0
    assert plain["tyre"]["scaling"]["LMUX"] == 1.1
    cfg.diff.preload_n = "${vehicle.mass_kg}"
    interpolated = OmegaConf.to_container(cfg, resolve=False)
    assert physics_config(cfg, interpolated)["diff"]["preload_n"] == cfg.vehicle.mass_kg
    assert task_plain(cfg) is None  # no job of the launcher runs in this process

def test_experiment_presets_compose_their_sweeps():
    from pipeline.schema import register

    register()  # the structured schemas, as run.py and pipeline.build do
    seven = "open,locked,plate,vc,vcp,torsen,active"
    for name, sweep in (("table1", {"diff": "open,locked,plate,vc,vcp",
                                    "manoeuvre.speed_mps": "15.0,27.5,28.0"}),
                        ("skidpan", {"diff": "open,locked,plate,vc,vcp"}),
                        ("liftoff", {"diff": seven, "manoeuvre.initial_lateral_acceleration_mps2":
                                     "range(4.0,15.0,1.0)", "manoeuvre.gear_above_rule": "0,1"}),
                        ("split_mu", {"diff": seven}), ("steady_circle", {"diff": seven})):
        from hydra import compose, initialize_config_dir
        from hydra.core.global_hydra import GlobalHydra

        GlobalHydra.instance().clear()
        with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
            cfg = compose("config", overrides=[f"+experiment={name}"],
                          return_hydra_config=True)
        assert dict(cfg.hydra.sweeper.params) == sweep
        assert cfg.manoeuvre.kind == {"table1": "corner"}.get(name, name)
