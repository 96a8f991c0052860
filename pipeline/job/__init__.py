"""One run, from a composed config to the store: run ids (``identity``), the store's files
(``storage``), run or reuse (``run``) and a sweep's summary of its jobs (``aggregate``).

Imports lsd_core, Hydra's public API, :mod:`pipeline.build` and :mod:`pipeline.schema` (the
config layer below it) and its own modules; nothing else of the pipeline.
"""
