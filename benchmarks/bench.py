"""Benchmark suite: ``python benchmarks/bench.py [--quick] [--out DIR] [--against CHECKOUT]``
(see docs/benchmarks.md).

1. single run: the 27.5 m/s corner with the VCP differential, median of 7 after a warm-up
   (also with the driver's course on the car's own sideslip, the cost of its steady-state
   sideslip model; with ``--against``, also in another checkout of the project, the two
   interleaved); and a flying lap of Brands Hatch (VCP), median of 7 after the run that
   computes the car's envelope;
2. whole process: ``python run.py`` for that run, cold, split into import, composition,
   simulation and storage;
3. sweeps: the paper study (``make run``: characteristics, table1 and skidpan at once, then
   the report) from a cold store with the project's launcher (pipeline/launch/launcher.py) and
   Hydra's basic one, a 40-run sweep with the project's
   launcher at n_jobs 1 and 2 and with joblib at 2, and a 100-run sweep;
4. scale: a 1,000-run design-of-experiments sweep (plate drive ramp angle x preload x speed)
   with the project's launcher at n_jobs 2, its aggregation and report, and the 200-trial
   setup optimisation (both skipped with --quick);
5. accuracy against cost: corner time and peak lateral acceleration against the step;
6. step costs: each compiled part of an integration step timed alone (step_costs.py).

Prints each table and writes them, with the machine's description, to DIR/benchmarks.json
and DIR/benchmarks.md (default outputs/benchmarks). Speed is measured here, never asserted
in tests.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PY = sys.executable


def machine() -> dict:
    cpu = platform.processor()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    packages = ("numpy", "scipy", "numba", "pandas", "pyarrow", "hydra-core", "matplotlib")
    return {"date_utc": datetime.now(UTC).strftime("%Y-%m-%d"), "cpu": cpu,
            "cores": os.cpu_count(), "python": platform.python_version(),
            "packages": {p: metadata.version(p) for p in packages}}


def timed(cmd: list[str], **kwargs) -> tuple[float, subprocess.CompletedProcess]:
    start = time.perf_counter()
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, **kwargs)
    wall = time.perf_counter() - start
    if done.returncode not in (0, 1):  # 1: some runs failed, still a result
        raise RuntimeError(f"{cmd} exited {done.returncode}: {done.stderr[-2000:]}")
    return wall, done


def median_runs(inputs, n: int) -> tuple[float, float, object, object]:
    """The first call's wall time, then the median simulation wall time of ``n`` more runs,
    the first result and the last."""
    start = time.perf_counter()
    first = inputs.simulate()
    first_call = time.perf_counter() - start
    walls = []
    for _ in range(n):
        result = inputs.simulate()
        walls.append(result.summary.sim_wall_time_s)
    return first_call, statistics.median(walls), first, result


SINGLE = r"""
import json, statistics
from pipeline.build import compose_inputs
inputs = compose_inputs("diff=vcp", "manoeuvre.speed_mps=27.5")
inputs.simulate()
walls = [inputs.simulate().summary.sim_wall_time_s for _ in range(7)]
print(json.dumps({"median_wall_s": statistics.median(walls), "dt_s": inputs.solver.dt_s}))
"""


def against(old_root: Path, rounds: int = 5) -> dict:
    """The single run's median of 7 in this checkout and in ``old_root`` (another checkout of
    the project, e.g. ``git worktree add /tmp/old <commit>``), each in its own process, the
    two interleaved ``rounds`` times, so both see the machine's same phases."""
    walls: dict[str, list[float]] = {"this": [], "old": []}
    steps: dict[str, float] = {}
    for _ in range(rounds):
        for name, root in (("old", old_root), ("this", ROOT)):
            done = subprocess.run([PY, "-c", SINGLE], cwd=root, capture_output=True, text=True,
                                  env={**os.environ, "PYTHONPATH": str(root)}, check=True)
            row = json.loads(done.stdout.splitlines()[-1])
            walls[name].append(row["median_wall_s"])
            steps[name] = row["dt_s"]
    return {f"{name} (dt {steps[name] * 1e3:g} ms) median of 7, each round_ms":
            [round(w * 1e3, 2) for w in values] for name, values in walls.items()} | {
        "old / this, round by round": [round(o / t, 2) for o, t in zip(
            walls["old"], walls["this"], strict=True)]}


