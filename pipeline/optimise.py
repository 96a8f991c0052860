"""Differential setup optimisation: ``python -m pipeline.optimise -m +experiment=optimise_plate``.

A trial is one Hydra job: it evaluates one setup (the composed config, with the sampled values
of ``hydra.sweeper.params``) on the manoeuvres of ``optimise.manoeuvres``, each stored as an
ordinary run (:func:`pipeline.job.run.stored_run`: the run id ``run.py`` gives the same physics,
cache hits reused), and returns the objectives of ``optimise.objectives`` (a summary number of
one of those runs each). The sweeper (:class:`OptunaStudySweeperBase`, plugin
``hydra/sweeper=optuna_study``) asks Optuna for ``hydra.sweeper.n_jobs`` trials at a time,
launches them through the configured launcher and tells Optuna the objectives (a failed run
fails its trial). The study lives in SQLite under the sweep folder (``optuna.db``), so an
interrupted optimisation continues from its finished trials. Before the trials, the setups of
``optimise.references`` (the paper's plate, VC and VCP) are evaluated the same way into
``references.parquet``; at the end the sweep folder gets ``trials.parquet`` (one row per
trial) and ``optimization_results.yaml`` (the Pareto front). The app's primary config is
``conf/optimise.yaml``.

Optuna (ask-and-tell, current releases) is used directly: Hydra's own Optuna sweeper pins
optuna < 3, which cannot keep a study in SQLite beside SQLAlchemy 2.
"""

from __future__ import annotations

import logging
import math
import sys
import warnings
from collections.abc import Sequence
from functools import lru_cache
from pathlib import Path
from typing import Any, NamedTuple

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.core.override_parser.types import ChoiceSweep, IntervalSweep, RangeSweep
from hydra.core.plugins import Plugins
from hydra.plugins.sweeper import Sweeper
from hydra.types import HydraContext, TaskFunction
from hydra.utils import to_absolute_path
from omegaconf import DictConfig, ListConfig, OmegaConf

from lsd_core.simulate import SUMMARY_NUMBERS, summary_numbers
from pipeline import schema
from pipeline.build import CONF_DIR, manoeuvre_from_config, plain
from pipeline.job import storage
from pipeline.job.identity import physics_config
from pipeline.job.row import Status
from pipeline.job.run import INPUT_ERRORS, stored_run
from pipeline.launch import cli, hydra_private, plugins
from pipeline.launch.launcher import LostJob, task_plain
from pipeline.launch.sweeper import parse_override

log = logging.getLogger("lsd_study")

DIRECTIONS = ("minimize", "maximize")
#: NSGA-II's crossovers (Optuna's classes): simulated binary crossover, the operator of Deb et
#: al. (2002), makes new values between and around the parents'; uniform crossover (Optuna's
#: default) only swaps them, so more children repeat a parent's setup (optimise_plate, 200
#: trials: 16 repeats against 8; a repeat's runs are cache hits).
CROSSOVERS = {"sbx": "SBXCrossover", "uniform": "UniformCrossover"}


class OptimiseError(ValueError):
    """A search space, objective or sampler that cannot be run; the message names the key."""


@lru_cache(maxsize=32)
def _manoeuvre(entry: tuple[str, ...]) -> dict[str, Any]:
    """The ``manoeuvre`` node of ``entry`` (its overrides) as the Hydra app composes it, plain
    (once per process: it does not depend on the setup)."""
    from hydra import compose

    return plain(compose(config_name="config", overrides=list(entry)).manoeuvre)


def _produced(entry: tuple[str, ...]) -> tuple[str, ...]:
    """The summary numbers a finished run of the manoeuvre of ``entry`` sets."""
    try:
        return summary_numbers(manoeuvre_from_config(_manoeuvre(entry)))
    except INPUT_ERRORS as err:
        raise OptimiseError(f"optimise.manoeuvres: {list(entry)}: "
                            f"{str(err).splitlines()[0]}") from None


