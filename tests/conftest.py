"""Shared fixtures: Hydra's compose API on the project's conf/ directory."""

from __future__ import annotations

from collections.abc import Callable

import pytest
from omegaconf import DictConfig

from pipeline.build import compose_config


@pytest.fixture
def compose_cfg() -> Callable[..., DictConfig]:
    """compose_cfg(*overrides) -> the composed configuration, as ``run.py`` would see it."""
    return compose_config
