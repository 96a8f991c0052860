"""The project's Hydra plugins, under Hydra's ``hydra_plugins`` namespace (Hydra takes sweepers
and launchers only from there): the covering-validation sweeper of :mod:`pipeline.launch.sweeper`
and the launcher of :mod:`pipeline.launch.launcher`.

This folder (``pipeline/launch/plugins``) joins the namespace through
:func:`pipeline.launch.plugins.use`, which ``run.py`` calls before Hydra scans for plugins, so
a plain ``pip install -e .`` or ``pip install .`` is enough.
"""

from hydra._internal.core_plugins.basic_sweeper import BasicSweeper

from pipeline import optimise as _optimise
from pipeline.launch import launcher as _launcher
from pipeline.launch import sweeper as _sweeper


class CoveringSweeper(_sweeper.CoveringValidation, BasicSweeper):
    """Hydra's basic sweeper validating a covering subset of the jobs (pipeline.launch.sweeper)."""


class StudyLauncher(_launcher.StudyLauncherBase):
    """Composes once per config structure; forked workers for the whole sweep."""


class ChunkedSubmititLauncher(_launcher.ChunkedSubmititLauncherBase):
    """Several jobs per submitit array task (Slurm, or submitit's local executor)."""


class OptunaStudySweeper(_optimise.OptunaStudySweeperBase):
    """Ask-and-tell Optuna study over a differential setup (pipeline.optimise)."""
