"""The project's launcher (pipeline/launch/launcher.py): Hydra's job semantics and numbers, one
composition per config structure, and its self-check."""

from __future__ import annotations

import copy
import os
import subprocess
import sys

import pyarrow.parquet as pq
import pytest
from helpers import ROOT, run
from hydra import initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.types import RunMode
from omegaconf import OmegaConf

from lsd_core.simulate import SUMMARY_NUMBERS
from pipeline import schema
from pipeline.build import CONF_DIR, compose_config
from pipeline.launch.launcher import (
    StructureCache,
    YamlBlocks,
    dump_documents,
    dump_yaml,
    first_difference,
    patched,
    workers,
)
from pipeline.launch.sweeper import group_checker

SWEEP = ["-m", "diff=open,vcp", "manoeuvre.speed_mps=15,27.5"]


def test_yaml_is_omegaconfs():
    """The .hydra/ files are written through LibYAML, to the same text as OmegaConf's."""
    cfg = compose_config("diff=vcp", "manoeuvre=liftoff")
    assert dump_yaml(OmegaConf.to_container(cfg, enum_to_str=True)) == OmegaConf.to_yaml(cfg)


def test_reused_yaml_blocks_give_the_full_dump():
    """The .hydra/ text of a job, from cached blocks of what it left unchanged, is the text of
    a full dump, whatever values it changed (signed zeros, strings that read as bools or
    numbers, None, empty containers)."""
    base = {"hydra": {"run": {"dir": "out"}, "job": {"num": 0, "config": {"k": [1, 2]}},
                      "mode": "MULTIRUN", "env": {}}, "diff": {"preload_n": 0.0, "x": "on"}}
    blocks = YamlBlocks(base)
    for value in (0.0, -0.0, "true", "1e3", 5, None, "a b: c", [], {"k": "v"}, 0.0):
        docs = [patched(base, {"hydra.job.num": value, "diff.preload_n": copy.copy(value)}),
                patched(base, {"diff.x": value})]
        assert blocks.dump(*docs) == [dump_yaml(doc) for doc in docs] \
            == dump_documents(docs)


def test_first_difference_names_the_key():
    a = {"diff": {"kind": "vcp", "preload_n": 1000.0}, "tags": [1, 2]}
    assert first_difference(a, a) is None
    assert first_difference(a, {"diff": {"kind": "vcp", "preload_n": 1000}, "tags": [1, 2]}) \
        == "diff.preload_n"  # 1000 and 1000.0 differ in type: a schema was bypassed
    assert first_difference(a, {"diff": {"kind": "vcp"}, "tags": [1, 2]}) == "diff.preload_n"
    assert first_difference(a, {**a, "tags": [1, 3]}) == "tags[1]"


def test_worker_count_is_joblibs():
    cores = os.cpu_count() or 1
    assert workers(1, 10) == 1 and workers(4, 3) == 3  # never more workers than jobs
    assert workers(-1, 1000) == cores and workers(-2, 1000) == max(1, cores - 1)


@pytest.fixture(scope="module")
def ours_sweep(tmp_path_factory):
    """:data:`SWEEP` through the project's launcher, on two workers."""
    tmp = tmp_path_factory.mktemp("launchers")
    run([*SWEEP, "hydra.launcher.n_jobs=2", f"hydra.sweep.dir={tmp / 'ours'}",
         f"store_dir={tmp / 'store-ours'}"], tmp)
    return tmp


@pytest.mark.parametrize("launcher", [["hydra/launcher=basic"],
                                      ["hydra/launcher=joblib_local"],
                                      ["hydra/launcher=local_chunked",
                                       "hydra.launcher.jobs_per_task=3"]])
def test_same_numbers_and_files_as_hydras_launchers(ours_sweep, tmp_path, launcher):
    """The same sweep through the project's launcher and through Hydra's (and through the
    chunked submitit launcher, on submitit's local executor: 4 jobs as 2 array tasks):
    equal summaries (run ids, numbers, job order), and the same .hydra/ files but for the
    sweep folder."""
    run([*SWEEP, *launcher, f"hydra.sweep.dir={tmp_path / 'theirs'}",
         f"store_dir={tmp_path / 'store-theirs'}"], tmp_path)
    sweeps = {"ours": ours_sweep / "ours", "theirs": tmp_path / "theirs"}
    stores = {"ours": ours_sweep / "store-ours", "theirs": tmp_path / "store-theirs"}
    ours, theirs = (pq.read_table(sweeps[n] / "summary.parquet").to_pylist()
                    for n in ("ours", "theirs"))
    if "hydra/launcher=local_chunked" in launcher:  # one submitit job per chunk of 3
        assert len(list((tmp_path / "theirs" / ".submitit").glob("[0-9]*"))) == 2
    assert [r["run_id"] for r in ours] == [r["run_id"] for r in theirs]
    for a, b in zip(ours, theirs, strict=True):
        assert a["job"] == b["job"] and a["status"] == b["status"] == "ok"
        for name in SUMMARY_NUMBERS:
            assert a[name] == b[name] or (a[name] != a[name] and b[name] != b[name]), name
    for job in ("0", "3"):
        for name in ("config.yaml", "overrides.yaml"):
            texts = [(sweeps[n] / job / ".hydra" / name).read_text()
                     .replace(str(stores[n]), "STORE") for n in ("ours", "theirs")]
            assert texts[0] == texts[1], name
        hydra_yaml = [(sweeps[n] / job / ".hydra" / "hydra.yaml").read_text()
                      .replace(str(sweeps[n]), "SWEEP").replace(str(stores[n]), "STORE")
                      for n in ("ours", "theirs")]
        ours_cfg, theirs_cfg = (OmegaConf.create(text) for text in hydra_yaml)
        for cfg in (ours_cfg, theirs_cfg):  # what differs by launcher: its own settings
            cfg.hydra.pop("launcher")
            cfg.hydra.job.pop("id")  # joblib names its jobs run_<num>
            cfg.hydra.runtime.pop("choices")
            cfg.hydra.overrides.pop("hydra")
        assert first_difference(OmegaConf.to_container(ours_cfg),
                                OmegaConf.to_container(theirs_cfg)) is None


