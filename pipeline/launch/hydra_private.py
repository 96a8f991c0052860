"""Every use of a private Hydra, OmegaConf or logging name in the project, in one place.

The launcher (:mod:`pipeline.launch.launcher`) takes these shortcuts to keep a job's cost in its
simulation; each function here is the one door to one private name, and
``tests/test_hydra_private.py`` has a test for each that fails if the library changes the
behaviour relied on. ``pyproject.toml`` bounds hydra-core and omegaconf to the versions these
were checked with (hydra-core 1.3, omegaconf 2.3). One import of Hydra's internal package
stays outside: the sweeper plugin's base class, ``BasicSweeper``, which must be imported in
the plugin module itself while Hydra scans its plugins
(``pipeline/launch/plugins/hydra_plugins/lsd_study``).
"""

from __future__ import annotations

import logging
from typing import IO, Any

from hydra._internal.config_loader_impl import ConfigLoaderImpl, get_overrides_dirname
from hydra._internal.hydra import Hydra
from hydra.core.override_parser.types import Override
from hydra.core.utils import _flush_loggers
from hydra.types import RunMode
from omegaconf import DictConfig, ListConfig, OmegaConf
from omegaconf._utils import OmegaConfDumper

#: OmegaConf's YAML representer of strings (it quotes those that would read back as bools,
#: numbers or null), for a LibYAML dumper that writes the text ``OmegaConf.to_yaml`` writes.
str_representer = OmegaConfDumper.str_representer


#: Hydra's own ``Hydra.get_mode``, kept for the test that the replacement answers as it does.
hydra_get_mode = Hydra.get_mode


def mode_from_command_line(overrides: list[str]) -> RunMode | None:
    """The run mode a command line's overrides set (``hydra.mode=RUN|MULTIRUN``), else None:
    what ``Hydra.get_mode`` returns for this project's configs, none of which sets
    ``hydra.mode`` (tests/test_hydra_private.py), without composing the whole config for it."""
    for override in overrides:
        key, _, value = override.partition("=")
        if key.strip().lstrip("+") == "hydra.mode":
            return RunMode.__members__.get(value.strip())
    return None


def read_mode_from_command_line() -> None:
    """Make Hydra take its run mode from the command line (:func:`mode_from_command_line`).

    Before a run Hydra composes the whole config once only to read ``hydra.mode``, then again
    for the run (``Hydra.get_mode``: 0.2-0.45 s of a single ``python run.py`` here). On None
    it takes RUN for a run and MULTIRUN for ``-m``, as it does for a config that leaves the
    mode unset."""
    Hydra.get_mode = lambda _hydra, config_name, overrides: mode_from_command_line(overrides)


def apply_value_overrides(cfg: DictConfig, overrides: list[Override]) -> None:
    """Apply parsed value overrides to a composed config as Hydra's composition does (its
    applicator: the struct flag, the structured schemas' types and checks)."""
    ConfigLoaderImpl._apply_overrides_to_config(overrides, cfg)


def replace_list(node: ListConfig, items: list[Any]) -> None:
    """Replace a list node's items in place, keeping its type (element type and flags)."""
    node._set_value(items)


def raw_value(cfg: DictConfig, key: str) -> Any:
    """The stored value of ``cfg``'s child ``key``, unresolved (an interpolation is its
    ``${...}`` text): a node for a container, else the scalar."""
    node = cfg._get_node(key)
    return node if OmegaConf.is_config(node) else node._value()


def reopen_stream(handler: logging.FileHandler) -> IO[str]:
    """A file handler's stream opened on its ``baseFilename`` (as the handler itself opens
    it), so a handler can be pointed at another file without reconfiguring logging."""
    return handler._open()


def overrides_dirname(overrides: list[Override], kv_sep: str, item_sep: str,
                      exclude_keys: list[str]) -> str:
    """``hydra.job.override_dirname`` of a job's parsed task overrides, as Hydra builds it."""
    return get_overrides_dirname(overrides=overrides, kv_sep=kv_sep, item_sep=item_sep,
                                 exclude_keys=exclude_keys)


def flush_loggers() -> None:
    """Flush every logging handler, as Hydra does at the end of a job."""
    _flush_loggers()
