"""Composed configuration -> lsd_core objects (the one place config units meet the physics)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

from lsd_core import Differential, MagicFormula

CONF_DIR = Path(__file__).resolve().parent.parent / "conf"


def tyre_from_config(tyre_cfg: DictConfig | dict[str, Any]) -> MagicFormula:
    """A :class:`MagicFormula` from a ``tyre`` group node (``tir_file`` relative to conf/tyre)."""
    cfg = _plain(tyre_cfg)
    path = Path(cfg["tir_file"])
    if not path.is_absolute():
        path = CONF_DIR / "tyre" / path
    return MagicFormula.from_tir(path, **cfg.get("scaling", {}))


def differential_from_config(diff_cfg: DictConfig | dict[str, Any]) -> Differential:
    """A :class:`Differential` from a ``diff`` group node."""
    return Differential.from_config(_plain(diff_cfg), prefix="diff")


def _plain(node: DictConfig | dict[str, Any]) -> dict[str, Any]:
    if isinstance(node, DictConfig):
        return OmegaConf.to_container(node, resolve=True)  # type: ignore[return-value]
    return dict(node)
