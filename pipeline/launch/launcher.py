"""The project's launcher: Hydra's job semantics, composing once per config structure.

Hydra's launchers compose every job's config from scratch (``load_sweep_config``: the defaults
list, every config file, the schemas), 0.1-0.3 s a job here, most of a sweep's time. Jobs that
share a structure (the group choices and the add, delete and package overrides: as in
:func:`pipeline.launch.sweeper.covering_subset`) differ only in value overrides, which Hydra applies
last, one by one, onto the composed config. So this launcher composes once per structure with
Hydra and applies each job's value overrides to that config in place (the previous job's
undone first) with Hydra's own override parser and applicator (typed by the structured
schemas), then sets what Hydra derives from the overrides (``hydra.overrides.task``,
``hydra.job.override_dirname``, job id and num, the output folder).

It checks itself before any job runs: for an even sample of the jobs from the first (each
way a job's config is built: a structure's fresh composition and one restored from the jobs
before), the config it built must equal Hydra's own composition, else the sweep stops with one
line naming the job and the first key that differs.

Jobs then run through :func:`run_study_job`, Hydra's ``run_job`` semantics (job directories,
``.hydra/`` files, logging, callbacks, return values as with the basic launcher) without its
whole-config copies, in ``n_jobs`` worker processes that live for the launch and take the
jobs in chunks (``n_jobs`` as joblib's: -1 is every core,
1 runs in this process). Workers are forked, so they inherit the composed configs and the
task function without pickling.
"""

from __future__ import annotations

import contextlib
import copy
import io
import json
import logging
import math
import multiprocessing
import os
import sys
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from enum import Enum
from functools import lru_cache
from pathlib import Path
from typing import Any

import yaml
from hydra.core.hydra_config import HydraConfig
from hydra.core.override_parser.types import Override
from hydra.core.utils import (
    JobReturn,
    JobRuntime,
    JobStatus,
    configure_log,
    env_override,
    filter_overrides,
    setup_globals,
)
from hydra.plugins.launcher import Launcher
from hydra.types import HydraContext, TaskFunction
from omegaconf import DictConfig, ListConfig, OmegaConf, open_dict, read_write

from pipeline.launch import slurm
from pipeline.launch.hydra_private import (
    apply_value_overrides,
    flush_loggers,
    overrides_dirname,
    raw_value,
    reopen_stream,
    replace_list,
    str_representer,
)
from pipeline.launch.sweeper import covering_subset, group_checker, is_structural, parse_override

log = logging.getLogger(__name__)

#: Jobs whose configs are checked against Hydra's composition (spread evenly over the sweep,
#: from the first).
CHECK_SAMPLE = 3
#: Cached texts of scalar items (YamlBlocks) kept at most, beyond those of the composed data.
SCALAR_TEXTS = 4096
#: Chunks per worker: small enough to balance, large enough to amortise the hand-over.
CHUNKS_PER_WORKER = 4


class SelfCheckError(RuntimeError):
    """The launcher's config differs from Hydra's own composition."""


class _FastDumper(yaml.CDumper):
    """OmegaConf's YAML dumper (its quoting of strings that read as bools and numbers) on
    LibYAML's emitter: the same text as ``OmegaConf.to_yaml``, about 10 times faster."""


_FastDumper.add_representer(str, str_representer)


def dump_yaml(plain: Any) -> str:
    """OmegaConf's YAML text of a config's plain data (``to_container(resolve=False,
    enum_to_str=True)``), through LibYAML (tests/test_launcher.py: same text)."""
    return yaml.dump(plain, default_flow_style=False, allow_unicode=True, sort_keys=False,
                     Dumper=_FastDumper)


def dump_documents(docs: Sequence[dict[str, Any]]) -> list[str]:
    """:func:`dump_yaml` of each of several mappings, through one dumper: they are written as
    one multi-document stream and cut at the document boundaries (each ``---`` line)."""
    if not docs:
        return []
    stream = io.StringIO()
    dumper = _FastDumper(stream, default_flow_style=False, allow_unicode=True,
                         sort_keys=False)
    ends = []
    try:
        dumper.open()
        for doc in docs:
            dumper.represent(doc)
            ends.append(stream.tell())
        dumper.close()
    finally:
        dumper.dispose()
    text = stream.getvalue()
    pieces = [text[start:end] for start, end in zip([0, *ends], ends, strict=False)]
    for k in range(1, len(pieces)):
        if not pieces[k].startswith("---\n"):
            raise SelfCheckError(f"YAML document {k} does not start with ---: {pieces[k]!r}")
        pieces[k] = pieces[k][4:]
    return pieces


