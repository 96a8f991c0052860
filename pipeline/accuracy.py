"""The numerics' accuracy budget: every run of the paper study, the standard tests and the lap
against a reference solution, the same config with the car integrated at ``REFERENCE_DT_S`` and
its driver sampled at 400 Hz (``REFERENCE_DRIVER_SAMPLE_S``, ``driver.sample_time_s``): the
car refined, the controller of a 2.5 ms step kept, as the limits at the slip saturations move
with the driver's rate (docs/benchmarks.md). A manoeuvre at a longer step (conf/solver) samples
its driver every step, and is judged against the same reference.

``python -m pipeline.accuracy`` runs every case at its configured numerics and prints each
number against the stored reference (``pipeline/reference/numerics_reference.json``) and its
budget; ``--write`` recomputes the reference first (a change of physics or defaults needs it;
a change of numerics must not). The budget: manoeuvre, lap and sector times within 1 ms, peak
and limit lateral accelerations within 0.01 m/s^2, the tests' characteristic values within
0.5 % of the reference (at least 0.002 in their unit, for ratios and near-zero values).
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import os
from concurrent.futures import ProcessPoolExecutor
from datetime import UTC, datetime
from pathlib import Path
from typing import NamedTuple

from lsd_core.manoeuvres.liftoff import PowerOffReaction
from lsd_core.manoeuvres.steady_circle import SteadyStateGradients
from pipeline.build import compose_inputs
from pipeline.job.identity import code_digest

REFERENCE = Path(__file__).resolve().parent / "reference" / "numerics_reference.json"
#: The reference's step (s): ten times finer than the default's
REFERENCE_DT_S = 0.00025
#: The reference's driver sample time (s): 400 Hz
REFERENCE_DRIVER_SAMPLE_S = 0.0025
TIME_BUDGET_S = 1e-3
LATERAL_BUDGET_MPS2 = 0.01
RELATIVE_BUDGET = 0.005
ABSOLUTE_FLOOR = 0.002
LATERAL = ("peak_lateral_acceleration_mps2", "lateral_acceleration_limit_mps2")
#: The numbers each manoeuvre is judged by (summary fields).
NUMBERS = {
    "corner": ("manoeuvre_time_s", "peak_lateral_acceleration_mps2"),
    "skidpan": ("lateral_acceleration_limit_mps2",),
    "liftoff": tuple(f"liftoff_{name}" for name in PowerOffReaction._fields),
    "split_mu": ("manoeuvre_time_s", "max_steer_correction_rad", "max_yaw_rate_radps"),
    "steady_circle": (*SteadyStateGradients._fields, "lateral_acceleration_limit_mps2"),
    "braking": ("braking_distance_m", "mean_fully_developed_deceleration_mps2"),
    "lap": ("lap_time_s", "sector_1_time_s", "sector_2_time_s", "sector_3_time_s"),
}
PAPER_DIFFS = ("open", "locked", "plate", "vc", "vcp")
ALL_DIFFS = (*PAPER_DIFFS, "torsen", "active")


class Case(NamedTuple):
    """One run: its name (the key of its reference), manoeuvre and overrides."""

    name: str
    manoeuvre: str
    overrides: tuple[str, ...]


def cases() -> list[Case]:
    """The paper study's runs, the standard tests' experiments and the seven differentials'
    laps of both circuits (the experiments of conf/experiment/)."""
    found = [Case(f"corner {d} {v:g}", "corner", (f"diff={d}", f"manoeuvre.speed_mps={v}"))
             for d, v in itertools.product(PAPER_DIFFS, (15.0, 27.5, 28.0))]
    found += [Case(f"skidpan {d}", "skidpan", ("manoeuvre=skidpan", f"diff={d}"))
              for d in PAPER_DIFFS]
    found += [Case(f"liftoff {d} {a:g} {g}", "liftoff", (
        "manoeuvre=liftoff", f"diff={d}", f"manoeuvre.initial_lateral_acceleration_mps2={a}",
        f"manoeuvre.gear_above_rule={g}"))
        for d, a, g in itertools.product(ALL_DIFFS, range(4, 15), (0, 1))]
    for kind in ("split_mu", "steady_circle"):
        found += [Case(f"{kind} {d}", kind, (f"manoeuvre={kind}", f"diff={d}"))
                  for d in ALL_DIFFS]
    found += [Case(f"braking {d} {mu:g}", "braking", (
        "manoeuvre=braking", f"diff={d}", f"manoeuvre.low_friction_scale={mu}"))
        for d, mu in itertools.product(ALL_DIFFS, (1.0, 0.3))]
    found += [Case(f"lap {t} {d}", "lap", ("manoeuvre=lap", f"track={t}", f"diff={d}"))
              for t, d in itertools.product(("brands_hatch", "oschersleben"), ALL_DIFFS)]
    return found


def allowed(name: str, reference: float) -> float:
    """The budget of a number against its reference value (module docstring)."""
    if name.endswith("_time_s"):
        return TIME_BUDGET_S
    if name in LATERAL:
        return LATERAL_BUDGET_MPS2
    return max(RELATIVE_BUDGET * abs(reference), ABSOLUTE_FLOOR)


def numbers(case: Case, dt_s: float | None = None) -> dict[str, float]:
    """A case's judged numbers, at the configured step or at ``dt_s`` with the reference's
    driver (``REFERENCE_DRIVER_SAMPLE_S``); NaN for a failed run's."""
    refined = () if dt_s is None else (
        f"solver.dt_s={dt_s}", f"driver.sample_time_s={REFERENCE_DRIVER_SAMPLE_S}")
    summary = compose_inputs(*case.overrides, *refined).simulate().summary
    return {name: float(getattr(summary, name)) if summary.status == "ok" else math.nan
            for name in NUMBERS[case.manoeuvre]}


