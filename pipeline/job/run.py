"""Run or reuse one simulation in the store: the run's provenance and the store's copy.

Imports lsd_core and :mod:`pipeline.job` only (as every module of this package).
"""

from __future__ import annotations

import logging
import platform
import socket
import subprocess
from datetime import UTC, datetime
from functools import lru_cache
from importlib import metadata
from pathlib import Path
from typing import Any

from hydra.errors import HydraException
from omegaconf.errors import OmegaConfBaseException

from lsd_core import ParameterError, TirFileError
from pipeline.job import storage
from pipeline.job.build import build_inputs
from pipeline.job.identity import code_digest, run_id

log = logging.getLogger("lsd_study")
ROOT = Path(__file__).resolve().parents[2]
#: Errors that are the user's to fix (bad input, a .tir file, an unwritable or full store, a
#: config Hydra or OmegaConf refuses): one line. Anything else is a bug and keeps its trace.
INPUT_ERRORS = (ParameterError, TirFileError, storage.StoreError, HydraException,
                OmegaConfBaseException)


@lru_cache(maxsize=1)
def environment() -> dict[str, Any]:
    """Provenance that does not change within a process: code version, packages, host."""
    def git(*args: str) -> str:
        try:
            return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True,
                                  timeout=10, check=True).stdout.strip()
        except (OSError, subprocess.SubprocessError):
            return "unknown"
    packages = ("numpy", "scipy", "numba", "pyarrow", "hydra-core", "omegaconf")
    return {
        "code_digest": code_digest(),
        "git_commit": git("rev-parse", "HEAD"),
        "git_dirty": git("status", "--porcelain", "--untracked-files=no") not in ("",),
        "python": platform.python_version(),
        "packages": {name: metadata.version(name) for name in packages},
        "host": socket.gethostname(),
    }


def stored_run(physics: dict[str, Any], store: Path, force: bool = False
               ) -> tuple[str, dict[str, Any], bool]:
    """The run of a physics config from the store, simulated and stored first unless it is
    there (or ``force``): (run id, its result row, whether it was a cache hit). The run id is
    the one ``run.py`` gives the same physics."""
    inputs = build_inputs(physics)
    rid = run_id(physics)
    run_dir = store / rid
    cache_hit = not force and storage.verified_provenance(run_dir) is not None
    if cache_hit:
        stored = storage.read_table(run_dir / storage.RESULT).to_pylist()[0]  # checksum verified
    else:
        if run_dir.exists():
            log.info("replacing stored run %s (%s)", rid, "force" if force else "corrupt")
            storage.discard_run(store, rid)
        result = inputs.simulate()
        storage.store_run(store, rid, result, physics, {
            **environment(), "started_utc": datetime.now(UTC).isoformat()})
        stored = storage.result_row(result)  # what was stored, without reading it back
    return rid, stored, cache_hit