def evaluate(cfg: DictConfig) -> dict[str, Any]:
    """One trial: each manoeuvre of ``cfg.optimise.manoeuvres`` with this setup, then the
    objectives (NaN where a run failed) and the run ids."""
    store = Path(to_absolute_path(cfg.store_dir))
    rows, run_ids = {}, {}
    try:
        physics = physics_config(cfg, task_plain(cfg))
        for name, entry in cfg.optimise.manoeuvres.items():
            rid, row, _ = stored_run({**physics, "manoeuvre": _manoeuvre(tuple(entry))},
                                     store, cfg.force)
            rows[str(name)], run_ids[str(name)] = row, rid
    except INPUT_ERRORS as err:  # a setup the sampler drew that the model refuses: failed
        message = str(err).splitlines()[0]
        return {"objectives": dict.fromkeys(map(str, cfg.optimise.objectives), math.nan),
                "run_ids": run_ids, "errors": {"setup": message}}
    objectives = {}
    for metric, spec in cfg.optimise.objectives.items():
        row = rows[spec.manoeuvre]
        objectives[str(metric)] = float(row[metric]) if row["status"] == Status.OK else math.nan
    errors = {n: r["error"] for n, r in rows.items() if r["status"] != Status.OK}
    return {"objectives": objectives, "run_ids": run_ids, "errors": errors}


def distribution(key: str, text: str) -> Any:
    """The Optuna distribution of one search-space entry in Hydra's sweep grammar:
    ``interval(a, b)`` (float; ``int(interval(a, b))`` integer), ``range(a, b[, step])`` or
    ``choice(...)``; an empty or inverted range is an OptimiseError naming the key."""
    import optuna

    sweep = parse_override(f"{key}={text}").value()
    where = f"hydra.sweeper.params.{key}={text}"
    if isinstance(sweep, IntervalSweep):
        if not sweep.start < sweep.end:
            raise OptimiseError(f"{where}: empty or inverted interval (needs start < end)")
        if isinstance(sweep.start, int) and isinstance(sweep.end, int):  # int(interval(..))
            return optuna.distributions.IntDistribution(sweep.start, sweep.end)
        return optuna.distributions.FloatDistribution(float(sweep.start), float(sweep.end))
    if isinstance(sweep, RangeSweep):
        values = list(sweep)
        if not values:
            raise OptimiseError(f"{where}: empty range")
        return optuna.distributions.CategoricalDistribution(values)
    if isinstance(sweep, ChoiceSweep):
        if not sweep.list:
            raise OptimiseError(f"{where}: empty choice")
        return optuna.distributions.CategoricalDistribution(list(sweep.list))
    raise OptimiseError(f"{where}: must be interval(a, b), int(interval(a, b)), range(...) or "
                        "choice(...)")


def checked_space(config: DictConfig, params: dict[str, str]) -> dict[str, Any]:
    """The search space, each key a value of the composed config; OptimiseError otherwise."""
    if not params:
        raise OptimiseError("hydra.sweeper.params: empty; give the keys to search, e.g. "
                            "diff.preload_n: interval(0, 5000)")
    for key in params:
        if OmegaConf.select(config, key, default=None) is None:
            raise OptimiseError(f"hydra.sweeper.params.{key}: unknown parameter (not a key of "
                                "the composed config)")
    return {key: distribution(key, str(text)) for key, text in params.items()}


def checked_objectives(config: DictConfig) -> dict[str, str]:
    """{metric: direction} of ``optimise.objectives``; OptimiseError for an unknown metric,
    manoeuvre or direction."""
    spec = config.get("optimise")
    if spec is None or not spec.get("objectives") or not spec.get("manoeuvres"):
        raise OptimiseError("optimise: needs manoeuvres and objectives (e.g. +experiment="
                            "optimise_plate)")
    directions = {}
    for metric, objective in spec.objectives.items():
        where = f"optimise.objectives.{metric}"
        if metric not in SUMMARY_NUMBERS:
            raise OptimiseError(f"{where}: unknown objective; known are "
                                + ", ".join(SUMMARY_NUMBERS))
        if objective.manoeuvre not in spec.manoeuvres:
            raise OptimiseError(f"{where}.manoeuvre={objective.manoeuvre}: not one of "
                                f"optimise.manoeuvres ({', '.join(spec.manoeuvres)})")
        produced = _produced(tuple(spec.manoeuvres[objective.manoeuvre]))
        if metric not in produced:
            raise OptimiseError(f"{where}.manoeuvre={objective.manoeuvre}: that manoeuvre "
                                f"does not produce {metric}; it gives " + ", ".join(produced))
        if objective.direction not in DIRECTIONS:
            raise OptimiseError(f"{where}.direction={objective.direction}: must be minimize "
                                "or maximize")
        directions[str(metric)] = str(objective.direction)
    return directions