class YamlBlocks:
    """:func:`dump_yaml` of a structure's job configs, reusing the text of what a job left
    unchanged.

    A mapping's block-style YAML is its items' blocks one after another, each independent of
    its siblings. :func:`patched` shares every subtree a job does not change, so the text of
    an item whose value is still a composed dict or list is dumped once and reused; an item
    the job changed is dumped anew (a changed dict item by item in the same way), all of a
    job's new pieces through one dumper (:func:`dump_documents`).
    """

    def __init__(self, *bases: dict[str, Any]) -> None:
        self.bases = bases  # kept alive: the ids below are theirs
        self.shared: set[int] = set()
        stack: list[Any] = list(bases)
        while stack:
            node = stack.pop()
            if isinstance(node, dict | list):
                self.shared.add(id(node))
                stack.extend(node.values() if isinstance(node, dict) else node)
        self.text: dict[tuple[tuple[str, ...], Any], str] = {}

    def dump(self, *docs: dict[str, Any]) -> list[str]:
        """The YAML text of each of ``docs`` (a job's plain task or ``{hydra: ...}`` data)."""
        pieces: list[tuple[dict[str, Any], tuple[str, ...], Any]] = []
        plans = [self._plan(doc, (), pieces) for doc in docs]
        wrapped = []
        for items, path, _ in pieces:
            for key in reversed(path):
                items = {key: items}
            wrapped.append(items)
        texts = [text.split("\n", len(path))[-1] if path else text
                 for text, (_, path, _) in zip(dump_documents(wrapped), pieces, strict=True)]
        for text, (_, _, cache_key) in zip(texts, pieces, strict=True):
            if cache_key is not None:
                self.text[cache_key] = text
        return ["".join(part if isinstance(part, str) else texts[part] for part in plan)
                for plan in plans]

    def _plan(self, items: dict[str, Any], path: tuple[str, ...],
              pieces: list[tuple[dict[str, Any], tuple[str, ...], Any]]) -> list[str | int]:
        """The parts of the text of ``items`` under ``path``: cached text, or the index of a
        piece (items, path, cache key) to dump."""
        def piece(part: dict[str, Any], cache_key: Any = None) -> int:
            pieces.append((part, path, cache_key))
            return len(pieces) - 1

        def scalars(part: dict[str, Any]) -> str | int:
            """Text of scalar items, cached by their values (most repeat job after job)."""
            cache_key = (path, tuple((k, type(v).__name__, repr(v)) for k, v in part.items()))
            if len(self.text) > SCALAR_TEXTS:  # the ids and paths of a long sweep's jobs
                self.text = {k: v for k, v in self.text.items() if isinstance(k[1], int)}
            return self.text.get(cache_key) or piece(part, cache_key)

        if not items or id(items) in self.shared:
            return [piece(items)]
        plan: list[str | int] = []
        pending: dict[str, Any] = {}
        for key, value in items.items():
            if not isinstance(value, dict | list) or not value:
                pending[key] = value  # scalars and empty containers: dumped together
                continue
            if pending:
                plan.append(scalars(pending))
                pending = {}
            if id(value) in self.shared:
                cached = self.text.get((path, id(value)))
                plan.append(cached if cached is not None
                            else piece({key: value}, (path, id(value))))
            elif isinstance(value, dict) and _plain_key(key):
                plan.append("  " * len(path) + f"{key}:\n")
                plan.extend(self._plan(value, (*path, key), pieces))
            else:
                plan.append(piece({key: value}))
        if pending:
            plan.append(scalars(pending))
        return plan


@lru_cache(maxsize=1024)
def _plain_key(key: Any) -> bool:
    """Whether LibYAML writes ``key`` as itself (unquoted), so its header line is known."""
    return isinstance(key, str) and dump_yaml({key: 0}) == f"{key}: 0\n"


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
    apply_value_overrides(cfg, overrides)


#: Hydra's job log file (hydra/conf/hydra/job_logging/default.yaml): formatted directly, any
#: other template resolved by OmegaConf
HYDRA_LOG_FILE = "${hydra.runtime.output_dir}/${hydra.job.name}.log"


