"""Shared test inputs, composed from conf/ as a run would be."""

from __future__ import annotations

import sqlite3
import subprocess
import sys
from contextlib import closing
from functools import cache
from pathlib import Path

import optuna
import pyarrow.parquet as pq

from lsd_core.vehicle import VehicleConstants
from pipeline.build import RunInputs, compose_inputs

ROOT = Path(__file__).resolve().parent.parent
TIR_DIR = ROOT / "conf" / "tyre" / "tir"
DEVBOT = TIR_DIR / "TUMFTM_OCD_DevBot_MF52.tir"
BOOK = TIR_DIR / "Pacejka2006_205_60R15_MF61.tir"

#: A fixed car for the vehicle tests, independent of the calibrated default: the default
#: slick with its friction scaling fixed (peak mu_y 1.74 at FNOMIN), enough for the default
#: car to hold the 50 m bend at 27.5 m/s, so the on-limit behaviour is exercised, and the
#: front share of the roll stiffness fixed at 0.40 (the inner rear lifts from about 12 m/s^2).
TEST_CAR = ("tyre.scaling.LMUX=1.15", "tyre.scaling.LMUY=1.45",
            "vehicle.roll_stiffness_front_fraction=0.40")


@cache
def inputs(*overrides: str) -> RunInputs:
    """The composed default inputs with the test car (:data:`TEST_CAR`) and ``overrides``."""
    return compose_inputs(*TEST_CAR, *overrides)


def car_constants(run_inputs: RunInputs) -> VehicleConstants:
    """The car of ``run_inputs`` as the compiled loop reads it (as lsd_core.simulate builds
    it)."""
    return run_inputs.vehicle.constants(run_inputs.tyre.unloaded_radius_m,
                                        run_inputs.tyre.vx_low_mps,
                                        run_inputs.driver.steer_time_constant_s)


def run(args, tmp_path, check=True, timeout=600, **popen):
    """``python run.py ARGS`` with its store under tmp_path (unless ARGS set store_dir)."""
    store = [] if any(a.startswith("store_dir=") for a in args) else [
        f"store_dir={tmp_path / 'store'}"]
    cmd = [sys.executable, "run.py", *args, *store]
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=timeout,
                          **popen)
    if check and done.returncode != 0:
        raise AssertionError(f"{cmd} exited {done.returncode}:\n{done.stderr[-3000:]}")
    return done


def optimise(args, tmp_path, check=True):
    """``python -m pipeline.optimise -m ARGS`` with its store under tmp_path."""
    cmd = [sys.executable, "-m", "pipeline.optimise", "-m", *args,
           f"store_dir={tmp_path / 'store'}"]
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=900)
    if check and done.returncode != 0:
        raise AssertionError(f"{cmd} exited {done.returncode}:\n{done.stderr[-3000:]}")
    return done


def summary(sweep_dir):
    """The rows of a sweep's (or job's) summary.parquet."""
    return pq.read_table(sweep_dir / "summary.parquet").to_pylist()


def study_trials(sweep: Path, name: str = "optimise_plate") -> tuple[list, list]:
    """(complete, running) trials of the study an optimisation is writing. Optuna's storage
    is opened only once the study's row is there: opening it earlier creates its tables,
    racing the optimiser's own creation of them ("table studies already exists")."""
    database = sweep / "optuna.db"
    if not database.exists():
        return [], []
    try:
        with closing(sqlite3.connect(f"file:{database}?mode=ro", uri=True)) as db:
            created = db.execute("SELECT count(*) FROM studies WHERE study_name = ?",
                                 (name,)).fetchone()[0]
    except sqlite3.OperationalError:  # no tables yet, or a writer holds the lock
        return [], []
    if not created:
        return [], []
    study = optuna.load_study(study_name=name, storage=f"sqlite:///{database}")
    states = optuna.trial.TrialState
    return (study.get_trials(states=(states.COMPLETE,)),
            study.get_trials(states=(states.RUNNING,)))