def sampler(spec: DictConfig, resumed_after: int = 0) -> Any:
    """The sampler of ``hydra.sweeper.sampler``: NSGA-II (the default for several objectives:
    Deb et al., IEEE Trans. Evol. Comput. 6, 2002) or TPE, with a fixed seed. A study resumed
    after ``resumed_after`` trials seeds it with seed + resumed_after: still the same trials
    for the same history, but not the first run's random draws again."""
    import optuna

    name, seed = spec.get("name", "nsga2"), spec.get("seed", 0) + resumed_after
    if name == "nsga2":
        crossover = spec.get("crossover", "sbx")
        if crossover not in CROSSOVERS:
            raise OptimiseError(f"hydra.sweeper.sampler.crossover={crossover}: must be one of "
                                + ", ".join(CROSSOVERS))
        with warnings.catch_warnings():  # SBX is chosen knowingly: no warning on every run
            warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
            operator = getattr(optuna.samplers.nsgaii, CROSSOVERS[crossover])()
        return optuna.samplers.NSGAIISampler(
            seed=seed, population_size=spec.get("population_size", 20), crossover=operator)
    if name == "tpe":
        return optuna.samplers.TPESampler(seed=seed)
    raise OptimiseError(f"hydra.sweeper.sampler.name={name}: must be nsga2 or tpe")


class OptunaStudySweeperBase(Sweeper):
    """The ask-and-tell sweeper (its Hydra plugin class is in ``pipeline/launch/plugins``)."""

    def __init__(self, n_trials: int, n_jobs: int, study_name: str, storage: str | None,
                 sampler: DictConfig, params: DictConfig | None = None) -> None:
        if n_trials < 1 or n_jobs < 1:
            raise OptimiseError(f"hydra.sweeper.n_trials={n_trials}, n_jobs={n_jobs}: must "
                                "be >= 1")
        self.n_trials, self.n_jobs, self.study_name = n_trials, n_jobs, study_name
        self.storage, self.sampler_spec = storage, sampler
        # a null entry drops a parameter of the preset a preset builds on
        self.params = {str(k): str(v) for k, v in (params or {}).items() if v is not None}
        self.config: DictConfig | None = None
        self.launcher: Any = None

    def setup(self, *, hydra_context: HydraContext, task_function: TaskFunction,
              config: DictConfig) -> None:
        self.config = config
        self.launcher = Plugins.instance().instantiate_launcher(
            hydra_context=hydra_context, task_function=task_function, config=config)

    def sweep(self, arguments: list[str]) -> Any:
        import optuna

        assert self.config is not None
        cli.refuse_bad_slurm_launch(self.config)
        # a sweep on the command line (diff.preload_n='interval(0, 5000)') joins the space
        swept = {o.key_or_group: o.input_line.split("=", 1)[1]
                 for o in map(parse_override, arguments) if o.is_sweep_override()}
        arguments = [a for a in arguments if not parse_override(a).is_sweep_override()]
        try:
            space = checked_space(self.config, {**self.params, **swept})
            directions = checked_objectives(self.config)
            chosen = sampler(self.sampler_spec)
            references = reference_configs(self.config, arguments)
        except OptimiseError as err:
            print(f"error: {err}", file=sys.stderr)
            raise SystemExit(2) from None
        sweep_dir = Path(to_absolute_path(self.config.hydra.sweep.dir))
        sweep_dir.mkdir(parents=True, exist_ok=True)
        optuna.logging.set_verbosity(optuna.logging.WARNING)
        study = optuna.create_study(
            study_name=self.study_name, sampler=chosen, load_if_exists=True,
            storage=self.storage or f"sqlite:///{sweep_dir / storage.STUDY_DB}",
            directions=list(directions.values()))
        _fail_interrupted(study)
        if study.trials:
            study.sampler = sampler(self.sampler_spec, resumed_after=len(study.trials))
        else:  # the configured setup (conf/diff: the paper's) is trial 0
            study.enqueue_trial({key: OmegaConf.select(self.config, key) for key in space},
                                skip_if_exists=True)
        metrics = list(directions)
        write_references(references, list(space), metrics, sweep_dir)
        while (done := _finished(study)) < self.n_trials:
            trials = [study.ask(space) for _ in range(min(self.n_jobs, self.n_trials - done))]
            batch = [[*arguments, *(f"{key}={_text(value)}" for key, value in t.params.items())]
                     for t in trials]
            for trial, ret in zip(trials, self.launcher.launch(batch, trials[0].number),
                                  strict=True):
                result = ret.return_value
                if isinstance(result, LostJob):  # its array task was cancelled: failed
                    result = {"objectives": dict.fromkeys(metrics, math.nan), "run_ids": {},
                              "errors": {"trial": str(result)}}
                values = [result["objectives"][m] for m in metrics]
                trial.set_user_attr("run_ids", result["run_ids"])
                trial.set_user_attr("errors", result["errors"])
                if any(math.isnan(v) for v in values):
                    study.tell(trial, state=optuna.trial.TrialState.FAIL)
                else:
                    study.tell(trial, values)
        write_trials(study, metrics, sweep_dir, Path(to_absolute_path(self.config.store_dir)))
        lines = closing_lines(study, directions, sweep_dir)
        storage.write_bytes(sweep_dir / storage.OPTIMISE_LOG, "\n".join([*lines, ""]).encode())
        for line in lines:
            print(line, flush=True)
        return study


