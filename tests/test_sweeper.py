"""The covering validation of the sweeper: which jobs it composes, and that it still fails
a sweep with a value that cannot be composed before any job runs."""

from __future__ import annotations

import itertools

from helpers import run

from pipeline.launch.sweeper import covering_subset


def is_group(key: str) -> bool:
    return key in ("diff", "hydra/launcher")


def test_covering_subset_of_a_factorial_sweep():
    batch = [[f"diff={d}", f"a={a}", f"b={b}", f"c={c}"]
             for d, a, b, c in itertools.product(("plate", "vcp"), range(5), range(4), range(3))]
    chosen = covering_subset(batch, is_group)
    assert len(chosen) <= 2 * (5 + 4 + 3)  # instead of 120
    assert chosen == [job for job in batch if job in chosen]  # in job order
    for job in batch:  # every value override is composed with every structure
        for override in job[1:]:
            assert any(c[0] == job[0] and override in c for c in chosen), (job, override)


def test_adds_deletes_and_packages_are_structure():
    batch = [["+experiment=a", "x=1"], ["+experiment=b", "x=1"], ["~y", "x=1"],
             ["k@p=1", "x=1"], ["+experiment=a", "x=1"]]
    assert covering_subset(batch, is_group) == batch[:4]


def test_a_value_that_cannot_compose_still_fails_the_sweep_before_launch(tmp_path):
    sweep = tmp_path / "sweep"
    done = run(["-m", "diff=open,vcp", "manoeuvre.speed_mps=15,20",
                "vehicle.mass_kg=1000,abc", f"hydra.sweep.dir={sweep}"], tmp_path, check=False)
    assert done.returncode == 1 and "Traceback" not in done.stderr
    assert "Value 'abc' of type 'str' could not be converted to Float" in done.stderr
    assert not list(sweep.glob("[0-9]*"))  # no job ran