@dataclass(frozen=True)
class LoggingPlan:
    """A structure's job logging, where only its file names depend on the job (the usual:
    ``${hydra.runtime.output_dir}/${hydra.job.name}.log``)."""

    key: str  #: the configuration, unresolved, and ``hydra.verbose``
    files: dict[str, str]  #: the handlers with a file name, and its template
    loggers: tuple[str, ...]  #: the named loggers it configures

    @classmethod
    def of(cls, hydra: dict[str, Any]) -> LoggingPlan | None:
        """The plan of a plain ``hydra`` node; None if more than file names vary by job."""
        config = hydra["job_logging"]
        if not config:
            return None
        handlers = config.get("handlers") or {}
        files = {name: h["filename"] for name, h in handlers.items() if "filename" in h}
        key = json.dumps([config, hydra["verbose"]], sort_keys=True, default=str)
        per_job = json.dumps(list(files.values()), default=str)
        if key.count("${") != per_job.count("${"):
            return None
        return cls(key, files, tuple(config.get("loggers") or ()))


@dataclass
class JobConfig:
    """One job's configs, as Hydra's ``run_job`` derives them from the composed config: views
    of its structure's composition, changed in place for the structure's next job."""

    cfg: DictConfig  #: the whole config (its ``hydra`` node is HydraConfig's for the job)
    task: DictConfig  #: ``cfg`` without its ``hydra`` node: what the task function gets
    yaml: YamlBlocks
    logging: LoggingPlan | None  #: for :class:`JobLogging`
    #: ``task`` and ``cfg.hydra`` as plain data (``.hydra/`` files, the job's return): new
    #: dicts for every job along the keys the job changed, the rest shared and never changed
    task_plain: dict[str, Any] = field(default_factory=dict)
    hydra_plain: dict[str, Any] = field(default_factory=dict)
    output_dir: str = ""


@dataclass
class _Structure:
    job: JobConfig
    task_base: dict[str, Any]  # task and cfg.hydra as composed, plain (never changed)
    hydra_base: dict[str, Any]
    sweep_dir: str
    composed: dict[str, Any] = field(default_factory=dict)  # key overridden -> composed value


def _plain(node: Any) -> Any:
    return OmegaConf.to_container(node, resolve=False, enum_to_str=True)


def _composed_part(tree: dict[str, Any]) -> dict[str, Any]:
    """A plain config without what each run sets (its job id and number, its output folder),
    not the composition: the tree itself is not changed."""
    hydra = tree["hydra"]
    job = {k: v for k, v in hydra["job"].items() if k not in ("id", "num")}
    runtime = {k: v for k, v in hydra["runtime"].items() if k != "output_dir"}
    return {**tree, "hydra": {**hydra, "job": job, "runtime": runtime}}