def _text(value: Any) -> str:
    return repr(value) if isinstance(value, float) else str(value)


#: The error of a trial a killed optimisation left running (the study's user attribute
#: ``interrupted`` lists them).
INTERRUPTED = "interrupted: the optimisation stopped before this trial finished; asked again"


def _finished(study: Any) -> int:
    """Trials that count towards ``n_trials``: complete, or failed by their runs (not those
    a killed optimisation interrupted)."""
    import optuna

    states = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.FAIL)
    interrupted = set(study.user_attrs.get("interrupted", []))
    return sum(1 for t in study.get_trials(deepcopy=False, states=states)
               if t.number not in interrupted)


def _fail_interrupted(study: Any) -> None:
    """Trials left running by a killed optimisation are failed, listed as interrupted, and
    their setups asked again (their runs, if stored, are cache hits); one killed while it was
    being asked has no setup yet."""
    import optuna

    running = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,))
    if not running:
        return
    study.set_user_attr("interrupted", [*study.user_attrs.get("interrupted", []),
                                        *(t.number for t in running)])
    for trial in running:
        study.tell(trial.number, state=optuna.trial.TrialState.FAIL)
        if trial.params:
            study.enqueue_trial(trial.params)


def _record(params: dict[str, Any], objectives: dict[str, float], run_ids: dict[str, str],
            errors: dict[str, str]) -> dict[str, Any]:
    """The columns a trial and a reference setup share: ``param.<key>`` (NaN where the setup
    has no such key), the objectives, ``run_id.<manoeuvre>`` and the errors."""
    return {**{f"param.{k}": math.nan if v is None else float(v) for k, v in params.items()},
            **objectives, **{f"run_id.{k}": v for k, v in run_ids.items()},
            "error": "; ".join(f"{k}: {v}" for k, v in errors.items())}


class Reference(NamedTuple):
    """A setup of ``optimise.references``: its label in the report, its overrides onto the
    study's composed config and that config."""

    label: str
    overrides: list[str]
    cfg: DictConfig


def reference_configs(config: DictConfig, arguments: Sequence[str]) -> dict[str, Reference]:
    """The setups of ``optimise.references`` (by default the paper's plate, VC and VCP), each
    ``{label: ..., overrides: [...]}``; OptimiseError naming the entry for one that is not of
    that form or does not compose."""
    from hydra import compose

    setups = {}
    for name, entry in (config.optimise.get("references") or {}).items():
        key = f"optimise.references.{name}"
        if not (isinstance(entry, DictConfig) and set(entry) == {"label", "overrides"}
                and isinstance(entry.overrides, ListConfig)):
            raise OptimiseError(f"{key}={OmegaConf.to_container(entry)}: must be "
                                "{label: <text>, overrides: [<override>, ...]}")
        overrides = [str(o) for o in entry.overrides]
        try:
            cfg = compose(config_name="config", overrides=[*arguments, *overrides])
        except INPUT_ERRORS as err:
            raise OptimiseError(f"{key}.overrides={overrides}: "
                                f"{str(err).splitlines()[0]}") from None
        setups[str(name)] = Reference(str(entry.label), overrides, cfg)
    return setups


