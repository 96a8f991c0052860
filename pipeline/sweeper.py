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

Hydra only loads sweepers from its ``hydra_plugins`` namespace; the 3-line shim that puts
this class there is the package in ``pipeline/hydra_plugin/`` (installed by the Makefile),
selected by ``conf/hydra/sweeper/covering.yaml``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from hydra._internal.core_plugins.basic_sweeper import BasicSweeper

STRUCTURAL_PREFIXES = ("+", "~")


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
            structural = key.startswith(STRUCTURAL_PREFIXES) or "@" in key or is_group(key)
            (structure if structural else values).append(override)
        pairs = {(tuple(structure), value) for value in ["", *values]}
        if not pairs <= seen:
            chosen.append(overrides)
            seen |= pairs
    return chosen


class CoveringSweeperBase(BasicSweeper):
    """:class:`BasicSweeper` whose pre-launch validation composes :func:`covering_subset`."""

    def validate_batch_is_legal(self, batch: Sequence[Sequence[str]]) -> None:
        assert self.hydra_context is not None and self.config is not None
        loader = self.hydra_context.config_loader
        groups: dict[str, set[str]] = {}

        def is_group(key: str) -> bool:
            parent, _, name = key.rpartition("/")
            if parent not in groups:
                groups[parent] = set(loader.list_groups(parent))
            return name in groups[parent]

        for overrides in covering_subset(batch, is_group):
            loader.load_sweep_config(self.config, list(overrides))
