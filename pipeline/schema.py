"""Structured-config schemas, generated from the lsd_core parameter dataclasses.

Each config group gets one schema in Hydra's ConfigStore (group ``schema/<group>``, merged
first by ``conf/config.yaml``), so a misspelt key or a wrong type fails at composition with
Hydra's own message. Range checks stay in lsd_core, where the parameters enter.

- ``vehicle``, ``driver``, ``solver``: every field required (the YAML documents every value);
  the solver's ``dt_s`` may be null (each manoeuvre's own step, ``step_s``).
- ``diff``: ``kind`` plus every field of every registered model's parameter groups, optional:
  an option sets the fields of its kind (``vcp`` both plate and viscous coupling), and
  ``pipeline.build`` rejects a field that its kind does not use.
- ``manoeuvre``: ``kind`` plus every registered manoeuvre's fields, optional, likewise.
- ``tyre``: the .tir file and its scaling-factor overrides.
"""

from __future__ import annotations

import dataclasses
import typing
from dataclasses import MISSING, dataclass, field
from typing import Any

from hydra.core.config_store import ConfigStore

from lsd_core.differentials import DIFFERENTIALS
from lsd_core.driver import DriverParams
from lsd_core.manoeuvres import MANOEUVRES
from lsd_core.simulate import SolverParams
from lsd_core.vehicle import VehicleParams


@dataclass
class TyreSchema:
    tir_file: str = MISSING  # type: ignore[assignment]
    scaling: dict[str, float] = field(default_factory=dict)
    transient: dict[str, float] = field(default_factory=dict)


def _schema(name: str, sources: tuple[type, ...], optional: bool,
            extra: tuple[tuple[str, Any, Any], ...] = ()) -> type:
    """A dataclass with the fields of ``sources`` (required, or Optional = None)."""
    specs: list[tuple[str, Any, Any]] = list(extra)
    for source in dict.fromkeys(sources):  # each parameter group once
        hints = typing.get_type_hints(source)
        for f in dataclasses.fields(source):
            kind = hints[f.name]
            if any(f.name == spec[0] for spec in specs):
                continue  # a field two manoeuvres share
            if optional:
                specs.append((f.name, typing.Optional[kind], field(default=None)))  # noqa: UP045
            else:
                specs.append((f.name, kind, field(default=MISSING)))
    return dataclasses.make_dataclass(name, specs)


SCHEMAS: dict[str, type] = {
    "vehicle": _schema("VehicleSchema", (VehicleParams,), optional=False),
    "driver": _schema("DriverSchema", (DriverParams,), optional=False),
    "solver": _schema("SolverSchema", (SolverParams,), optional=False, extra=(
        ("dt_s", typing.Optional[float], field(default=MISSING)),  # noqa: UP045
        ("step_s", dict[str, float], field(default=MISSING)))),
    "diff": _schema("DiffSchema", tuple(params for model in DIFFERENTIALS.values()
                                        for params in model.parts.values()), optional=True,
                    extra=(("kind", str, field(default=MISSING)),)),
    "manoeuvre": _schema("ManoeuvreSchema", tuple(MANOEUVRES.values()), optional=True,
                         extra=(("kind", str, field(default=MISSING)),)),
    "tyre": TyreSchema,
}


def register() -> None:
    """Store every schema in Hydra's ConfigStore (idempotent)."""
    store = ConfigStore.instance()
    for group, schema in SCHEMAS.items():
        store.store(group=f"schema/{group}", name=group, node=schema)
