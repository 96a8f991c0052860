"""lsd-study's pipeline: from a Hydra config to stored runs, and everything that reads them.

Layers, each importing only those below it (``tests/test_structure.py`` checks it):

- :mod:`pipeline.schema` and :mod:`pipeline.build`: the config schema, and config to
  lsd_core objects (``compose_inputs``, the public entry the notebooks use);
- :mod:`pipeline.job`: one run, from a composed config to the store (run ids, the store's
  files, run or reuse, sweep summaries);
- :mod:`pipeline.results`: the read side (the job row's spec, a study's stored results),
  on the store's files;
- :mod:`pipeline.launch`: the Hydra glue that runs many jobs (the task function and the sweep
  callback, the launcher, the sweeper, command-line messages, the plugin shims, every private
  Hydra name);
- at the top level, the tools that build on the store: ``verify``, ``optimise``,
  ``calibrate``, ``characteristics``, the catalogue (``runs``), the notebook's analysis
  (``explore``) and the report (:mod:`pipeline.report`).
"""
