"""The project's launcher: Hydra's job semantics, composing once per config structure.

Hydra's launchers compose every job's config from scratch (``load_sweep_config``: the defaults
list, every config file, the schemas), 0.1-0.3 s a job here, most of a sweep's time. Jobs that
share a structure (the group choices and the add, delete and package overrides: as in
:func:`pipeline.sweeper.covering_subset`) differ only in value overrides, which Hydra applies
last, one by one, onto the composed config. So this launcher composes once per structure with
Hydra and applies each job's value overrides to a copy with Hydra's own override parser and
applicator (typed by the structured schemas), then sets what Hydra derives from the overrides
(``hydra.overrides.task``, ``hydra.job.override_dirname``, job id and num).

It checks itself before any job runs: for the first job of every structure and a sample of
the others, the config it built must equal Hydra's own composition, else the sweep stops with
one line naming the job and the first key that differs.

Jobs then run through Hydra's ``run_job`` (job directories, ``.hydra/`` files, logging,
callbacks, return values as with the basic launcher) in ``n_jobs`` worker processes that live
for the whole sweep and take the jobs in chunks (``n_jobs`` as joblib's: -1 is every core,
1 runs in this process). Workers are forked, so they inherit the composed configs and the
task function without pickling.
"""

from __future__ import annotations

import copy
import logging
import math
import multiprocessing
import os
import sys
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from hydra._internal.config_loader_impl import ConfigLoaderImpl, get_overrides_dirname
from hydra.core.hydra_config import HydraConfig
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.core.override_parser.types import Override
from hydra.core.utils import (
    JobReturn,
    JobRuntime,
    JobStatus,
    _flush_loggers,
    configure_log,
    env_override,
    filter_overrides,
    setup_globals,
)
from hydra.plugins.launcher import Launcher
from hydra.types import HydraContext, TaskFunction
from omegaconf import DictConfig, OmegaConf, open_dict, read_write
from omegaconf._utils import OmegaConfDumper

from pipeline.sweeper import group_checker, is_structural

log = logging.getLogger(__name__)

#: Jobs whose configs are checked against Hydra's composition beyond the first of each
#: structure (spread evenly over the sweep).
CHECK_SAMPLE = 3
#: Chunks per worker: small enough to balance, large enough to amortise the hand-over.
CHUNKS_PER_WORKER = 4


class SelfCheckError(RuntimeError):
    """The launcher's config differs from Hydra's own composition."""


class _FastDumper(yaml.CDumper):
    """OmegaConf's YAML dumper (its quoting of strings that read as bools and numbers) on
    LibYAML's emitter: the same text as ``OmegaConf.to_yaml``, about 10 times faster."""


_FastDumper.add_representer(str, OmegaConfDumper.str_representer)


def to_yaml(node: Any) -> str:
    """``OmegaConf.to_yaml(node)``, through LibYAML (tests/test_launcher.py: same text)."""
    return yaml.dump(OmegaConf.to_container(node, resolve=False, enum_to_str=True),
                     default_flow_style=False, allow_unicode=True, sort_keys=False,
                     Dumper=_FastDumper)


def first_difference(ours: Any, hydra: Any, path: str = "") -> str | None:
    """The first key (dotted path) at which two plain containers differ, or None."""
    if isinstance(ours, dict) and isinstance(hydra, dict):
        for key in list(dict.fromkeys([*ours, *hydra])):
            where = f"{path}.{key}" if path else str(key)
            if key not in ours or key not in hydra:
                return where
            found = first_difference(ours[key], hydra[key], where)
            if found is not None:
                return found
        return None
    if isinstance(ours, list) and isinstance(hydra, list):
        if len(ours) != len(hydra):
            return path
        for i, (a, b) in enumerate(zip(ours, hydra, strict=True)):
            found = first_difference(a, b, f"{path}[{i}]")
            if found is not None:
                return found
        return None
    return None if (type(ours), ours) == (type(hydra), hydra) else path


