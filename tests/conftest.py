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
