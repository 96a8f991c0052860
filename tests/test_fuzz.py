"""Config fuzz: every numeric key given zero, negative, NaN, inf, huge and wrong-type values.

Each case is set on a composed config as a command-line override would be (the structured
schema converts or rejects the value), then built and, if it is accepted, simulated. It must
end in one of three ways: rejected by the schema with a message naming the key (Hydra's own
error at composition), rejected by lsd_core with one line ``key=value: rule``, or a run that
ends (ok or failed with its reason) within the manoeuvre's time limit. Never another
exception, never a hang.
"""

from __future__ import annotations

import math
import random

import pytest
from omegaconf import DictConfig, ListConfig, OmegaConf
from omegaconf.errors import ValidationError

from lsd_core import ParameterError
from pipeline.build import build_inputs, compose_config

BAD_VALUES = (0, -1.0, math.nan, math.inf, -math.inf, 1e300, "abc", True)
PHYSICS = ("vehicle", "tyre", "diff", "manoeuvre", "driver", "solver")
#: options whose keys together cover every numeric key of the physics groups
BASES = ("diff=vcp", "diff=vcp manoeuvre=skidpan")


def numeric_keys(cfg: DictConfig) -> list[str]:
    """Every numeric leaf (and the first element of every numeric list) of the physics."""
    keys = []

    def walk(node, prefix: str) -> None:
        if isinstance(node, DictConfig):
            for k in node:
                walk(node[k], f"{prefix}.{k}")
        elif isinstance(node, ListConfig):
            if len(node) and isinstance(node[0], int | float):
                keys.append(f"{prefix}[0]")
        elif isinstance(node, int | float) and not isinstance(node, bool):
            keys.append(prefix)

    for group in PHYSICS:
        walk(cfg[group], group)
    return keys


def outcome(cfg: DictConfig, changes: dict[str, object]) -> str:
    """'schema', 'rejected' or the run's status; asserts the message and the step bound."""
    cfg = cfg.copy()
    for key, value in changes.items():
        try:
            OmegaConf.update(cfg, key, value, merge=False)
        except ValidationError as err:
            assert key.split("[")[0].rsplit(".", 1)[-1] in str(err), str(err)
            return "schema"
    try:
        inputs = build_inputs(cfg)
    except ParameterError as err:
        message = str(err)
        assert "\n" not in message and "=" in message and ": " in message, message
        assert message.split("=", 1)[0].split(".")[0] in PHYSICS, message
        return "rejected"
    try:
        result = inputs.simulate()
    except ParameterError as err:  # a request the car cannot start (e.g. a speed too high)
        assert "\n" not in str(err), str(err)
        return "rejected"
    # never a hang: the run ends within the steps its time limit allows
    assert result.steps <= math.ceil(inputs.manoeuvre.model().time_limit_s / inputs.solver.dt_s)
    summary = result.summary
    assert summary.status in ("ok", "failed")
    assert summary.status == "ok" or summary.error, "a failed run must give its reason"
    return summary.status


@pytest.fixture(scope="module")
def bases():
    return [compose_config(*b.split()) for b in BASES]


def test_every_numeric_key_with_every_bad_value(bases):
    tried, outcomes = 0, {}
    for base in bases:
        for key in numeric_keys(base):
            for value in BAD_VALUES:
                result = outcome(base, {key: value})
                outcomes[result] = outcomes.get(result, 0) + 1
                tried += 1
    # non-finite and wrong-type values never get through to a simulation
    assert tried > 500 and outcomes.get("rejected", 0) > 300, outcomes


def test_random_combinations_of_bad_and_good_values(bases):
    rng = random.Random(8)
    for _ in range(60):
        base = rng.choice(bases)
        keys = rng.sample(numeric_keys(base), 3)
        changes = {}
        for key in keys:
            good = OmegaConf.select(base, key)
            changes[key] = rng.choice([*BAD_VALUES, good * rng.uniform(0.5, 2.0)])
        outcome(base, changes)


def test_non_finite_values_are_always_refused(bases):
    base = bases[0]
    for key in numeric_keys(base):
        for value in (math.nan, math.inf, -math.inf):
            assert outcome(base, {key: value}) in ("schema", "rejected"), (key, value)