class StructureCache:
    """Job configs from one composition per structure (see the module docstring).

    A structure's composed config is reused in place: a job's value overrides are applied to
    it (and to its task view) after the earlier jobs' are undone (each key overridden in the
    structure is restored to its composed value first), so no job pays for a copy of the
    whole config.
    """

    def __init__(self, config_loader: Any, master: DictConfig,
                 is_group: Callable[[str], bool], jobs: Sequence[Sequence[str]]) -> None:
        self.loader, self.master, self.is_group = config_loader, master, is_group
        self.bases: dict[tuple[str, ...], _Structure] = {}
        #: value overrides every job of the sweep has (the command line's, such as
        #: ``store_dir=...``): composed with the structure rather than applied to each job
        self.common = set.intersection(*(set(o) for o in jobs)) if jobs else set()

    def split(self, overrides: Sequence[str]) -> tuple[tuple[str, ...], list[str]]:
        """(structural overrides, value overrides), in their order; ``hydra.*`` keys and the
        value overrides common to every job (:attr:`common`) count as structural."""
        structure, values = [], []
        for override in overrides:
            key = override.split("=", 1)[0]
            if (is_structural(key, self.is_group) or key.startswith("hydra.")
                    or override in self.common):
                structure.append(override)
            else:
                values.append(override)
        return tuple(structure), values

    def _compose(self, structure: tuple[str, ...]) -> _Structure:
        cfg = self.loader.load_sweep_config(self.master, list(structure))
        OmegaConf.copy_cache(from_config=self.master, to_config=cfg)
        task = OmegaConf.masked_copy(cfg, [k for k in cfg if k != "hydra"])
        OmegaConf.set_readonly(cfg.hydra, True)  # as HydraConfig.set_config does
        task_base, hydra_base = _plain(task), _plain(cfg.hydra)
        job = JobConfig(cfg, task, YamlBlocks(task_base, {"hydra": hydra_base}),
                        LoggingPlan.of(hydra_base))
        entry = _Structure(job, task_base, hydra_base, str(cfg.hydra.sweep.dir))
        self.bases[structure] = entry
        return entry

    def config(self, overrides: Sequence[str], num: int) -> JobConfig:
        """The configs of job ``num`` with ``overrides`` (its structure's, changed in place)."""
        structure, values = self.split(overrides)
        entry = self.bases.get(structure) or self._compose(structure)
        job, composed = entry.job, entry.composed
        parsed = [parse_override(line) for line in overrides]
        value_overrides = [o for o in parsed if o.input_line in values]
        # every key an earlier job of the structure overrode back to its composed value, so
        # a key met now for the first time is copied as composed (not as an earlier job
        # left it: a dict whose item an earlier job set)
        for cfg in (job.cfg, job.task):
            if composed:
                with read_write(cfg), open_dict(cfg):
                    for key, value in composed.items():
                        OmegaConf.update(cfg, key, value, merge=False)
        for override in value_overrides:
            if override.key_or_group not in composed:
                composed[override.key_or_group] = copy.deepcopy(
                    OmegaConf.select(job.cfg, override.key_or_group, throw_on_missing=False))
        for cfg in (job.cfg, job.task):
            apply_values(cfg, value_overrides)
        app = [o for o in parsed if not o.is_hydra_override()]
        dirname = entry.hydra_base["job"]["config"]["override_dirname"]
        task_lines = [o.input_line for o in app]
        override_dirname = overrides_dirname(app, dirname["kv_sep"], dirname["item_sep"],
                                             dirname["exclude_keys"])
        node = job.cfg.hydra
        with read_write(node), open_dict(node):
            _set_lines(node.overrides.task, task_lines)
            node.job.override_dirname = override_dirname
            node.job.id = node.job.num = num
            job.output_dir = os.path.abspath(os.path.join(entry.sweep_dir,
                                                          _subdir(node, num)))
            node.runtime.output_dir = job.output_dir
            job.hydra_plain = patched(entry.hydra_base, {
                "overrides.task": task_lines, "job.override_dirname": override_dirname,
                "job.id": node.job.id, "job.num": node.job.num,
                "runtime.output_dir": job.output_dir})
        job.task_plain = patched(entry.task_base, {
            key: _plain_value(job.task, key) for key in composed})
        return job

    def check(self, overrides: Sequence[str], job: int) -> None:
        """Compare the job's configs with Hydra's own composition of ``overrides``;
        SelfCheckError naming the first key that differs."""
        built = self.config(overrides, job)
        structure = self.split(overrides)[0]
        entry = self.bases[structure]
        # a job whose overrides are its structure's is that composition, whose plain data was
        # kept before any job changed it: Hydra's composition of these overrides
        theirs = ({**entry.task_base, "hydra": entry.hydra_base}
                  if structure == tuple(overrides)
                  else _plain(self.loader.load_sweep_config(self.master, list(overrides))))
        key = first_difference(_composed_part(_plain(built.cfg)), _composed_part(theirs))
        for name, view, plain in (("task", _plain(built.task), built.task_plain),
                                  ("hydra", _plain(built.cfg.hydra), built.hydra_plain)):
            where = first_difference(plain, view)
            if key is None and where is not None:
                key = f"{where} (the job's plain {name} data)"
        docs = {"config.yaml": built.task_plain, "hydra.yaml": {"hydra": built.hydra_plain}}
        for (name, plain), text in zip(docs.items(), built.yaml.dump(*docs.values()),
                                       strict=True):
            if key is None and text != dump_yaml(plain):
                key = f"{name} (the job's .hydra/ text)"
        if key is not None:
            raise SelfCheckError(
                f"launcher self-check: job {job} ({' '.join(overrides)}): the config differs "
                f"from Hydra's own composition at {key}; run with hydra/launcher=basic")


