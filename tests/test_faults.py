"""Faults tried on purpose: a full disk, an unwritable store, a kill while writing, two sweeps
into one store at once, and a 200-run soak with impossible inputs mixed in."""

from __future__ import annotations

import os
import random
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

from helpers import ROOT, run, summary

from pipeline.job import storage
from pipeline.verify import verify_sweep

SPEED = ["manoeuvre.speed_mps=15"]


def stored_runs(store: Path) -> list[Path]:
    """Run directories a reader would see (temporary and set-aside ones start with '.')."""
    return sorted(p for p in store.glob("[!.]*")) if store.exists() else []


def assert_store_intact(store: Path) -> None:
    for run_dir in stored_runs(store):
        storage.load_provenance(run_dir)  # raises on any missing, partial or altered file


def small_files_only():
    """A full disk, for this process: any file beyond 64 kB fails with EFBIG (Python
    ignores SIGXFSZ, so the write raises instead of killing the process)."""
    resource.setrlimit(resource.RLIMIT_FSIZE, (64_000, 64_000))


def test_full_disk_is_one_line_and_stores_nothing(tmp_path):
    done = run([*SPEED, f"hydra.run.dir={tmp_path / 'run'}"], tmp_path, check=False,
               preexec_fn=small_files_only)
    assert done.returncode == 2
    line, = done.stderr.strip().splitlines()
    assert line.startswith(f"error: {tmp_path / 'store'}/") and "cannot store the run" in line
    assert "File too large" in line
    assert list((tmp_path / "store").iterdir()) == []  # nothing half-written, no temp dir
    # in a sweep each job is a failed row with the reason, and the sweep completes
    sweep = tmp_path / "sweep"
    done = run(["-m", "diff=open,vcp", *SPEED, f"hydra.sweep.dir={sweep}"], tmp_path,
               check=False, preexec_fn=small_files_only)
    assert done.returncode == 1
    rows = summary(sweep)
    assert [r["status"] for r in rows] == ["failed", "failed"]
    assert all("cannot store the run (" in r["error"] for r in rows)
    assert list((tmp_path / "store").iterdir()) == []


def unwritable_dir(tmp_path: Path) -> Path:
    """A directory this process cannot create files in: read-only by mode, or, for root
    (whom modes do not stop), a path under /sys, where nobody may create files."""
    if os.geteuid() == 0:
        return Path("/sys/lsd-study-store")
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    return locked / "store"


def test_unwritable_store_is_one_line_naming_the_path(tmp_path):
    store = unwritable_dir(tmp_path)
    done = run([*SPEED, f"store_dir={store}", f"hydra.run.dir={tmp_path / 'run'}"], tmp_path,
               check=False)
    assert done.returncode == 2
    line, = done.stderr.strip().splitlines()
    assert line.startswith(f"error: {store}/") and "cannot store the run" in line
    assert not store.exists()


def test_kill_while_writing_leaves_nothing_that_reads_as_valid(tmp_path):
    """SIGKILL the moment a run's staging directory appears (the job is writing), re-run."""
    store, sweep = tmp_path / "store", tmp_path / "sweep"
    args = [sys.executable, "run.py", "-m", "diff=open,locked,plate", *SPEED,
            f"hydra.sweep.dir={sweep}", f"store_dir={store}"]
    for _ in range(2):
        stale = set(store.glob(".*.tmp"))  # left by the previous kill, if it landed there
        proc = subprocess.Popen(args, cwd=ROOT, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL, start_new_session=True)
        deadline = time.time() + 300
        while not set(store.glob(".*.tmp")) - stale:  # this process is writing a run
            assert proc.poll() is None and time.time() < deadline, "ended before the kill"
            time.sleep(0.001)
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        assert_store_intact(store)
        assert not (sweep / "summary.parquet").exists()
    # a stale staging directory of a killed write, for a run the rerun stores: never read
    planted = store / f".{'0' * 16}.planted.tmp"
    planted.mkdir()
    (planted / storage.TIMESERIES).write_bytes(b"PAR1 half a file")
    done = subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    rows = summary(sweep)
    assert [(r["job"], r["status"]) for r in rows] == [(0, "ok"), (1, "ok"), (2, "ok")]
    assert len(stored_runs(store)) == 3
    assert_store_intact(store)
    # leftovers of killed writes are ignored: not runs, and the sweep verifies bit for bit
    assert planted.is_dir() and all(p.name.startswith(".") for p in store.glob("*.tmp"))
    assert all(check.ok for check in verify_sweep(sweep))