def single_run() -> dict:
    from pipeline.build import compose_inputs

    inputs = compose_inputs("diff=vcp", "manoeuvre.speed_mps=27.5")
    first_call, wall, first, result = median_runs(inputs, 7)
    simulated = result.summary.end_time_s
    own_course = compose_inputs("diff=vcp", "manoeuvre.speed_mps=27.5",
                                "driver.course_sideslip_model_share=0")
    return {"simulated_s": simulated, "median_wall_s": wall, "real_time_factor": simulated / wall,
            "median_wall_s, the driver's course on the car's own sideslip":
                median_runs(own_course, 7)[1],
            "first_call_s (compile or cache load)": first_call, "steps": result.steps,
            "rhs_evaluations": result.derivative_evaluations, "dt_s": inputs.solver.dt_s,
            "same_result_as_first": first.summary == result.summary.__class__(
                **{**result.summary.__dict__, "sim_wall_time_s": first.summary.sim_wall_time_s})}


def lap() -> dict:
    """A flying lap of Brands Hatch (VCP): the first run computes the car's envelope, the
    others (median of 7) reuse it, as the laps of a sweep over differentials do."""
    from pipeline.build import compose_inputs

    inputs = compose_inputs("diff=vcp", "manoeuvre=lap")
    first_call, wall, _, result = median_runs(inputs, 7)
    simulated = result.summary.end_time_s
    return {"simulated_s": simulated, "median_wall_s": wall, "real_time_factor": simulated / wall,
            "first_run_wall_s (with the envelope)": first_call, "steps": result.steps,
            "lap_time_s": result.summary.lap_time_s}


SPLIT = r"""
import time, json, sys
t0 = time.perf_counter()
from pathlib import Path
from pipeline import schema
from pipeline.job import storage
from pipeline.build import build_inputs, compose_config
from pipeline.job.identity import physics_config, run_id
t1 = time.perf_counter()
cfg = compose_config("diff=vcp", "manoeuvre.speed_mps=27.5")
t2 = time.perf_counter()
result = build_inputs(cfg).simulate()
t3 = time.perf_counter()
physics = physics_config(cfg)
storage.store_run(Path(sys.argv[1]), run_id(physics), result, physics, {})
t4 = time.perf_counter()
print(json.dumps({"import_s": t1 - t0, "composition_s": t2 - t1, "simulation_s": t3 - t2,
                  "storage_s": t4 - t3}))
"""


def whole_process(tmp: Path) -> dict:
    cmd = [PY, "run.py", "diff=vcp", "manoeuvre.speed_mps=27.5", f"store_dir={tmp / 's'}",
           f"hydra.run.dir={tmp / 'run'}", "force=true"]
    timed(cmd)  # numba cache warm
    walls = [timed(cmd)[0] for _ in range(3)]
    split = json.loads(timed([PY, "-c", SPLIT, str(tmp / "split")])[1].stdout)
    interpreter = statistics.median(timed([PY, "-c", "pass"])[0] for _ in range(3))
    return {"python run.py wall_s (median of 3)": statistics.median(walls),
            "bare interpreter start_s": interpreter, **split}


def _stamp(line: str) -> datetime:
    return datetime.strptime(line[1:24], "%Y-%m-%d %H:%M:%S,%f")


def overhead_per_job(tmp: Path, name: str, steady_s: float, n_workers: int) -> float:
    """Seconds per job beyond its simulation: the steady time per job times the workers,
    less the mean simulation wall time the sweep summary records."""
    import pyarrow.parquet as pq

    sims = pq.read_table(tmp / name / "summary.parquet", columns=["sim_wall_time_s"])
    return steady_s * n_workers - statistics.fmean(sims.column(0).to_pylist())


def sweep(args: list[str], tmp: Path, name: str) -> tuple[float, int, float, float]:
    """Wall time, job count, the time until Hydra starts launching (its start-up and the
    sweeper's validation, in the parent process) and the steady job time: seconds per job
    between the 5th and the 5th-last finished job (no start-up or shut-down in it)."""
    started = datetime.now()
    wall, done = timed([PY, "run.py", "-m", *args, f"store_dir={tmp / (name + '-store')}",
                        f"hydra.sweep.dir={tmp / name}"])
    rows = len(list((tmp / name).glob("[0-9]*")))
    lines = (done.stdout + done.stderr).splitlines()
    launch = next(line for line in lines if "Launching" in line or "is launching" in line)
    finished = sorted(_stamp(line) for line in lines if "[lsd_study][INFO] - job " in line)
    steady = ((finished[-5] - finished[4]).total_seconds() / (len(finished) - 9)
              if len(finished) > 10 else math.nan)
    return wall, rows, (_stamp(launch) - started).total_seconds(), steady