def _set_lines(node: ListConfig, lines: list[str]) -> None:
    """Set a list of strings in place, only its items that differ (assigning a new list to a
    schema-typed node costs more than the rest of a job's config)."""
    if len(node) != len(lines):
        replace_list(node, lines)
        return
    for i, line in enumerate(lines):
        if node[i] != line:
            node[i] = line


def _subdir(hydra: DictConfig, num: int) -> str:
    """``hydra.sweep.subdir`` of job ``num``: Hydra's default ``${hydra.job.num}`` directly,
    any other template resolved by OmegaConf."""
    template = raw_value(hydra.sweep, "subdir")
    return str(num) if template == "${hydra.job.num}" else str(hydra.sweep.subdir)


def _plain_value(cfg: DictConfig, key: str) -> Any:
    """The plain data (unresolved, as ``to_container``) of the dotted ``key`` of ``cfg``."""
    parent, _, leaf = key.rpartition(".")
    value = raw_value(OmegaConf.select(cfg, parent) if parent else cfg, leaf)
    if OmegaConf.is_config(value):
        return _plain(value)
    return value.name if isinstance(value, Enum) else value


def patched(plain: dict[str, Any], fields: dict[str, Any]) -> dict[str, Any]:
    """A copy of ``plain`` with the dotted ``fields`` set, sharing every untouched subtree."""
    out = dict(plain)
    for dotted, value in fields.items():
        *parents, leaf = dotted.split(".")
        node = out
        for name in parents:
            node[name] = node = dict(node[name])
        node[leaf] = value
    return out