def apply_values(cfg: DictConfig, overrides: list[Override]) -> None:
    """Apply parsed value overrides to a composed config as Hydra does (its applicator: the
    struct flag and the structured schemas type and check each value)."""
    ConfigLoaderImpl._apply_overrides_to_config(overrides, cfg)


class StructureCache:
    """Job configs from one composition per structure (see the module docstring).

    A structure's composed config is reused in place: a job's value overrides are applied to
    it after the previous job's are undone (each key overridden in the structure is restored
    to its composed value first), so no job pays for a copy of the whole config.
    """

    def __init__(self, config_loader: Any, master: DictConfig,
                 is_group: Callable[[str], bool]) -> None:
        self.loader, self.master, self.is_group = config_loader, master, is_group
        self.bases: dict[tuple[str, ...], DictConfig] = {}
        self.composed: dict[tuple[str, ...], dict[str, Any]] = {}  # key -> composed value

    def split(self, overrides: Sequence[str]) -> tuple[tuple[str, ...], list[str]]:
        """(structural overrides, value overrides); ``hydra.*`` keys count as structural."""
        structure, values = [], []
        for override in overrides:
            key = override.split("=", 1)[0]
            if is_structural(key, self.is_group) or key.startswith("hydra."):
                structure.append(override)
            else:
                values.append(override)
        return tuple(structure), values

    def config(self, overrides: Sequence[str]) -> DictConfig:
        """The job config of ``overrides`` (the structure's config, changed in place)."""
        structure, values = self.split(overrides)
        if structure not in self.bases:
            self.bases[structure] = self.loader.load_sweep_config(self.master, list(structure))
            self.composed[structure] = {}
        cfg, composed = self.bases[structure], self.composed[structure]
        parsed = OverridesParser.create().parse_overrides(overrides=list(overrides))
        value_overrides = [o for o in parsed if o.input_line in values]
        for override in value_overrides:
            if override.key_or_group not in composed:
                composed[override.key_or_group] = copy.deepcopy(
                    OmegaConf.select(cfg, override.key_or_group, throw_on_missing=False))
        with read_write(cfg), open_dict(cfg):
            for key, value in composed.items():
                OmegaConf.update(cfg, key, value, merge=False)
        apply_values(cfg, value_overrides)
        app = [o for o in parsed if not o.is_hydra_override()]
        hydra_lines = [o.input_line for o in parsed if o.is_hydra_override()]
        with read_write(cfg.hydra), open_dict(cfg.hydra):
            cfg.hydra.overrides.task = [o.input_line for o in app]
            cfg.hydra.overrides.hydra = [*self.master.hydra.overrides.hydra, *hydra_lines]
            dirname = cfg.hydra.job.config.override_dirname
            cfg.hydra.job.override_dirname = get_overrides_dirname(
                overrides=app, kv_sep=dirname.kv_sep, item_sep=dirname.item_sep,
                exclude_keys=dirname.exclude_keys)
        OmegaConf.copy_cache(from_config=self.master, to_config=cfg)
        return cfg

    def check(self, overrides: Sequence[str], job: int) -> None:
        """Compare the job's config with Hydra's own composition of ``overrides``;
        SelfCheckError naming the first key that differs."""
        ours = OmegaConf.to_container(self.config(overrides), resolve=False)
        theirs = OmegaConf.to_container(
            self.loader.load_sweep_config(self.master, list(overrides)), resolve=False)
        for tree in (ours, theirs):  # what the runs set, not the composition
            tree["hydra"]["job"].pop("id", None)
            tree["hydra"]["job"].pop("num", None)
            tree["hydra"]["runtime"].pop("output_dir", None)
        key = first_difference(ours, theirs)
        if key is not None:
            raise SelfCheckError(
                f"launcher self-check: job {job} ({' '.join(overrides)}): the config differs "
                f"from Hydra's own composition at {key}; run with hydra/launcher=basic")