def paper_study(tmp: Path, name: str, launcher: list[str]) -> float:
    """``make run`` into an empty store (the characteristics and both sweeps at once, then
    the report), with the launcher overrides ``launcher``."""
    out = tmp / name
    sweep_args = " ".join([f"store_dir={out / 'store'}", *launcher])
    start = time.perf_counter()
    timed(["make", "--no-print-directory", "run", f"STUDY={out}", f"SWEEP_ARGS={sweep_args}"])
    return time.perf_counter() - start


def sweeps(tmp: Path) -> dict:
    out = {"paper study + report, project launcher (2 workers), cold store_s":
           paper_study(tmp, "paper-study", []),
           "paper study + report, Hydra basic launcher, cold store_s":
           paper_study(tmp, "paper-basic", ["hydra/launcher=basic"])}
    grid = ["diff=plate", "diff.preload_n=0,500,1000,1500,2000,2500,3000,3500",
            "manoeuvre.speed_mps=15,20,25,27,27.5"]
    for name, launcher in (("project n_jobs=1", ["hydra.launcher.n_jobs=1"]),
                           ("project n_jobs=2", ["hydra.launcher.n_jobs=2"]),
                           ("joblib n_jobs=2", ["hydra/launcher=joblib_local",
                                                "hydra.launcher.n_jobs=2"])):
        wall, _, before_launch, steady = sweep([*grid, *launcher], tmp,
                                               "forty-" + name.replace(" ", "-").replace("=", ""))
        out[f"40-run sweep, {name}_s"] = wall
        out[f"  start-up and validation before launch ({name})_s"] = before_launch
        out[f"  steady time per job ({name})_s"] = steady
        out[f"  overhead per job beyond its simulation ({name})_s"] = overhead_per_job(
            tmp, "forty-" + name.replace(" ", "-").replace("=", ""), steady,
            1 if "n_jobs=1" in name else 2)
    out["speed-up 1 -> 2 workers"] = (out["40-run sweep, project n_jobs=1_s"]
                                      / out["40-run sweep, project n_jobs=2_s"])
    wall, rows, _, _ = sweep(["diff=open,vcp", "manoeuvre.speed_mps=range(15,25,0.2)",
                              "hydra.launcher.n_jobs=2"], tmp, "hundred")
    out[f"{rows}-run sweep, project launcher, 2 workers_s"] = wall
    return out


def scale(tmp: Path) -> dict:
    angles = ",".join(str(a) for a in range(30, 80, 5))                 # 10 drive ramp angles
    preloads = ",".join(str(p) for p in range(0, 5000, 500))            # 10 preloads
    speeds = ",".join(f"{15 + 1.4 * i:.1f}" for i in range(10))         # 10 speeds, 15-27.6
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    wall, rows, before_launch, steady = sweep(["diff=plate", f"diff.ramp_angle_drive_deg={angles}",
                        f"diff.preload_n={preloads}", f"manoeuvre.speed_mps={speeds}",
                        "hydra.launcher.n_jobs=2"], tmp, "doe")
    job_rss = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    store = tmp / "doe-store"
    stored = sum(p.stat().st_size for p in store.rglob("*") if p.is_file())
    runs = len([p for p in store.iterdir() if not p.name.startswith(".")])
    agg_wall, _ = timed([PY, "-m", "pipeline.job.aggregate", str(tmp / "doe")])
    rep_wall, _ = timed([PY, "-m", "pipeline.report", str(tmp / "doe"), "--out",
                         str(tmp / "doe-report")])
    report_rss = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return {"runs": rows, "wall_s": wall, "runs_per_s": rows / wall,
            "start-up and validation before launch_s": before_launch,
            "steady time per job (2 workers)_s": steady,
            "overhead per job beyond its simulation (2 workers)_s": overhead_per_job(
                tmp, "doe", steady, 2),
            "peak RSS of the sweep's processes_MB": max(job_rss, before) / 1024,
            "aggregation_s": agg_wall, "report_s": rep_wall,
            "peak RSS incl. aggregation and report_MB": report_rss / 1024,
            "stored bytes per run (store)": stored / max(runs, 1)}


