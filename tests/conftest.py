"""Shared fixtures: Hydra's compose API on the project's conf/ directory."""

from __future__ import annotations

from collections.abc import Callable

import pytest
from hypothesis import settings
from omegaconf import DictConfig

from pipeline.build import compose_config

# Property tests draw the same examples on every run: a green CI stays green for the same code.
settings.register_profile("deterministic", derandomize=True)
settings.load_profile("deterministic")


@pytest.fixture
def compose_cfg() -> Callable[..., DictConfig]:
    """compose_cfg(*overrides) -> the composed configuration, as ``run.py`` would see it."""
    return compose_config


#: The test files that take longest (each runs several sweeps), first: with one worker per
#: file (make test), the workers then end together instead of one waiting on the last long file.
LONGEST_FIRST = ("test_report.py", "test_standard_tests.py", "test_pipeline.py",
                 "test_optimise.py", "test_vehicle.py", "test_launcher.py", "test_faults.py")


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    rank = {name: k for k, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))  # stable: the rest kept
