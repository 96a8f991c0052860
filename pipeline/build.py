"""Composed configuration -> lsd_core objects (the one place config values meet the physics).

``compose_inputs("diff=vcp", "manoeuvre.speed_mps=15")`` gives the same objects a run of
``python run.py diff=vcp manoeuvre.speed_mps=15`` simulates, for notebooks and tests.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import MISSING, dataclass, fields
from functools import lru_cache
from pathlib import Path
from typing import Any

from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from omegaconf import DictConfig, OmegaConf

from lsd_core import Differential, MagicFormula, ParameterError, TirFileError
from lsd_core.differentials import DIFFERENTIALS
from lsd_core.driver import DriverParams
from lsd_core.manoeuvre import Manoeuvre
from lsd_core.manoeuvres import MANOEUVRES
from lsd_core.simulate import SimulationResult, SolverParams, simulate
from lsd_core.vehicle import VehicleParams
from pipeline import schema

CONF_DIR = Path(__file__).resolve().parent.parent / "conf"
#: The groups whose values define a run's physics (and so its run id).
PHYSICS_GROUPS = ("vehicle", "tyre", "diff", "manoeuvre", "driver", "solver")


@dataclass(frozen=True)
class RunInputs:
    """Everything one simulation needs, built and validated."""

    vehicle: VehicleParams
    tyre: MagicFormula
    diff: Differential
    driver: DriverParams
    manoeuvre: Manoeuvre
    solver: SolverParams

    def simulate(self) -> SimulationResult:
        return simulate(self.vehicle, self.tyre, self.diff, self.driver, self.manoeuvre,
                        self.solver)


def plain(node: DictConfig | dict[str, Any]) -> dict[str, Any]:
    """A config node as plain Python, without the fields left unset (None)."""
    if isinstance(node, DictConfig):
        node = OmegaConf.to_container(node, resolve=True)  # type: ignore[assignment]
    return {k: v for k, v in dict(node).items() if v is not None}


#: The project's folder: a relative ``tyre.tir_file`` may also be given from here.
PROJECT_DIR = CONF_DIR.parent


def config_file(key: str, value: str, group: str) -> Path:
    """The file a config value names: an absolute path, or one relative to conf/GROUP/ (as
    the options there give it) or to the project's folder; a file in neither place is a
    FileNotFoundError whose one line names the key and both places."""
    given = Path(value).expanduser()
    places = [given] if given.is_absolute() else [CONF_DIR / group / given,
                                                 PROJECT_DIR / given]
    for path in places:
        if path.is_file():
            return path
    raise FileNotFoundError(f"{key}={value}: no such file (looked for "
                            + " and ".join(str(p) for p in places) + ")")


def tir_path(tyre_cfg: dict[str, Any]) -> Path:
    """The .tir file of a ``tyre`` node (:func:`config_file` in conf/tyre/); a missing one
    is a TirFileError."""
    try:
        return config_file("tyre.tir_file", tyre_cfg["tir_file"], "tyre")
    except FileNotFoundError as err:
        raise TirFileError(str(err)) from None


def tyre_from_config(tyre_cfg: DictConfig | dict[str, Any]) -> MagicFormula:
    """A :class:`MagicFormula` from a ``tyre`` node: its file, scaling factors and any
    transient coefficients the file lacks."""
    cfg = plain(tyre_cfg)
    path = tir_path(cfg)
    stat = path.stat()
    tyre = _read_tir(str(path), (stat.st_mtime_ns, stat.st_size))
    if cfg.get("scaling"):
        tyre = tyre.scaled(**cfg["scaling"])
    return tyre.with_transient(**cfg["transient"]) if cfg.get("transient") else tyre


@lru_cache(maxsize=16)
def _read_tir(path: str, version: tuple[int, int] | None) -> MagicFormula:
    """The unscaled tyre of a .tir file, parsed once per file version (modification time
    and size) in a process: a sweep builds the same tyre for every job."""
    return MagicFormula.from_tir(path)


def _field_names(cls: type) -> list[str]:
    return [f.name for f in fields(cls)]


def _take(cls: type, values: dict[str, Any], prefix: str, needed_by: str = "") -> Any:
    """``cls(**picked)`` of the keys of ``values`` that are ``cls``'s fields (removed from
    ``values``); a missing one is a :class:`ParameterError`."""
    picked = {k: values.pop(k) for k in _field_names(cls) if k in values}
    for f in fields(cls):
        if f.name not in picked and f.default is MISSING:
            raise ParameterError(f"{prefix}.{f.name}", None, f"required{needed_by}")
    return cls(**picked)


def _refuse_leftovers(values: dict[str, Any], prefix: str, known: set[str], kind: str) -> None:
    for key in sorted(values):
        rule = f"not a parameter of {prefix} kind {kind!r}" if key in known else "unknown key"
        raise ParameterError(f"{prefix}.{key}", values[key], rule)


def _kind(values: dict[str, Any], prefix: str, registry: dict[str, type]) -> type:
    kind = values.pop("kind", None)
    if kind not in registry:
        raise ParameterError(f"{prefix}.kind", kind, "must be one of " + ", ".join(registry))
    return registry[kind]


def differential_from_config(diff_cfg: DictConfig | dict[str, Any]) -> Differential:
    """The registered :class:`Differential` of a flat ``diff`` node (``kind`` plus the fields of
    the model's parameter groups, e.g. ``conf/diff/vcp.yaml``)."""
    values = plain(diff_cfg)
    cls = _kind(values, "diff", DIFFERENTIALS)
    parts = {name: _take(params, values, "diff", f" for diff kind {cls.kind!r}")
             for name, params in cls.parts.items()}
    known = {n for model in DIFFERENTIALS.values() for params in model.parts.values()
             for n in _field_names(params)}
    _refuse_leftovers(values, "diff", known, cls.kind)
    return cls(**parts)


def manoeuvre_files(node: DictConfig | dict[str, Any]) -> dict[str, Path]:
    """The data files a ``manoeuvre`` node names (a lap's circuit), by key: each found as
    :func:`config_file` finds it in conf/track/, a missing one a :class:`ParameterError`."""
    values = plain(node)
    cls = MANOEUVRES.get(values.get("kind"))
    files = {}
    for key in cls.files if cls else ():
        if key in values:
            try:
                files[key] = config_file(f"manoeuvre.{key}", values[key], "track")
            except FileNotFoundError as err:
                raise ParameterError(f"manoeuvre.{key}", values[key],
                                     str(err).partition(": ")[2]) from None
    return files


def manoeuvre_from_config(node: DictConfig | dict[str, Any]) -> Manoeuvre:
    """The registered :class:`Manoeuvre` of a ``manoeuvre`` node (``kind`` plus its fields)."""
    values = plain(node)
    cls = _kind(values, "manoeuvre", MANOEUVRES)
    own = {k: values.pop(k) for k in _field_names(cls) if k in values}
    own.update({key: str(path) for key, path in manoeuvre_files(node).items()})
    for key in cls.files:  # a stored config's hash of the file (pipeline.job.identity)
        values.pop(f"{key}_sha256", None)
    known = {n for model in MANOEUVRES.values() for n in _field_names(model)}
    _refuse_leftovers(values, "manoeuvre", known, cls.kind)
    return _take(cls, own, "manoeuvre", f" for manoeuvre kind {cls.kind!r}")


def params_from_config(cls: type, node: DictConfig | dict[str, Any], prefix: str) -> Any:
    """``cls(**node)``, with an unknown or missing key reported as a :class:`ParameterError`."""
    values = plain(node)
    params = _take(cls, values, prefix)
    _refuse_leftovers(values, prefix, set(), "")
    return params


def resolved_solver(node: DictConfig | Mapping[str, Any], kind: str) -> dict[str, Any]:
    """The solver's settings with its step resolved: ``dt_s`` as given, or, when it is null,
    the manoeuvre kind's step from ``step_s`` (conf/solver: the largest step whose results stay
    inside the accuracy budget, pipeline.accuracy); ``step_s`` itself dropped. Each step of
    the table is checked as ``dt_s`` is, under its own key; the log interval only against the
    step used (a 2.5 ms log of a 2.5 ms manoeuvre is not refused for the corner's 5 ms)."""
    values = plain(node)
    steps = values.pop("step_s", {})
    for name, step in steps.items():
        try:
            SolverParams(dt_s=step, log_interval_s=step)
        except ParameterError as err:
            raise ParameterError(f"solver.step_s.{name}", step, err.rule) from None
    if values.get("dt_s") is None:
        if kind not in steps:
            raise ParameterError("solver.step_s", steps, f"gives no step for manoeuvre kind "
                                 f"{kind!r} (solver.dt_s is null)")
        values["dt_s"] = steps[kind]
    return values


def solver_from_config(node: DictConfig | Mapping[str, Any], kind: str) -> SolverParams:
    """The :class:`SolverParams` of a ``solver`` node for a manoeuvre kind
    (:func:`resolved_solver`)."""
    return params_from_config(SolverParams, resolved_solver(node, kind), "solver")


def build_inputs(cfg: DictConfig | Mapping[str, Any]) -> RunInputs:
    """Validate and build every lsd_core object of a composed configuration (or of its
    physics groups as plain data, :func:`pipeline.job.identity.physics_config`)."""
    return RunInputs(
        vehicle=params_from_config(VehicleParams, cfg["vehicle"], "vehicle"),
        tyre=tyre_from_config(cfg["tyre"]),
        diff=differential_from_config(cfg["diff"]),
        driver=params_from_config(DriverParams, cfg["driver"], "driver"),
        manoeuvre=manoeuvre_from_config(cfg["manoeuvre"]),
        solver=solver_from_config(cfg["solver"], cfg["manoeuvre"]["kind"]),
    )


def compose_config(*overrides: str, return_hydra_config: bool = False) -> DictConfig:
    """Compose ``conf/`` with overrides through Hydra's compose API (outside a Hydra app)."""
    schema.register()
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return compose(config_name="config", overrides=list(overrides),
                       return_hydra_config=return_hydra_config)


def compose_group(group: str, option: str, *overrides: str) -> DictConfig:
    """The ``group`` node of the composition with ``group=option`` and ``overrides`` (of that
    group's keys), composed alone: the option with its defaults list and its schema, none of
    the rest, at a third of a full composition's cost (tests/test_config.py checks that it
    equals the full composition's node)."""
    schema.register()
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return compose(config_name=None, overrides=[
            f"+schema/{group}@{group}={group}", f"+{group}={option}", *overrides])[group]


def compose_inputs(*overrides: str) -> RunInputs:
    """:func:`build_inputs` of :func:`compose_config`."""
    return build_inputs(compose_config(*overrides))
