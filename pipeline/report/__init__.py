"""The report: every figure and table regenerated from stored results, never simulating.

``python -m pipeline.report SWEEP_DIR ... --out DIR`` (:mod:`pipeline.report.page`). The
modules: :mod:`~pipeline.report.kit` (colours, formatting, figure and table files, the section
record), :mod:`~pipeline.report.paper` (the paper's figures and Table 1),
:mod:`~pipeline.report.standard` (the standard tests), :mod:`~pipeline.report.optimisation`
(a setup optimisation), :mod:`~pipeline.report.sweeps` (any other sweep) and
:mod:`~pipeline.report.page` (the HTML page, the drawing pool, the command line). They read
results through :mod:`pipeline.results` only; ``kit`` imports no other report module, and
this package's ``__init__`` imports none, so :mod:`pipeline.explore` may use the kit.
"""
