"""One run, from a composed config to the store: the config schema (``schema``), config to
lsd_core objects (``build``), run ids (``identity``), the store's files (``storage``), run or
reuse (``run``) and a sweep's summary of its jobs (``aggregate``).

Imports lsd_core, Hydra's public API and its own modules; nothing else of the pipeline.
"""
