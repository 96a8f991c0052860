"""The Hydra glue that runs many jobs: the task function and the sweep callback (``jobs``),
the project's launcher (``launcher``), the covering sweeper (``sweeper``), command-line
messages (``cli``), what the chunked launcher asks Slurm (``slurm``), the plugin shims on
Hydra's namespace (``plugins``) and every private Hydra, OmegaConf or logging name the
launcher uses (``hydra_private``).

Imports :mod:`pipeline.job` and its own modules (the plugin shims
also the optimiser, whose sweeper they register).
"""