def checked_jobs(job_overrides: Sequence[Sequence[str]], split) -> list[int]:
    """Indices to check: the first job of every structure and an even sample of the rest."""
    first: dict[tuple[str, ...], int] = {}
    for i, overrides in enumerate(job_overrides):
        first.setdefault(split(overrides)[0], i)
    step = max(1, len(job_overrides) // CHECK_SAMPLE)
    return sorted(set(first.values()) | set(range(0, len(job_overrides), step)))


# The sweep a forked worker runs (set in the parent before the pool forks).
_SWEEP: dict[str, Any] = {}


def _run_chunk(indices: list[int]) -> list[tuple[int, JobReturn]]:
    done = []
    for i in indices:
        cfg = _SWEEP["cache"].config(_SWEEP["jobs"][i])
        with read_write(cfg.hydra), open_dict(cfg.hydra):
            cfg.hydra.job.id = cfg.hydra.job.num = _SWEEP["first"] + i
        done.append((i, run_study_job(_SWEEP["context"], _SWEEP["task"], cfg)))
        configure_log(_SWEEP["master"].hydra.hydra_logging, _SWEEP["master"].hydra.verbose)
    return done


def _run_chunk_in_worker(indices: list[int]) -> list[tuple[int, JobReturn]]:
    """:func:`_run_chunk`, with the returns' configs made plain for the trip back (the
    schema dataclasses are built at run time and do not pickle)."""
    done = _run_chunk(indices)
    for _, ret in done:
        ret.cfg, ret.hydra_cfg = (OmegaConf.create(OmegaConf.to_container(c))
                                  for c in (ret.cfg, ret.hydra_cfg))
    return done


def run_study_job(context: HydraContext, task: TaskFunction, config: DictConfig) -> JobReturn:
    """Hydra's ``run_job`` for a sweep job, without its two copies of the whole config.

    As ``hydra.core.utils.run_job``: the job's output directory (``hydra.sweep.dir`` /
    ``hydra.sweep.subdir``) in ``hydra.runtime.output_dir`` and in HydraConfig, job logging,
    the ``.hydra/`` files (unless ``hydra.output_subdir`` is null), the job callbacks, the
    task on the config without its ``hydra`` node, the job's status and return value; the
    working directory is not changed (``hydra.job.chdir`` false, as conf/hydra says). The
    return holds snapshots of the configs (the structure's config is reused by the next job).
    """
    hydra_config = HydraConfig.instance()
    previous = hydra_config.cfg
    output_dir = os.path.abspath(os.path.join(str(config.hydra.sweep.dir),
                                              str(config.hydra.sweep.subdir)))
    with read_write(config.hydra), open_dict(config.hydra):
        config.hydra.runtime.output_dir = output_dir
    hydra_config.set_config(config)
    try:
        task_cfg = OmegaConf.masked_copy(config, [k for k in config if k != "hydra"])
        ret = JobReturn(overrides=list(config.hydra.overrides.task), cfg=task_cfg,
                        hydra_cfg=hydra_config.cfg, working_dir=os.getcwd())
        Path(output_dir).mkdir(parents=True, exist_ok=True)
        configure_log(config.hydra.job_logging, config.hydra.verbose)
        if config.hydra.output_subdir is not None:
            hydra_output = Path(output_dir) / str(config.hydra.output_subdir)
            hydra_output.mkdir(parents=True, exist_ok=True)
            for name, node in (("config.yaml", task_cfg), ("hydra.yaml", hydra_config.cfg),
                               ("overrides.yaml", config.hydra.overrides.task)):
                (hydra_output / name).write_text(to_yaml(node), encoding="utf-8")
        with env_override(config.hydra.job.env_set):
            context.callbacks.on_job_start(config=config, task_function=task)
            try:
                ret.return_value = task(task_cfg)
                ret.status = JobStatus.COMPLETED
            except Exception as err:  # a failed job is a return, as in Hydra's run_job
                ret.return_value = err
                ret.status = JobStatus.FAILED
        ret.task_name = JobRuntime.instance().get("name")
        _flush_loggers()
        context.callbacks.on_job_end(config=config, job_return=ret)
        return ret
    finally:
        hydra_config.cfg = previous


def workers(n_jobs: int, n_tasks: int) -> int:
    """Worker count of joblib's ``n_jobs`` (-1: every core, -2: all but one, ...)."""
    cores = os.cpu_count() or 1
    count = n_jobs if n_jobs > 0 else max(1, cores + 1 + n_jobs)
    return max(1, min(count, n_tasks))


class StudyLauncherBase(Launcher):
    """The launcher (its Hydra plugin class is in ``pipeline/plugins``)."""

    #: it builds every job's config before the first job runs, so the covering sweeper's
    #: own pre-launch validation is redundant
    validates_jobs = True

    def __init__(self, n_jobs: int = -1) -> None:
        super().__init__()
        if n_jobs == 0:
            raise ValueError("hydra.launcher.n_jobs=0: must be a worker count (>= 1) or "
                             "-1 (every core), -2 (all but one), ...")
        self.n_jobs = n_jobs
        self.config: DictConfig | None = None
        self.task_function: TaskFunction | None = None
        self.hydra_context: HydraContext | None = None

    def setup(self, *, hydra_context: HydraContext, task_function: TaskFunction,
              config: DictConfig) -> None:
        self.config, self.hydra_context, self.task_function = (config, hydra_context,
                                                               task_function)

    def _checked_cache(self, job_overrides: Sequence[Sequence[str]],
                       initial_job_idx: int) -> StructureCache:
        """Logging and the sweep folder set up, every job's values applied (a bad one stops
        the sweep here) and the self-check passed; else one line and exit status 1."""
        assert self.config is not None and self.hydra_context is not None
        master = self.config
        configure_log(master.hydra.hydra_logging, master.hydra.verbose)
        Path(str(master.hydra.sweep.dir)).mkdir(parents=True, exist_ok=True)
        loader = self.hydra_context.config_loader
        cache = StructureCache(loader, master, group_checker(loader))
        for overrides in job_overrides:
            cache.config(overrides)
        try:
            for i in checked_jobs(job_overrides, cache.split):
                cache.check(job_overrides[i], initial_job_idx + i)
        except SelfCheckError as err:
            print(f"error: {err}", file=sys.stderr)
            raise SystemExit(1) from None
        return cache

    def launch(self, job_overrides: Sequence[Sequence[str]],
               initial_job_idx: int) -> Sequence[JobReturn]:
        setup_globals()
        assert self.config is not None and self.hydra_context is not None
        assert self.task_function is not None
        master = self.config
        cache = self._checked_cache(job_overrides, initial_job_idx)
        n_workers = workers(self.n_jobs, len(job_overrides))
        log.info(f"Launching {len(job_overrides)} jobs locally, {n_workers} worker"
                 f"{'s' if n_workers > 1 else ''}, {len(cache.bases)} composition"
                 f"{'s' if len(cache.bases) > 1 else ''}")
        for offset, overrides in enumerate(job_overrides):
            log.info(f"\t#{initial_job_idx + offset} : {' '.join(filter_overrides(overrides))}")
        _SWEEP.update(context=self.hydra_context, task=self.task_function, cache=cache,
                      jobs=job_overrides, first=initial_job_idx, master=master)
        n_jobs = len(job_overrides)
        try:
            if n_workers == 1:
                return [ret for _, ret in _run_chunk(list(range(n_jobs)))]
            size = max(1, math.ceil(n_jobs / (n_workers * CHUNKS_PER_WORKER)))
            chunks = [list(range(start, min(start + size, n_jobs)))
                      for start in range(0, n_jobs, size)]
            results: dict[int, JobReturn] = {}
            with ProcessPoolExecutor(n_workers,
                                     mp_context=multiprocessing.get_context("fork")) as pool:
                for done in pool.map(_run_chunk_in_worker, chunks):
                    results.update(done)
            return [results[i] for i in range(n_jobs)]
        finally:
            _SWEEP.clear()


@dataclass(frozen=True)
class ChunkTask:
    """What a submitit array task runs: its chunk of the sweep's jobs (pickled to the node;
    an importable class, as the plugin classes are not importable there)."""

    context: HydraContext
    task: TaskFunction
    master: DictConfig
    jobs: list[list[str]]
    first: int

    def __call__(self, indices: list[int], singleton_state: dict) -> list[JobReturn]:
        from hydra.core.singleton import Singleton

        Singleton.set_state(singleton_state)
        setup_globals()
        loader = self.context.config_loader
        _SWEEP.update(context=self.context, task=self.task, jobs=self.jobs, first=self.first,
                      cache=StructureCache(loader, self.master, group_checker(loader)),
                      master=self.master)
        return [ret for _, ret in _run_chunk_in_worker(indices)]


class ChunkedSubmititLauncherBase(StudyLauncherBase):
    """The launcher on a cluster through submitit: ``jobs_per_task`` jobs per array task, so
    a 10,000-run sweep is 10,000 / ``jobs_per_task`` scheduler jobs, not 10,000.

    The configs are built and self-checked here, as by :class:`StudyLauncherBase`; each
    array task (a fresh process on a node) composes once per structure again and runs its
    chunk of jobs one after another through :func:`run_study_job`. ``executor`` is
    ``slurm`` or ``local`` (submitit's local executor: the same code path on this machine).
    """

    def __init__(self, executor: str = "slurm", jobs_per_task: int = 50,
                 submitit_folder: str = ".submitit/%j", timeout_min: int = 60,
                 cpus_per_task: int = 1, mem_gb: int = 2, partition: str | None = None,
                 array_parallelism: int = 256) -> None:
        super().__init__(n_jobs=1)
        if executor not in ("slurm", "local"):
            raise ValueError(f"hydra.launcher.executor={executor}: must be slurm or local")
        if jobs_per_task < 1:
            raise ValueError(f"hydra.launcher.jobs_per_task={jobs_per_task}: must be >= 1")
        self.executor, self.jobs_per_task, self.folder = executor, jobs_per_task, submitit_folder
        self.parameters: dict[str, Any] = {"timeout_min": timeout_min,
                                           "cpus_per_task": cpus_per_task, "mem_gb": mem_gb,
                                           "slurm_array_parallelism": array_parallelism}
        if partition is not None:
            self.parameters["slurm_partition"] = partition

    def launch(self, job_overrides: Sequence[Sequence[str]],
               initial_job_idx: int) -> Sequence[JobReturn]:
        import submitit
        from hydra.core.singleton import Singleton

        setup_globals()
        assert self.config is not None and self.hydra_context is not None
        master = self.config
        self._checked_cache(job_overrides, initial_job_idx)
        task = ChunkTask(self.hydra_context, self.task_function, master,
                         [list(o) for o in job_overrides], initial_job_idx)
        n_jobs = len(job_overrides)
        chunks = [list(range(start, min(start + self.jobs_per_task, n_jobs)))
                  for start in range(0, n_jobs, self.jobs_per_task)]
        executor = submitit.AutoExecutor(folder=self.folder, cluster=self.executor)
        executor.update_parameters(**self.parameters)
        log.info(f"Launching {n_jobs} jobs as {len(chunks)} {self.executor} array tasks of "
                 f"up to {self.jobs_per_task}")
        submitted = executor.map_array(task, chunks, [Singleton.get_state()] * len(chunks))
        return [ret for done in submitted for ret in done.results()[0]]