def checked_jobs(job_overrides: Sequence[Sequence[str]]) -> list[int]:
    """Indices to check: an even sample of :data:`CHECK_SAMPLE` jobs from the first. The first
    is its structure's fresh composition with its values applied, a later one of a structure
    a config restored from the jobs before it: the two paths a job config is built by, the
    same for every structure (a check composes with Hydra, 0.1-0.3 s, so one per structure
    would cost a sweep of many structures more than its jobs)."""
    step = max(1, len(job_overrides) // CHECK_SAMPLE)
    return list(range(0, len(job_overrides), step))


# The sweep a forked worker runs (set in the parent before the pool forks).
_SWEEP: dict[str, Any] = {}


def _run_chunk(indices: list[int]) -> list[tuple[int, JobReturn]]:
    done = []
    for i in indices:
        job = _SWEEP["cache"].config(_SWEEP["jobs"][i], _SWEEP["first"] + i)
        done.append((i, run_study_job(_SWEEP["context"], _SWEEP["task"], job)))
    # Hydra's logging is back only after the chunk: nothing logs between its jobs
    configure_log(_SWEEP["master"].hydra.hydra_logging, _SWEEP["master"].hydra.verbose)
    JOB_LOGGING.last = None
    return done


class JobLogging:
    """Hydra's job logging (``configure_log`` of ``hydra.job_logging``) for one job after
    another: the whole configuration for a job whose configuration differs from the last
    one's (:attr:`JobConfig.logging`), else only its file handlers moved to the new job's
    files."""

    def __init__(self) -> None:
        self.last: str | None = None

    def configure(self, job: JobConfig) -> None:
        log_config = job.cfg.hydra.job_logging
        plan = job.logging
        handlers = {} if plan is None else {h.name: h for logger in map(
            logging.getLogger, ("", *plan.loggers)) for h in logger.handlers}
        if (plan is None or plan.key != self.last or not all(
                isinstance(handlers.get(name), logging.FileHandler) for name in plan.files)):
            configure_log(log_config, job.cfg.hydra.verbose)
            self.last = None if plan is None else plan.key
            return
        for name, template in plan.files.items():
            handler = handlers[name]
            filename = (f"{job.output_dir}/{job.cfg.hydra.job.name}.log"
                        if template == HYDRA_LOG_FILE
                        else str(log_config.handlers[name].filename))
            handler.baseFilename = os.path.abspath(filename)
            previous = handler.setStream(reopen_stream(handler))
            if previous is not None:
                previous.close()


JOB_LOGGING = JobLogging()


def _check_job(i: int) -> str | None:
    """The self-check of job ``i`` of the sweep (:meth:`StructureCache.check`): None if it
    passes, else the one-line error."""
    try:
        _SWEEP["cache"].check(_SWEEP["jobs"][i], _SWEEP["first"] + i)
    except SelfCheckError as err:
        return f"error: {err}"
    return None


def _stop_on_difference(errors: Any) -> None:
    """Exit with status 1 and the first self-check error, if any."""
    for error in errors:
        if error is not None:
            print(error, file=sys.stderr)
            raise SystemExit(1)


class SnapshotJobReturn(JobReturn):
    """A :class:`JobReturn` whose ``cfg`` and ``hydra_cfg`` are snapshots kept as plain data
    and made DictConfigs on first use: the job's configs are reused by the next job, and
    plain data is cheap to keep and to send back from a worker."""

    def __init__(self, task_plain: dict[str, Any], hydra_plain: dict[str, Any],
                 **fields: Any) -> None:
        self._plain = {"cfg": task_plain, "hydra_cfg": hydra_plain}
        self._made: dict[str, DictConfig] = {}
        super().__init__(**fields)

    def _snapshot(self, name: str) -> DictConfig:
        if name not in self._made:
            self._made[name] = OmegaConf.create(self._plain[name])
        return self._made[name]

    def _replace(self, name: str, value: Any) -> None:
        if value is not None:  # JobReturn.__init__ passes None for both
            self._made[name] = value

    cfg = property(lambda self: self._snapshot("cfg"),
                   lambda self, value: self._replace("cfg", value))
    hydra_cfg = property(lambda self: self._snapshot("hydra_cfg"),
                         lambda self, value: self._replace("hydra_cfg", value))

    def __getstate__(self) -> dict[str, Any]:
        return {**self.__dict__, "_made": {}}


#: The job this process is running through :func:`run_study_job` (:func:`task_plain`).
_RUNNING: dict[str, JobConfig] = {}


def task_plain(cfg: DictConfig) -> dict[str, Any] | None:
    """The plain data (unresolved, as ``OmegaConf.to_container``) of ``cfg`` as the running
    job's task got it, if ``cfg`` is that job's task config (this launcher keeps it for the
    job's ``.hydra/`` files); None for any other config or launcher."""
    job = _RUNNING.get("job")
    return job.task_plain if job is not None and job.task is cfg else None


def run_study_job(context: HydraContext, task: TaskFunction, job: JobConfig) -> JobReturn:
    """Hydra's ``run_job`` for a sweep job, without its copies of the whole config.

    As ``hydra.core.utils.run_job``: the job's output directory (``hydra.sweep.dir`` /
    ``hydra.sweep.subdir``) in ``hydra.runtime.output_dir`` and in HydraConfig, job logging,
    the ``.hydra/`` files (unless ``hydra.output_subdir`` is null), the job callbacks, the
    task on the config without its ``hydra`` node, the job's status and return value; the
    working directory is not changed (``hydra.job.chdir`` false, as conf/hydra says). The
    views come from :class:`StructureCache` and the return holds snapshots of them.
    """
    hydra_config = HydraConfig.instance()
    previous = hydra_config.cfg
    config = job.cfg
    hydra_config.cfg = config  # HydraConfig.get() is its hydra node, as set_config makes it
    try:
        hydra_plain = {"hydra": job.hydra_plain}
        ret = SnapshotJobReturn(job.task_plain, hydra_plain,
                                overrides=list(job.hydra_plain["overrides"]["task"]),
                                working_dir=os.getcwd())
        subdir = config.hydra.output_subdir
        hydra_output = Path(job.output_dir) / str(subdir) if subdir is not None else None
        (hydra_output or Path(job.output_dir)).mkdir(parents=True, exist_ok=True)
        JOB_LOGGING.configure(job)
        if hydra_output is not None:
            texts = job.yaml.dump(job.task_plain, hydra_plain)
            for name, text in (("config.yaml", texts[0]), ("hydra.yaml", texts[1]),
                               ("overrides.yaml", dump_yaml(ret.overrides))):
                (hydra_output / name).write_text(text, encoding="utf-8")
        with env_override(config.hydra.job.env_set):
            context.callbacks.on_job_start(config=config, task_function=task)
            _RUNNING["job"] = job
            try:
                ret.return_value = task(job.task)
                ret.status = JobStatus.COMPLETED
            except Exception as err:  # a failed job is a return, as in Hydra's run_job
                ret.return_value = err
                ret.status = JobStatus.FAILED
            finally:
                _RUNNING.clear()
        ret.task_name = JobRuntime.instance().get("name")
        flush_loggers()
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
    """The launcher (its Hydra plugin class is in ``pipeline/launch/plugins``)."""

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

    def _prepared_cache(self, job_overrides: Sequence[Sequence[str]]) -> StructureCache:
        """Logging and the sweep folder set up, every structure composed and every value
        applied once (a bad one stops the sweep here)."""
        assert self.config is not None and self.hydra_context is not None
        master = self.config
        configure_log(master.hydra.hydra_logging, master.hydra.verbose)
        Path(str(master.hydra.sweep.dir)).mkdir(parents=True, exist_ok=True)
        loader = self.hydra_context.config_loader
        is_group = group_checker(loader)
        cache = StructureCache(loader, master, is_group, job_overrides)
        for overrides in covering_subset(job_overrides, is_group):
            cache.config(overrides, 0)
        return cache

    def _checked_cache(self, job_overrides: Sequence[Sequence[str]],
                       initial_job_idx: int) -> StructureCache:
        """:meth:`_prepared_cache` and the self-check passed in this process."""
        cache = self._prepared_cache(job_overrides)
        _SWEEP.update(cache=cache, jobs=job_overrides, first=initial_job_idx)
        try:
            _stop_on_difference(map(_check_job, checked_jobs(job_overrides)))
        finally:
            _SWEEP.clear()
        return cache

    def launch(self, job_overrides: Sequence[Sequence[str]],
               initial_job_idx: int) -> Sequence[JobReturn]:
        setup_globals()
        assert self.config is not None and self.hydra_context is not None
        assert self.task_function is not None
        master = self.config
        cache = self._prepared_cache(job_overrides)
        checks = checked_jobs(job_overrides)
        n_workers = workers(self.n_jobs, len(job_overrides))
        log.info(f"Launching {len(job_overrides)} jobs locally, {n_workers} worker"
                 f"{'s' if n_workers > 1 else ''}, {len(cache.bases)} composition"
                 f"{'s' if len(cache.bases) > 1 else ''}")
        for offset, overrides in enumerate(job_overrides):
            log.info(f"\t#{initial_job_idx + offset} : {' '.join(filter_overrides(overrides))}")
        _SWEEP.update(context=self.hydra_context, task=self.task_function, cache=cache,
                      jobs=job_overrides, first=initial_job_idx, master=master)
        n_jobs = len(job_overrides)
        _share_with_workers()
        try:
            if n_workers == 1:
                _stop_on_difference(map(_check_job, checks))
                return [ret for _, ret in _run_chunk(list(range(n_jobs)))]
            size = max(1, math.ceil(n_jobs / (n_workers * CHUNKS_PER_WORKER)))
            chunks = [list(range(start, min(start + size, n_jobs)))
                      for start in range(0, n_jobs, size)]
            results: dict[int, JobReturn] = {}
            with ProcessPoolExecutor(n_workers,
                                     mp_context=multiprocessing.get_context("fork")) as pool:
                # the self-check's Hydra compositions in parallel, all before any job runs
                _stop_on_difference(pool.map(_check_job, checks))
                for done in pool.map(_run_chunk, chunks):
                    results.update(done)
            return [results[i] for i in range(n_jobs)]
        finally:
            _SWEEP.clear()


def _share_with_workers() -> None:
    """One-time work each job process would repeat, done before the fork so the workers share
    it: numba's compiler registries (lsd_core.compiled.load_compiler)."""
    from lsd_core.compiled import load_compiler

    load_compiler()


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
                      cache=StructureCache(loader, self.master, group_checker(loader),
                                           self.jobs),
                      master=self.master)
        return [ret for _, ret in _run_chunk(indices)]


