"""The setup optimisation (pipeline/optimise.py): the same trials for the same seed, resuming
without repeating, agreement with a grid of runs and its report (its bad input:
tests/test_optimise_input.py)."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time

import pandas as pd
import pyarrow.parquet as pq
import pytest
from helpers import ROOT, optimise, run, study_trials, summary

#: One manoeuvre and one objective: the corner time at 28 m/s against the drive ramp angle.
CORNER_ONLY = [
    "+experiment=optimise_plate", "~optimise.manoeuvres.skidpan", "~optimise.manoeuvres.liftoff",
    "~optimise.objectives.lateral_acceleration_limit_mps2",
    "~optimise.objectives.liftoff_yaw_velocity_ratio", "~optimise.objectives.tyre_work_total_j",
    "~hydra.sweeper.params", "diff.ramp_angle_drive_deg=interval(30.0, 80.0)",
    "hydra.sweeper.sampler.name=tpe", "hydra.sweeper.n_jobs=4"]


def trials(sweep):
    return pq.read_table(sweep / "trials.parquet").to_pylist()


def report_page(study, out):
    """The report page of an optimisation study folder alone, checked to have no empty
    section: each heading has text, a filled list, a table with rows or a figure before the
    next, and no paper section is there."""
    from pipeline.report.page import write_report

    write_report([study], out)
    page = (out / "report.html").read_text()
    body = page.split("</nav>", 1)[1]
    for chunk in re.split(r"<h[23][^>]*>", body)[1:]:
        heading, content = chunk.split("</h", 1)
        content = re.sub(r"^[23]>", "", content).strip()
        assert content and "<ul></ul>" not in content, f"empty section {heading!r}"
        for table in re.findall(r"<table>.*?</table>", content):
            assert "<td>" in table, f"a table of no rows in {heading!r}"
    for paper_only in ("Known gaps", "<h2>Table 1", "<h2>The result", "Provenance"):
        assert paper_only not in page
    return page


def test_same_seed_same_trials_and_a_rerun_continues_without_repeating(tmp_path):
    first, second = tmp_path / "a", tmp_path / "b"
    for sweep in (first, second):
        optimise([*CORNER_ONLY, "hydra.sweeper.n_trials=4", f"hydra.sweep.dir={sweep}"],
                 tmp_path)
    a, b = trials(first), trials(second)
    assert [t["param.diff.ramp_angle_drive_deg"] for t in a] == [
        t["param.diff.ramp_angle_drive_deg"] for t in b]
    optimise([*CORNER_ONLY, "hydra.sweeper.n_trials=6", f"hydra.sweep.dir={first}"], tmp_path)
    resumed = trials(first)
    assert [t["trial"] for t in resumed] == list(range(6))
    assert resumed[:4] == a  # the finished trials kept, none repeated
    assert all(t["state"] == "COMPLETE" and t["manoeuvre_time_s"] > 7.0 for t in resumed)
    # a finished study run again says what it found, and launches nothing
    again = optimise([*CORNER_ONLY, "hydra.sweeper.n_trials=6", f"hydra.sweep.dir={first}"],
                     tmp_path).stdout.splitlines()
    best = min(resumed, key=lambda t: t["manoeuvre_time_s"])
    assert again[-2] == (f"optimisation optimise_plate: 6 trials complete, 0 failed; Pareto "
                         f"front of 1 setups; {first} (trials.parquet, optimization_results.yaml)")
    assert again[-1] == (f"  best manoeuvre_time_s (minimize): {best['manoeuvre_time_s']:.6g}, "
                         f"trial {best['trial']}: diff.ramp_angle_drive_deg="
                         f"{best['param.diff.ramp_angle_drive_deg']:.6g}")
    assert not any("Launching" in line for line in again)
    assert (first / "optimise.log").read_text().splitlines() == again[-2:]  # its log says it


def test_a_killed_optimisation_continues_to_n_trials_without_repeating(tmp_path):
    """SIGKILL while a batch runs (after two trials finished); the rerun keeps the finished
    trials, asks the interrupted setups again and completes n_trials."""
    sweep, stderr = tmp_path / "killed", tmp_path / "optimise.stderr"
    args = [*CORNER_ONLY, "hydra.sweeper.n_trials=8", "hydra.sweeper.n_jobs=2",
            f"hydra.sweep.dir={sweep}"]
    proc = subprocess.Popen([sys.executable, "-m", "pipeline.optimise", "-m", *args,
                             f"store_dir={tmp_path / 'store'}"], cwd=ROOT,
                            stdout=subprocess.DEVNULL, stderr=stderr.open("w"),
                            start_new_session=True)
    deadline = time.monotonic() + 600
    while time.monotonic() < deadline and proc.poll() is None:
        complete, running = study_trials(sweep)
        if len(complete) >= 2 and running:
            break
        time.sleep(0.02)
    if proc.poll() is not None:
        pytest.fail(f"the optimisation ended (exit {proc.returncode}, {len(complete)} trials "
                    f"seen complete) before it could be killed: {stderr.read_text()[-2000:]}")
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert len(complete) >= 2 and running, "the optimisation ended before it could be killed"
    _, running = study_trials(sweep)  # as the kill left them, setups and all
    optimise(args, tmp_path)
    rows = {t["trial"]: t for t in trials(sweep)}
    done = [t for t in rows.values() if t["state"] == "COMPLETE"]
    assert len(done) == 8  # interrupted trials do not count towards n_trials
    for trial in complete:  # kept as they were, not run again
        assert rows[trial.number]["manoeuvre_time_s"] == trial.values[0]
    finished_params = [t["param.diff.ramp_angle_drive_deg"] for t in done]
    assert len(set(finished_params)) == len(finished_params)
    for trial in running:  # failed as interrupted, its setup asked again
        assert rows[trial.number]["state"] == "FAIL"
        assert rows[trial.number]["error"].startswith("trial: interrupted")
        if trial.params:  # none yet if it was killed while being asked
            assert trial.params["diff.ramp_angle_drive_deg"] in finished_params
    # the report of the 8-trial study lists each trial's stored run, from the store it names
    page = report_page(sweep, tmp_path / "report")
    for trial in rows.values():
        if trial["state"] == "COMPLETE":
            assert f"<td>trial {trial['trial']}</td><td>corner</td><td>{trial['run_id.corner']}" \
                in page
    assert f"in {tmp_path / 'store'}:" in page and "8 completed trials of" in page


def test_the_optimiser_finds_the_grids_optimum(tmp_path):
    """Twelve TPE trials over the drive ramp angle find the quickest corner within one step
    of a grid of six runs of run.py (whose run ids they share)."""
    grid = tmp_path / "grid"
    run(["-m", "diff=plate", "manoeuvre.speed_mps=28",
         "diff.ramp_angle_drive_deg=30,40,50,60,70,80", f"hydra.sweep.dir={grid}"], tmp_path)
    rows = summary(grid)
    best_grid = min(rows, key=lambda r: r["manoeuvre_time_s"])
    study = tmp_path / "study"
    optimise([*CORNER_ONLY, "hydra.sweeper.n_trials=12", f"hydra.sweep.dir={study}"], tmp_path)
    found = min(trials(study), key=lambda t: t["manoeuvre_time_s"])
    assert abs(found["param.diff.ramp_angle_drive_deg"]
               - best_grid["diff.ramp_angle_drive_deg"]) <= 10.0
    assert found["manoeuvre_time_s"] <= best_grid["manoeuvre_time_s"] + 1e-3
    # a trial's run is an ordinary stored run: the one run.py gives the same setup
    stored = {p.name for p in (tmp_path / "store").iterdir() if not p.name.startswith(".")}
    assert {r["run_id"] for r in rows} <= stored
    assert {t["run_id.corner"] for t in trials(study)} <= stored
    # trial 0 is the configured setup (conf/diff/plate.yaml), as run.py's job for it
    assert trials(study)[0]["param.diff.ramp_angle_drive_deg"] == 45.0
    # the paper's setups on the same manoeuvre: the plate's runs are trial 0's
    refs = {r["reference"]: r for r in pq.read_table(study / "references.parquet").to_pylist()}
    assert list(refs) == ["plate", "vc", "vcp"] and refs["vc"]["label"] == "paper's VC"
    assert refs["plate"]["run_id.corner"] == trials(study)[0]["run_id.corner"]
    assert refs["vcp"]["manoeuvre_time_s"] > 7.0 and refs["vc"]["error"] == ""
    assert refs["vc"]["param.diff.ramp_angle_drive_deg"] != refs["vc"][
        "param.diff.ramp_angle_drive_deg"]  # NaN: not a VC parameter
    # the report's section, from the stored study only
    page = report_page(study, tmp_path / "report")
    assert (tmp_path / "report" / "optimise_0.png").is_file()
    assert "Setup optimisation: optimise_plate" in page
    assert "diff.ramp_angle_drive_deg" in page and "alt='optimise_0'" in page
    assert "paper&#x27;s plate, trial 0" in page and "paper&#x27;s VCP" in page
    setups = re.search(r"<table>.*?</table>", page.split("Setup optimisation: ", 1)[1])[0]
    assert "<td>trial 0</td>" not in setups  # shown once, as the reference it equals


def test_reference_labels_and_a_study_stored_before_them():
    from pipeline.report.optimisation import reference_labels

    labelled = pd.DataFrame({"reference": ["plate", "mine"], "label": ["paper's plate", "x"]})
    assert list(reference_labels(labelled)) == ["paper's plate", "x"]
    assert list(reference_labels(labelled.drop(columns="label"))) == ["plate", "mine"]
    assert reference_labels(pd.DataFrame()).empty


#: What "better" is for each number an optimisation preset may target: a quicker corner, a
#: higher skid pan limit, a calmer lift-off (less tuck-in: a lower ISO 9816 yaw velocity
#: ratio), less tyre work.
BETTER = {"manoeuvre_time_s": "minimize", "lateral_acceleration_limit_mps2": "maximize",
          "liftoff_yaw_velocity_ratio": "minimize", "tyre_work_total_j": "minimize",
          "lap_time_s": "minimize", "lap_tyre_work_j": "minimize"}


def test_each_preset_optimises_each_number_the_way_that_is_better():
    """Every objective of every optimisation preset, as composed (a preset may inherit
    another's objectives), points the way its number is better, on the manoeuvre that
    produces it."""
    from hydra import compose, initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra

    from pipeline.schema import register

    register()  # the structured schemas, as the optimiser does
    producers = {"manoeuvre_time_s": "corner", "lateral_acceleration_limit_mps2": "skidpan",
                 "liftoff_yaw_velocity_ratio": "liftoff", "tyre_work_total_j": "corner",
                 "lap_time_s": "lap", "lap_tyre_work_j": "lap"}
    presets = sorted(p.stem for p in (ROOT / "conf" / "experiment").glob("optimise_*.yaml"))
    assert presets == ["optimise_plate", "optimise_plate_lap", "optimise_torsen",
                       "optimise_vcp"]
    for preset in presets:
        GlobalHydra.instance().clear()
        with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
            cfg = compose("optimise", overrides=[f"+experiment={preset}"])
        objectives = cfg.optimise.objectives
        assert set(objectives) <= set(BETTER) and len(objectives) >= 2, preset
        for number, objective in objectives.items():
            assert objective.direction == BETTER[number], (preset, number)
            assert objective.manoeuvre == producers[number], (preset, number)


def test_a_lap_study_and_its_report(tmp_path):
    """optimise_plate_lap: two setups and the open reference on the lap, and the report's
    section draws the lap time against the lap's tyre work."""
    study = tmp_path / "lap"
    optimise(["+experiment=optimise_plate_lap", "hydra.sweeper.n_trials=2",
              "hydra.sweeper.n_jobs=2", "~optimise.references.plate", "~optimise.references.vc",
              "~optimise.references.vcp", f"hydra.sweep.dir={study}"], tmp_path)
    done = trials(study)
    assert [t["state"] for t in done] == ["COMPLETE"] * 2
    assert all(90.0 < t["lap_time_s"] < 110.0 and t["lap_tyre_work_j"] > 0 for t in done)
    page = report_page(study, tmp_path / "report")
    assert "Setup optimisation: optimise_plate_lap" in page
    assert "lap_time_s against lap_tyre_work_j" in page