def _reference_numbers(case: Case) -> dict[str, float]:
    return numbers(case, REFERENCE_DT_S)


def write_reference(workers: int) -> dict:
    """Integrate every case at the reference step and store the numbers."""
    found = cases()
    with ProcessPoolExecutor(workers) as pool:
        values = list(pool.map(_reference_numbers, found, chunksize=4))
    reference = {"dt_s": REFERENCE_DT_S, "code_digest": code_digest(),
                 "written_utc": datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
                 "cases": {c.name: v for c, v in zip(found, values, strict=True)}}
    REFERENCE.write_text(json.dumps(reference, indent=1, sort_keys=True) + "\n")
    return reference


class Judged(NamedTuple):
    """One number of a case against its reference: the difference and the budget."""

    case: str
    name: str
    value: float
    reference: float
    difference: float
    budget: float

    @property
    def ok(self) -> bool:
        both_missing = math.isnan(self.value) and math.isnan(self.reference)
        return both_missing or abs(self.difference) <= self.budget


def judge(case: Case, reference: dict[str, float]) -> list[Judged]:
    """The case at its configured numerics against its stored reference numbers."""
    got = numbers(case)
    return [Judged(case.name, name, got[name], reference[name], got[name] - reference[name],
                   allowed(name, reference[name])) for name in NUMBERS[case.manoeuvre]]


def load_reference() -> dict:
    return json.loads(REFERENCE.read_text())


def _judge(item: tuple[Case, dict[str, float]]) -> list[Judged]:
    return judge(*item)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true",
                        help="recompute the reference first (every case at the fine step)")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    args = parser.parse_args(argv)
    reference = write_reference(args.workers) if args.write else load_reference()
    found = [c for c in cases() if c.name in reference["cases"]]
    with ProcessPoolExecutor(args.workers) as pool:
        judged = [j for rows in pool.map(_judge, [(c, reference["cases"][c.name])
                                                  for c in found], chunksize=4) for j in rows]
    print(f"reference: dt {reference['dt_s'] * 1e3:g} ms, written {reference['written_utc']}")
    print("| case | number | value | reference | difference | budget | within |")
    print("|---|---|---|---|---|---|---|")
    for j in judged:
        print(f"| {j.case} | {j.name} | {j.value:.6g} | {j.reference:.6g} | "
              f"{j.difference:+.3g} | {j.budget:.3g} | {'yes' if j.ok else 'NO'} |")
    worst: dict[str, Judged] = {}
    for j in judged:
        kind = j.case.split()[0]
        share = abs(j.difference) / j.budget if not math.isnan(j.difference) else 0.0
        if kind not in worst or share > abs(worst[kind].difference) / worst[kind].budget:
            worst[kind] = j
    print(f"\n{sum(j.ok for j in judged)} of {len(judged)} numbers within the budget; the "
          "largest share of its budget per manoeuvre:")
    for kind, j in worst.items():
        print(f"  {kind}: {j.case} {j.name} {j.difference:+.3g} of {j.budget:.3g}")


if __name__ == "__main__":
    main()