def write_references(setups: dict[str, Reference], keys: Sequence[str],
                     metrics: Sequence[str], sweep_dir: Path) -> None:
    """``references.parquet``: each reference setup evaluated as a trial is, one row each
    (stored runs: cache hits when the study resumes)."""
    rows = []
    for name, (label, overrides, cfg) in setups.items():
        result = evaluate(cfg)
        rows.append({"reference": name, "label": label, "overrides": " ".join(overrides),
                     **_record({k: OmegaConf.select(cfg, k, default=None) for k in keys},
                               {m: result["objectives"][m] for m in metrics},
                               result["run_ids"], result["errors"])})
    if rows:
        storage.write_table(storage.table_from_rows(rows), sweep_dir / storage.REFERENCES)


def write_trials(study: Any, metrics: Sequence[str], sweep_dir: Path, store_dir: Path) -> None:
    """``trials.parquet`` (one row per trial: number, state, parameters, objectives, run ids)
    and ``optimization_results.yaml`` (the directions, the Pareto front and the store the
    trials' runs are in)."""
    rows, interrupted = [], set(study.user_attrs.get("interrupted", []))
    for trial in study.get_trials(deepcopy=False):
        values = trial.values or [math.nan] * len(metrics)
        errors = ({"trial": INTERRUPTED} if trial.number in interrupted
                  else trial.user_attrs.get("errors", {}))
        rows.append({"trial": trial.number, "state": trial.state.name,
                     **_record(trial.params, dict(zip(metrics, values, strict=True)),
                               trial.user_attrs.get("run_ids", {}), errors)})
    storage.write_table(storage.table_from_rows(rows), sweep_dir / storage.TRIALS)
    front = [{"trial": t.number, "params": dict(t.params),
              "values": dict(zip(metrics, t.values, strict=True))} for t in study.best_trials]
    text = OmegaConf.to_yaml({"name": study.study_name,
                              "directions": [d.name.lower() for d in study.directions],
                              "objectives": list(metrics), "pareto_front": front,
                              "store_dir": str(store_dir)})
    storage.write_bytes(sweep_dir / storage.RESULTS, text.encode())


def closing_lines(study: Any, directions: dict[str, str], sweep_dir: Path) -> list[str]:
    """What a finished (or resumed and already finished) optimisation says: its trials, the
    Pareto front's size, the best setup per objective and where its files are."""
    import optuna

    done = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
    failed = _finished(study) - len(done)
    lines = [f"optimisation {study.study_name}: {len(done)} trials complete, {failed} failed; "
             f"Pareto front of {len(study.best_trials)} setups; {sweep_dir} "
             f"({storage.TRIALS}, {storage.RESULTS})"]
    for k, (metric, direction) in enumerate(directions.items()):
        if not done:
            break
        pick = min if direction == "minimize" else max
        best = pick(done, key=lambda t, k=k: t.values[k])
        setup = ", ".join(f"{key}={value:.6g}" if isinstance(value, float) else
                          f"{key}={value}" for key, value in best.params.items())
        lines.append(f"  best {metric} ({direction}): {best.values[k]:.6g}, trial "
                     f"{best.number}: {setup}")
    return lines


@hydra.main(config_path=str(CONF_DIR), config_name="optimise", version_base="1.3")
def main(cfg: DictConfig) -> dict[str, Any]:
    result = evaluate(cfg)
    # the trial's line in its job log (and on the console)
    objectives = ", ".join(f"{k}={v:.6g}" for k, v in result["objectives"].items())
    log.info(f"trial {HydraConfig.get().job.num}: {objectives}"
             + "".join(f"; {k}: {e}" for k, e in result["errors"].items() if e))
    return result


def command_line() -> None:
    """``python -m pipeline.optimise``: the schemas, the help and the plugins registered, a
    command that cannot run refused, then the Hydra app."""
    schema.register()
    cli.register()  # the help template's listing of conf/
    plugins.use()  # the project's sweeper and launcher for Hydra's plugin scan
    hydra_private.read_mode_from_command_line()  # the config composed once, not twice
    cli.refuse_unrunnable(sys.argv[1:])
    main()


if __name__ == "__main__":
    # through the module's importable name: a Slurm array task unpickles the task function
    # by it (this file run as __main__ has no name a node can import)
    from pipeline import optimise as importable

    importable.command_line()
