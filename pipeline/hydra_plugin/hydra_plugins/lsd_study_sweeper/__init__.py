"""Hydra plugin shim: the sweeper of :mod:`pipeline.sweeper` under Hydra's plugin namespace."""

from pipeline import sweeper as _sweeper


class CoveringSweeper(_sweeper.CoveringSweeperBase):
    """Hydra's basic sweeper validating a covering subset of the jobs (pipeline.sweeper)."""