@dataclass(frozen=True)
class LostJob:
    """The return value of a job whose array task ended without a result (cancelled, timed
    out, failed): the job, its task and how that ended. Its status is COMPLETED, as Hydra's
    sweeper stops at a failed return before the sweep's summary, which lists the job as
    having no result."""

    num: int
    task: str
    reason: str

    def __str__(self) -> str:
        return f"job {self.num}: array task {self.task} ended without a result: {self.reason}"


class ChunkedSubmititLauncherBase(StudyLauncherBase):
    """The launcher on a cluster through submitit: ``jobs_per_task`` jobs per array task, so
    a 10,000-run sweep is 10,000 / ``jobs_per_task`` scheduler jobs, not 10,000.

    The configs are built and self-checked here, as by :class:`StudyLauncherBase`; each
    array task (a fresh process on a node) composes once per structure again and runs its
    chunk of jobs one after another through :func:`run_study_job`. ``executor`` is
    ``slurm`` or ``local`` (submitit's local executor: the same code path on this machine).
    The site's settings (``partition``, ``account``, ``qos``, ``timeout_min``, ``mem_gb``,
    ``cpus_per_task``, ``additional_parameters``: further ``#SBATCH`` options, ``setup``:
    commands a task runs first) go to sbatch as submitit passes them. On Slurm a task that
    ends without a result (cancelled, timed out) is seen from the queue (no accounting
    needed: :mod:`pipeline.launch.slurm`) once ``result_grace_s`` has passed; its jobs
    return a :class:`LostJob`, those it finished are stored, and the same command again
    completes the sweep.
    """

    def __init__(self, executor: str = "slurm", jobs_per_task: int = 50,
                 submitit_folder: str = ".submitit/%j", timeout_min: int = 60,
                 cpus_per_task: int = 1, mem_gb: int = 2, partition: str | None = None,
                 account: str | None = None, qos: str | None = None,
                 additional_parameters: dict[str, Any] | None = None,
                 setup: Sequence[str] | None = None, array_parallelism: int = 256,
                 result_grace_s: float = 30.0) -> None:
        super().__init__(n_jobs=1)
        if executor not in ("slurm", "local"):
            raise ValueError(f"hydra.launcher.executor={executor}: must be slurm or local")
        if jobs_per_task < 1:
            raise ValueError(f"hydra.launcher.jobs_per_task={jobs_per_task}: must be >= 1")
        if not result_grace_s >= 0.0:
            raise ValueError(f"hydra.launcher.result_grace_s={result_grace_s}: must be >= 0")
        self.executor, self.jobs_per_task, self.folder = executor, jobs_per_task, submitit_folder
        self.grace_s = result_grace_s
        site = {"slurm_partition": partition, "slurm_account": account, "slurm_qos": qos,
                "slurm_additional_parameters": dict(additional_parameters or {}) or None,
                "slurm_setup": list(setup or []) or None}
        self.parameters: dict[str, Any] = {
            "timeout_min": timeout_min, "cpus_per_task": cpus_per_task, "mem_gb": mem_gb,
            "slurm_array_parallelism": array_parallelism,
            "slurm_signal_delay_s": slurm.signal_delay_s(timeout_min),
            **{k: v for k, v in site.items() if v is not None}}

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
        try:  # submitit prints sbatch's refusal too: held, and said once below
            with contextlib.redirect_stderr(io.StringIO()):
                submitted = executor.map_array(task, chunks,
                                               [Singleton.get_state()] * len(chunks))
        except (submitit.core.utils.FailedSubmissionError,
                submitit.core.utils.FailedJobError) as err:  # sbatch refused the script
            print(f"error: {self._refused(err)}", file=sys.stderr)
            raise SystemExit(2) from None
        if self.executor != "slurm":
            return [ret for done in submitted for ret in done.results()[0]]
        returns: list[JobReturn] = []
        for chunk, outcome in zip(chunks, slurm.wait(submitted, self.grace_s), strict=True):
            if isinstance(outcome, slurm.Lost):
                returns += [_lost(job_overrides[i], initial_job_idx + i, outcome)
                            for i in chunk]
            else:
                returns += outcome[0]
        return returns

    def _refused(self, err: Exception) -> str:
        """One line for a submission sbatch refused: the launcher's site settings and
        sbatch's own reason."""
        lines = [line.strip() for line in str(err).splitlines() if "error" in line.lower()]
        settings = ", ".join(f"{key.removeprefix('slurm_')}={value}"
                             for key, value in self.parameters.items())
        return (f"hydra.launcher: sbatch refused the array tasks ({settings}): "
                + (lines[-1] if lines else str(err).splitlines()[0]))


def _lost(overrides: Sequence[str], num: int, lost: slurm.Lost) -> JobReturn:
    """The return of a job whose array task ended without a result (:class:`LostJob`)."""
    ret = JobReturn(overrides=list(overrides), status=JobStatus.COMPLETED)
    ret.return_value = LostJob(num, lost.job_id, lost.reason)
    return ret
