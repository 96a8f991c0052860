"""The run catalogue (pipeline/runs.py) on a store with two sweeps that share a run."""

from __future__ import annotations

import subprocess
import sys

import pyarrow.parquet as pq
import pytest
from helpers import ROOT, run

from pipeline import runs


@pytest.fixture(scope="module")
def two_sweeps(tmp_path_factory):
    """Sweeps A (open, locked) and B (open, plate) at 15 m/s into one store: the open run is
    simulated once and is a cache hit in B."""
    tmp = tmp_path_factory.mktemp("catalogue")
    for name, diffs in (("a", "open,locked"), ("b", "open,plate")):
        run(["-m", f"diff={diffs}", "manoeuvre.speed_mps=15",
             f"hydra.sweep.dir={tmp / 'outputs' / name}",
             f"store_dir={tmp / 'outputs' / 'store'}"], tmp)
    return tmp / "outputs"


def catalogue(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "pipeline.runs", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)


def test_jobs_and_runs_views_hold_every_job_and_each_run_once(two_sweeps):
    con = runs.connect(two_sweeps)
    jobs = runs.query(con, "SELECT sweep, diff, run_id FROM jobs ORDER BY sweep, job")
    assert list(jobs["diff"]) == ["open", "locked", "open", "plate"]
    assert jobs["run_id"].nunique() == 3  # the open run is the same id in both sweeps
    stored = runs.query(con, "SELECT run_id, manoeuvre_time_s FROM runs")
    assert sorted(stored["run_id"]) == sorted(set(jobs["run_id"]))
    # the numbers are the sweeps' own
    summary = pq.read_table(two_sweeps / "a" / "summary.parquet").to_pandas()
    both = stored.merge(summary, on="run_id", suffixes=("", "_a"))
    assert (both["manoeuvre_time_s"] == both["manoeuvre_time_s_a"]).all() and len(both) == 2
    # a run's time series through the macro
    path = runs.query(con, "SELECT timeseries_file FROM jobs WHERE diff = 'plate'").iloc[0, 0]
    series = runs.query(con, f"SELECT max(time_s) AS t FROM series('{path}')")
    assert series["t"].iloc[0] > 13.0


def test_list_query_and_compare_from_the_command_line(two_sweeps):
    listed = catalogue("--root", str(two_sweeps), "list")
    assert listed.returncode == 0 and listed.stdout.count(" ok ") == 4
    counted = catalogue("--root", str(two_sweeps), "query",
                        "SELECT count(DISTINCT run_id) AS n FROM jobs")
    assert counted.returncode == 0 and counted.stdout.split()[-1] == "3"
    con = runs.connect(two_sweeps)
    ids = runs.query(con, "SELECT diff, run_id FROM jobs").set_index("diff")["run_id"]
    compared = catalogue("--root", str(two_sweeps), "compare", ids["open"].iloc[0][:8],
                         ids["locked"])
    assert compared.returncode == 0
    config, numbers = runs.compare(con, ids["open"].iloc[0], ids["locked"], two_sweeps)
    assert "diff.kind" in set(config["key"])  # the one physics difference
    assert not any(k.startswith(("vehicle.", "manoeuvre.")) for k in config["key"])
    assert "manoeuvre_time_s" in set(numbers["number"]) and "diff.kind" in compared.stdout


@pytest.mark.parametrize(("args", "message"), [
    (("query", "SELECT nope FROM jobs"), 'error: Binder Error: Referenced column "nope"'),
    (("compare", "0000000000000000", "1"), "error: run id '0000000000000000': not found"),
])
def test_a_bad_query_or_run_id_is_one_line(two_sweeps, args, message):
    done = catalogue("--root", str(two_sweeps), *args)
    assert done.returncode == 2 and done.stderr.startswith(message)
    assert done.stderr.count("\n") == 1 and done.stdout == ""