def test_two_sweeps_into_one_store_at_once(tmp_path):
    store = tmp_path / "store"
    grids = (["diff=open,vcp", "manoeuvre.speed_mps=15,20"],
             ["diff=vcp,locked", "manoeuvre.speed_mps=15,20"])  # vcp runs in both
    procs = [subprocess.Popen([sys.executable, "run.py", "-m", *grid, f"store_dir={store}",
                               f"hydra.sweep.dir={tmp_path / f'sweep{i}'}"], cwd=ROOT,
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
             for i, grid in enumerate(grids)]
    for proc in procs:
        assert proc.wait(timeout=600) == 0, proc.stderr.read()[-2000:]
    rows = [summary(tmp_path / f"sweep{i}") for i in range(2)]
    assert all(r["status"] == "ok" for sweep_rows in rows for r in sweep_rows)
    shared = {r["run_id"]: r for r in rows[0]}
    for r in rows[1]:
        if r["run_id"] in shared:
            assert r["manoeuvre_time_s"] == shared[r["run_id"]]["manoeuvre_time_s"]
    ids = {r["run_id"] for sweep_rows in rows for r in sweep_rows}
    assert len(ids) == 6 and {p.name for p in stored_runs(store)} == ids
    assert_store_intact(store)
    assert not list(store.glob(".*.tmp"))


def test_soak_100_runs_with_impossible_inputs(tmp_path):
    """100 jobs on the project's launcher's two workers, a random 10 % of them impossible:
    beyond the car's grip on the bend (a failed run) or beyond the speed range (rejected
    input). (Hydra's joblib launcher runs the same jobs in tests/test_pipeline.py.)"""
    rng = random.Random(200)
    speeds = [round(15.0 + 1.0 * i, 1) for i in range(10)]
    for i, bad in zip(rng.sample(range(10), 2), (45.0, 150.0), strict=True):
        speeds[i] = bad
    preloads = [0, 500, 1000, 1500, 2000]
    sweep = tmp_path / "sweep"
    done = run(["-m", "diff=plate,vcp", f"diff.preload_n={','.join(map(str, preloads))}",
                f"manoeuvre.speed_mps={','.join(map(str, speeds))}",
                "hydra.launcher.n_jobs=2", f"hydra.sweep.dir={sweep}"], tmp_path, check=False,
               timeout=1800)
    assert done.returncode == 1
    rows = summary(sweep)
    assert [r["job"] for r in rows] == list(range(100))
    bad = [r for r in rows if r["speed_mps"] in (45.0, 150.0)]
    good = [r for r in rows if r["speed_mps"] not in (45.0, 150.0)]
    assert len(bad) == 20 and len(good) == 80
    assert all(r["status"] == "ok" for r in good)
    assert {r["error"].split(" manoeuvre.")[0] for r in bad if r["speed_mps"] == 45.0} == {
        "path error exceeded"}
    assert {r["error"] for r in bad if r["speed_mps"] == 150.0} == {
        "manoeuvre.speed_mps=150.0: must be between 0 and 100 m/s (excluding 0, including 100)"}
    assert f"{len(bad)} job(s) failed" in done.stderr
    checks = [c for c in verify_sweep(sweep) if c.run_id != "-"]
    assert len(checks) == 90 and all(c.ok for c in checks)  # 45 m/s runs are stored too
    assert len(stored_runs(tmp_path / "store")) == 90
    assert_store_intact(tmp_path / "store")
