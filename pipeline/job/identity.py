"""Run identity: a short hash of the physics configuration and of the code that simulates it.

run_id = sha256 over the resolved physics groups (vehicle, tyre with the sha256 of its .tir
file, diff, manoeuvre with the sha256 of each data file it names, driver, solver; not Hydra's
paths or the launcher) and over the source
of ``lsd_core`` and of ``pipeline/build.py`` (which maps the config to it). Same config and
same code give the same id; any change to either gives a new one.
"""

from __future__ import annotations

import copy
import hashlib
import json
from collections.abc import Mapping
from functools import lru_cache
from pathlib import Path
from typing import Any

from omegaconf import DictConfig

from lsd_core.compiled import source_digest
from pipeline import build
from pipeline.job.storage import RUN_ID_LENGTH, sha256_file


@lru_cache(maxsize=1)
def code_digest() -> str:
    """sha256 of the simulation code: every lsd_core module and pipeline/build.py."""
    digest = hashlib.sha256(source_digest().encode())
    digest.update(Path(build.__file__).read_bytes())
    return digest.hexdigest()


def physics_config(cfg: DictConfig, plain: Mapping[str, Any] | None = None
                   ) -> dict[str, Any]:
    """The resolved physics groups as plain data, unset fields dropped, the .tir file and the
    manoeuvre's data files hashed (``tir_sha256``, ``<key>_sha256``), the solver's step that
    of the manoeuvre (:func:`pipeline.build.resolved_solver`: a run's id and stored config
    name the step it was integrated with, not the table it came from).

    ``plain``: the same config as plain data, unresolved, where the caller has it (the
    project's launcher keeps each job's: :func:`pipeline.launch.launcher.task_plain`). A copy of it
    is the same data as the config's conversion at a seventh of the cost (0.13 against 0.95
    ms a job), unless the physics groups hold an interpolation: then the config is converted
    (OmegaConf resolves it)."""
    given = None if plain is None else {group: plain[group] for group in build.PHYSICS_GROUPS}
    # a copy: the launcher's data serves the structure's later jobs
    source = cfg if given is None or _interpolated(given) else copy.deepcopy(given)
    physics = {group: build.plain(source[group]) for group in build.PHYSICS_GROUPS}
    physics["solver"] = build.resolved_solver(physics["solver"], physics["manoeuvre"]["kind"])
    physics["tyre"]["tir_sha256"] = file_sha256(build.tir_path(physics["tyre"]))
    for key, path in build.manoeuvre_files(physics["manoeuvre"]).items():
        physics["manoeuvre"][f"{key}_sha256"] = file_sha256(path)
    return physics


def _interpolated(node: Any) -> bool:
    """Whether a string in plain data (dicts, lists, scalars) holds an interpolation."""
    if isinstance(node, dict):
        return any(map(_interpolated, node.values()))
    if isinstance(node, list):
        return any(map(_interpolated, node))
    return isinstance(node, str) and "${" in node


def file_sha256(path: Path) -> str:
    """sha256 of a file, computed once per file version (modification time and size) in a
    process: every job of a sweep hashes the same .tir file."""
    stat = path.stat()
    return _sha256_of(str(path), stat.st_mtime_ns, stat.st_size)


@lru_cache(maxsize=16)
def _sha256_of(path: str, mtime_ns: int, size: int) -> str:
    return sha256_file(Path(path))


def run_id(physics: dict[str, Any]) -> str:
    """Short content hash of a physics config and the code digest."""
    blob = json.dumps({"physics": physics, "code": code_digest()}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:RUN_ID_LENGTH]
