"""Helical-gear torque-sensing differential (Torsen / Quaife ATB type).

The gear friction of the helical (or worm) gears loads in proportion to the torque through
them, so the wheel torques may differ up to a fixed ratio, the torque bias ratio
TBR = T_high / T_low (Chocholek, "The development of a differential for the improvement of
traction control", IMechE C368/88, 1988). With T_high + T_low = |T_d| the bias torque is
|T_b| = T_high - T_low <= |T_d| (TBR - 1) / (TBR + 1), plus any preload. It senses torque,
not speed: with one wheel off the ground (T_low ~ 0) it passes next to nothing, like an open
differential.

Values (conf/diff/torsen.yaml): the Quaife ATB with its 31 degree helix, as fitted to
front-wheel-drive road and racing cars, measured by Getrag Ford on the Focus RS unit:
TBR about 2.1 in drive and 1.9 in coast (Quaife's statement on the Focus owners' forum,
focaljet.com, "Torsen vs. Quaife - bias ratio"); Torsen quotes about 2.1 for its units there.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from lsd_core.differential import Differential
from lsd_core.params import check_fields


def torque_bias_locking_torque_nm(t_d_nm, torque_bias_ratio, preload_torque_nm):
    """Locking torque of a torque-sensing differential (N m) for input torque ``t_d_nm``.

    T_lock = T_pre + |T_d| (TBR - 1) / (TBR + 1): the wheel torques (|T_d| -+ T_lock) / 2
    then stand at most TBR to 1 (at T_pre = 0).
    """
    return preload_torque_nm + np.abs(t_d_nm) * (torque_bias_ratio - 1.0) / (
        torque_bias_ratio + 1.0)


@dataclass(frozen=True)
class TorsenParams:
    """Torque bias ratios (drive, coast) and preload of a torque-sensing differential."""

    torque_bias_ratio_drive: float
    torque_bias_ratio_coast: float
    preload_torque_nm: float

    prefix: ClassVar[str] = "diff"

    def __post_init__(self) -> None:
        # upper bounds: beyond the 5:1 of the steepest worm-gear units
        check_fields(self, self.prefix, {
            "torque_bias_ratio_drive": (1.0, 10.0, False, False, ""),
            "torque_bias_ratio_coast": (1.0, 10.0, False, False, ""),
            "preload_torque_nm": (0.0, 1000.0, False, False, "N m"),
        })

    def locking_torque_nm(self, t_d_nm, omega_d_radps):
        """T_lock at input torque and speed difference (it does not sense the speed)."""
        t_d = np.asarray(t_d_nm, dtype=float) + 0.0 * np.asarray(omega_d_radps)
        ratio = np.where(t_d >= 0.0, self.torque_bias_ratio_drive, self.torque_bias_ratio_coast)
        return torque_bias_locking_torque_nm(t_d, ratio, self.preload_torque_nm)


@dataclass(frozen=True)
class TorsenDifferential(Differential):
    """The torque-sensing differential: T_lock of :func:`torque_bias_locking_torque_nm`."""

    torsen: TorsenParams

    kind: ClassVar[str] = "torsen"
    label: ClassVar[str] = "torque sensing (Torsen/Quaife type): a torque bias ratio"
    colour: ClassVar[str] = "#ff7f0e"  # its line in every figure
    parts: ClassVar[dict[str, type]] = {"torsen": TorsenParams}
