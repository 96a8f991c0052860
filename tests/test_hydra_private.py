"""The private Hydra, OmegaConf and logging behaviour the launcher relies on
(pipeline/launch/hydra_private.py): each test fails if a library changes it."""

from __future__ import annotations

import io
import logging

import pytest
import yaml
from helpers import ROOT
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.errors import ConfigCompositionException
from omegaconf import OmegaConf

from pipeline.launch import hydra_private
from pipeline.launch.sweeper import parse_override
from pipeline.schema import register


def test_the_string_representer_quotes_what_would_read_back_otherwise():
    """A LibYAML dumper with OmegaConf's representer writes OmegaConf's own text."""

    class Dumper(yaml.CDumper):
        pass

    Dumper.add_representer(str, hydra_private.str_representer)
    data = {"a": "true", "b": "1.5", "c": "null", "d": "plain", "e": "${x}"}
    assert yaml.dump(data, Dumper=Dumper, sort_keys=False) == OmegaConf.to_yaml(data)
    assert "a: 'true'" in yaml.dump(data, Dumper=Dumper)


@pytest.fixture(scope="module")
def composed():
    register()
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        yield compose("config", overrides=["diff=plate"])
    GlobalHydra.instance().clear()


def test_value_overrides_are_applied_typed_and_checked(composed):
    cfg = composed.copy()
    hydra_private.apply_value_overrides(cfg, [parse_override("diff.preload_n=500")])
    assert cfg.diff.preload_n == 500.0 and isinstance(cfg.diff.preload_n, float)
    for bad in ("diff.preload=1", "diff.preload_n=abc"):
        with pytest.raises(ConfigCompositionException):
            hydra_private.apply_value_overrides(cfg.copy(), [parse_override(bad)])


def test_a_list_node_is_replaced_in_place():
    cfg = OmegaConf.create({"task": ["diff=vcp"]})
    node = cfg.task
    hydra_private.replace_list(node, ["diff=plate", "manoeuvre.speed_mps=15"])
    assert list(cfg.task) == list(node) == ["diff=plate", "manoeuvre.speed_mps=15"]


def test_the_raw_value_is_unresolved():
    cfg = OmegaConf.create({"x": 1, "s": "${x}", "d": {"k": 2}})
    assert hydra_private.raw_value(cfg, "s") == "${x}" and cfg.s == 1
    assert hydra_private.raw_value(cfg, "x") == 1
    assert OmegaConf.is_config(hydra_private.raw_value(cfg, "d"))


def test_a_file_handler_reopens_on_its_new_file(tmp_path):
    handler = logging.FileHandler(tmp_path / "a.log", delay=True)
    handler.baseFilename = str(tmp_path / "b.log")
    stream = hydra_private.reopen_stream(handler)
    stream.write("line\n")
    stream.close()
    assert (tmp_path / "b.log").read_text() == "line\n" and not (tmp_path / "a.log").exists()


def test_override_dirname_is_hydras():
    overrides = [parse_override(o) for o in ("manoeuvre.speed_mps=15", "diff=vcp")]
    assert hydra_private.overrides_dirname(overrides, "=", ",", []) == \
        "diff=vcp,manoeuvre.speed_mps=15"
    assert hydra_private.overrides_dirname(overrides, ":", "_", ["diff"]) == \
        "manoeuvre.speed_mps:15"


def test_flush_loggers_flushes_every_handler():
    stream = io.StringIO()
    flushed = []
    stream.flush = lambda: flushed.append(True)
    handler = logging.StreamHandler(stream)
    logging.getLogger("lsd-flush-check").addHandler(handler)
    try:
        hydra_private.flush_loggers()
    finally:
        logging.getLogger("lsd-flush-check").removeHandler(handler)
    assert flushed


@pytest.mark.parametrize("config_name", ["config", "optimise"])
def test_the_run_mode_read_from_the_command_line_is_what_hydra_composes(config_name):
    """Hydra's get_mode composes the config to read hydra.mode; no config or preset of this
    project sets it, so the command line's override alone gives the same answer."""
    presets = sorted(p.stem for p in (ROOT / "conf" / "experiment").glob("*.yaml")
                     if p.stem.startswith("optimise") == (config_name == "optimise"))
    command_lines = [[], ["hydra.mode=RUN"], ["hydra.mode=MULTIRUN"], ["diff=vcp", "hydra.mode=X"],
                     *([f"+experiment={preset}"] for preset in presets)]
    register()
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        hydra = GlobalHydra.instance().hydra
        for overrides in command_lines:
            assert hydra_private.mode_from_command_line(overrides) == \
                hydra_private.hydra_get_mode(hydra, config_name, overrides), overrides
    GlobalHydra.instance().clear()
    assert len(presets) >= 4 and hydra_private.mode_from_command_line([]) is None
