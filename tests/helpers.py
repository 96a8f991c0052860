"""Shared test inputs, composed from conf/ as a run would be."""

from __future__ import annotations

from functools import cache
from pathlib import Path

from pipeline.build import RunInputs, compose_inputs

TIR_DIR = Path(__file__).resolve().parent.parent / "conf" / "tyre" / "tir"
DEVBOT = TIR_DIR / "TUMFTM_OCD_DevBot_MF52.tir"
BOOK = TIR_DIR / "Pacejka2006_205_60R15_MF61.tir"

#: A fixed tyre for the vehicle tests, independent of the calibrated default: the DevBot set
#: with enough grip (peak mu_y 1.74 at FNOMIN) for the default car to hold the 50 m bend at
#: 27.5 m/s, so the on-limit behaviour is exercised.
GRIP = ("tyre.scaling.LMUX=1.15", "tyre.scaling.LMUY=1.45")


@cache
def inputs(*overrides: str) -> RunInputs:
    """The composed default inputs with the test tyre and ``overrides``."""
    return compose_inputs(*GRIP, *overrides)