def optimisation(tmp: Path) -> dict:
    """``python -m pipeline.optimise -m +experiment=optimise_plate``: 200 trials, 3 runs each,
    into an empty store (target: <= 3 min on 2 cores)."""
    wall, _ = timed([PY, "-m", "pipeline.optimise", "-m", "+experiment=optimise_plate",
                     f"hydra.sweep.dir={tmp / 'optimise'}", f"store_dir={tmp / 'optimise-store'}"])
    import pyarrow.parquet as pq

    trials = pq.read_table(tmp / "optimise" / "trials.parquet").to_pandas()
    return {"trials": len(trials), "completed": int((trials["state"] == "COMPLETE").sum()),
            "wall_s": wall, "trials_per_s": len(trials) / wall}


def accuracy() -> list[dict]:
    from pipeline.build import compose_inputs

    rows = []
    for dt in (0.01, 0.0075, 0.005, 0.0025, 0.00125, 0.0005, 0.00025):
        log = "0.015" if dt == 0.0075 else "0.01"
        inputs = compose_inputs("diff=vcp", "manoeuvre.speed_mps=27.5", f"solver.dt_s={dt}",
                                f"solver.log_interval_s={log}")
        inputs.simulate()
        s = inputs.simulate().summary
        rows.append({"dt_ms": dt * 1e3, "manoeuvre_time_s": s.manoeuvre_time_s,
                     "peak_lateral_acceleration_mps2": s.peak_lateral_acceleration_mps2,
                     "wall_s": s.sim_wall_time_s})
    ref = rows[-1]
    for r in rows:
        r["time_error_ms"] = (r["manoeuvre_time_s"] - ref["manoeuvre_time_s"]) * 1e3
        r["peak_ay_error_mps2"] = (r["peak_lateral_acceleration_mps2"]
                                   - ref["peak_lateral_acceleration_mps2"])
    return rows


def markdown(results: dict) -> str:
    lines = [f"Machine: {results['machine']['cpu']}, {results['machine']['cores']} cores, "
             f"Python {results['machine']['python']}, numba "
             f"{results['machine']['packages']['numba']}; {results['machine']['date_utc']}.", ""]
    for section in ("single_run", "against", "lap", "step_costs", "whole_process", "sweeps",
                    "scale", "optimisation"):
        if section in results:
            lines += [f"**{section.replace('_', ' ')}**", "", "| quantity | value |",
                      "|---|---|"]
            lines += [f"| {k} | {v:.4g} |" if isinstance(v, float) else f"| {k} | {v} |"
                      for k, v in results[section].items()]
            lines.append("")
    lines += ["**accuracy against cost** (27.5 m/s corner, VCP; errors against 0.25 ms)", "",
              "| dt (ms) | time (s) | time error (ms) | peak a_y (m/s^2) | a_y error | wall (s) |",
              "|---|---|---|---|---|---|"]
    lines += [f"| {r['dt_ms']:g} | {r['manoeuvre_time_s']:.5f} | {r['time_error_ms']:+.4f} | "
              f"{r['peak_lateral_acceleration_mps2']:.4f} | {r['peak_ay_error_mps2']:+.5f} | "
              f"{r['wall_s']:.4f} |" for r in results["accuracy"]]
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="skip the 1,000-run sweep")
    parser.add_argument("--out", type=Path, default=ROOT / "outputs" / "benchmarks")
    parser.add_argument("--against", type=Path, metavar="CHECKOUT",
                        help="also time the single run in another checkout (same machine "
                             "phases: the two interleaved)")
    args = parser.parse_args()
    sys.path.insert(0, str(ROOT))  # this checkout's lsd_core, not an installed one's
    from step_costs import step_costs

    results: dict = {"machine": machine()}
    tmp = Path(tempfile.mkdtemp(prefix="lsd-bench-"))
    try:
        for name, run in (("single_run", single_run), ("lap", lap), ("step_costs", step_costs),
                          ("whole_process", lambda: whole_process(tmp)),
                          ("sweeps", lambda: sweeps(tmp)), ("accuracy", accuracy)):
            results[name] = run()
            print(name, json.dumps(results[name], indent=1, default=str), flush=True)
        if args.against:
            results["against"] = against(args.against.resolve())
            print("against", json.dumps(results["against"], indent=1), flush=True)
        if not args.quick:
            results["scale"] = scale(tmp)
            print("scale", json.dumps(results["scale"], indent=1), flush=True)
            results["optimisation"] = optimisation(tmp)
            print("optimisation", json.dumps(results["optimisation"], indent=1), flush=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "benchmarks.json").write_text(json.dumps(results, indent=1, default=str))
    (args.out / "benchmarks.md").write_text(markdown(results))
    print(markdown(results))


if __name__ == "__main__":
    main()