def test_self_check_trips_when_the_values_are_not_applied(tmp_path):
    """A launcher that built the job configs wrongly (here: values not applied) is stopped
    before any job runs, with one line naming the job and the key."""
    argv = ["run.py", *SWEEP, f"hydra.sweep.dir={tmp_path / 's'}",
            f"store_dir={tmp_path / 'store'}"]
    code = ("import runpy, sys; import pipeline.launch.launcher as launcher; "
            "launcher.apply_values = lambda cfg, overrides: None; "
            f"sys.argv = {argv!r}; runpy.run_path('run.py', run_name='__main__')")
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 1
    errors = [line for line in done.stderr.splitlines() if line.startswith("error:")]
    assert len(errors) == 1 and "launcher self-check: job 0" in errors[0]
    assert "manoeuvre.speed_mps" in errors[0] and "Traceback" not in done.stderr
    assert not (tmp_path / "s" / "0").exists()  # no job ran


def test_bad_value_stops_the_sweep_before_any_job(tmp_path):
    done = run(["-m", "diff=open", "manoeuvre.speed_mps=15,fast",
                f"hydra.sweep.dir={tmp_path / 's'}"], tmp_path, check=False)
    assert done.returncode != 0 and not (tmp_path / "s" / "0").exists()
    assert "manoeuvre.speed_mps" in done.stderr


#: Jobs in the order that stresses reuse: keys that appear and disappear between jobs of one
#: structure (a value, a key inside a dict, a dict merged, a list), structures that share a
#: key and come back after another, and optimiser-like trials whose space drops parameters.
REUSE_SEQUENCE = (
    ["diff=plate", "diff.preload_n=2000", "manoeuvre.speed_mps=15"],
    ["diff=plate"],
    ["diff=plate", "tyre.scaling.LMUY=1.3"],
    ["diff=plate", "tyre.scaling={LMUX: 1.0, LMUY: 1.4}"],
    ["diff=vcp", "diff.preload_n=100", "tyre.scaling.LMUY=1.2"],
    ["diff=plate", "diff.preload_n=500"],
    ["diff=plate", "diff.ramp_angle_drive_deg=35", "diff.ramp_angle_coast_deg=50",
     "diff.preload_n=0"],
    ["diff=plate", "diff.ramp_angle_drive_deg=40"],
    ["manoeuvre=liftoff", "manoeuvre.response_times_s=[1.0,0.5]", "diff.kind=plate"],
    ["manoeuvre=liftoff"],
    ["manoeuvre=liftoff", "manoeuvre.response_times_s=[2.0]"],
    ["diff=plate", "manoeuvre.speed_mps=27.5", "diff.preload_n=2000"],
)


@pytest.mark.parametrize("common", [[], ["store_dir=/tmp/lsd-store", "force=true"]])
def test_reused_configs_equal_hydras_composition_for_every_job(tmp_path, common):
    """Every job of :data:`REUSE_SEQUENCE`, built by one structure cache in this order, has
    the config Hydra composes for it from scratch (the whole task and hydra nodes, their
    plain data and their .hydra/ text), also with value overrides every job has (the command
    line's), which are composed with each structure."""
    jobs = [[*common, *overrides] for overrides in REUSE_SEQUENCE + REUSE_SEQUENCE[:3]]
    schema.register()
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        loader = GlobalHydra.instance().config_loader()
        master = loader.load_configuration(
            "config", [f"hydra.sweep.dir={tmp_path}"], run_mode=RunMode.MULTIRUN)
        cache = StructureCache(loader, master, group_checker(loader), jobs)
        for num, overrides in enumerate(jobs):
            cache.check(overrides, num)
        # a job of structural overrides alone is checked against its structure's kept
        # composition: that is Hydra's, composed again from scratch here
        for structure, entry in cache.bases.items():
            fresh = OmegaConf.to_container(loader.load_sweep_config(master, list(structure)),
                                           resolve=False, enum_to_str=True)
            assert {**entry.task_base, "hydra": entry.hydra_base} == fresh
    assert cache.common == set(common)
    assert len(cache.bases) == 3  # plate, vcp and the lift-off: compositions reused
