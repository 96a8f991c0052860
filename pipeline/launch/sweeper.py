"""Hydra's basic sweeper, validating a covering subset of the jobs instead of every job.

Before launching, Hydra's ``BasicSweeper`` composes every job's config once more in the
launching process, only to fail early on a config that cannot be composed. Composition costs
0.2-0.3 s here, so a 1,000-run sweep spent four to five minutes in that serial check before
its first job ran. Whether a value override (``diff.preload_n=500``) composes depends only on
the config structure it lands in (the group options chosen and the keys added or deleted),
so it suffices to compose, for every distinct structure, a set of jobs in which every value
override of that structure occurs once: for an a x b x c factorial sweep of values about
a + b + c compositions instead of a * b * c. Everything else (job order, batches, launching)
is Hydra's.

Hydra only loads sweepers from its ``hydra_plugins`` namespace; the shim that puts this class
there is ``pipeline/launch/plugins/hydra_plugins/lsd_study`` (:mod:`pipeline.launch.plugins`),
selected by ``conf/hydra/sweeper/covering.yaml``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from functools import lru_cache
from typing import Any

from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.core.override_parser.types import Override

STRUCTURAL_PREFIXES = ("+", "~")


@lru_cache(maxsize=4096)
def parse_override(line: str) -> Override:
    """One command-line override parsed by Hydra's grammar (cached: a sweep repeats a few
    distinct lines many times, and a parsed override is only read)."""
    return OverridesParser.create().parse_override(line)


def is_structural(key: str, is_group: Callable[[str], bool]) -> bool:
    """Whether an override of ``key`` changes the config's structure: a group selection
    (``diff=vcp``), an add, delete or package override (``+experiment=...``, ``~key``,
    ``key@pkg=...``); the rest are value overrides of existing keys."""
    return key.startswith(STRUCTURAL_PREFIXES) or "@" in key or is_group(key)


def group_checker(config_loader: Any) -> Callable[[str], bool]:
    """``is_group(key)``: whether ``key`` names a config group (listings cached)."""
    groups: dict[str, set[str]] = {}

    def is_group(key: str) -> bool:
        parent, _, name = key.rpartition("/")
        if parent not in groups:
            groups[parent] = set(config_loader.list_groups(parent))
        return name in groups[parent]
    return is_group


def covering_subset(batch: Sequence[Sequence[str]],
                    is_group: Callable[[str], bool]) -> list[Sequence[str]]:
    """The jobs of ``batch`` to compose so every (structure, value override) pair is tried.

    A job's structure is its group selections (``diff=vcp``, ``hydra/launcher=...``) and its
    add, delete and package overrides (``+experiment=...``, ``~key``, ``key@pkg=...``); the
    rest are value overrides of existing keys. Jobs keep their order.
    """
    chosen: list[Sequence[str]] = []
    seen: set[tuple[tuple[str, ...], str]] = set()
    for overrides in batch:
        structure, values = [], []
        for override in overrides:
            key = override.split("=", 1)[0]
            (structure if is_structural(key, is_group) else values).append(override)
        pairs = {(tuple(structure), value) for value in ["", *values]}
        if not pairs <= seen:
            chosen.append(overrides)
            seen |= pairs
    return chosen


class CoveringValidation:
    """The pre-launch validation of Hydra's ``BasicSweeper``, composing :func:`covering_subset`.

    A mixin, put before ``BasicSweeper`` by the plugin class: Hydra's plugin scan executes
    its core plugin modules afresh, so a ``BasicSweeper`` imported here before the scan
    would be a stale class for Hydra's ``super()`` calls.
    """

    hydra_context: Any
    config: Any
    launcher: Any

    def validate_batch_is_legal(self, batch: Sequence[Sequence[str]]) -> None:
        assert self.hydra_context is not None and self.config is not None
        if getattr(self.launcher, "validates_jobs", False):
            return  # the project's launcher applies every job's overrides before it starts
        loader = self.hydra_context.config_loader
        for overrides in covering_subset(batch, group_checker(loader)):
            loader.load_sweep_config(self.config, list(overrides))
