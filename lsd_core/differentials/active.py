"""Electronically controlled clutch differential: a commanded locking torque and its actuator.

A wet clutch pack across the differential is clamped by an actuator to the torque a
controller commands (:func:`lsd_core.differential.clutch_torque_command_nm`):

    T_cmd = min(T_map(T_d, omega_d) + k_ay |a_y|, T_max),
    T_map = T_plate(T_d, omega_d) + k_omega |omega_d|,

a torque-sensing map (the plate differential's Eqs. 1-3 of [PAPER], a "virtual ramp"), a
speed-difference term, a lateral-acceleration term and the clutch's torque limit. The
controller samples the previous step's input torque and lateral acceleration (an ECU at the
integration rate: 200 Hz at the corner's 5 ms step, 400 Hz at 2.5 ms), and the clutch follows
its command through a first-order lag tau dT/dt = T_cmd - T
(:func:`lsd_core.differential.clutch_actuator_torque_nm`).
With tau = 0 and k_ay = k_omega = 0 it is the plate differential with a perfect actuator, the
paper's assumption; tau > 0 tests that assumption.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from lsd_core.differential import Differential, DiffModel
from lsd_core.differentials.plate import PlateParams
from lsd_core.params import check_fields


@dataclass(frozen=True)
class ActiveParams:
    """The controller's gains, the clutch's torque limit and the actuator's time constant."""

    speed_difference_gain_nmsprad: float
    lateral_gain_nmpmps2: float
    torque_limit_nm: float
    actuator_time_constant_s: float

    prefix: ClassVar[str] = "diff"

    def __post_init__(self) -> None:
        # upper bounds: beyond any clutch that fits a front transaxle
        check_fields(self, self.prefix, {
            "speed_difference_gain_nmsprad": (0.0, 1000.0, False, False, "N m s/rad"),
            "lateral_gain_nmpmps2": (0.0, 1000.0, False, False, "N m/(m/s^2)"),
            "torque_limit_nm": (0.0, 10000.0, True, False, "N m"),
            "actuator_time_constant_s": (0.0, 2.0, False, False, "s"),
        })

    def locking_torque_nm(self, t_d_nm, omega_d_radps):
        """The map's speed-difference term, k_omega |omega_d|."""
        return self.speed_difference_gain_nmsprad * np.abs(
            np.asarray(omega_d_radps, dtype=float)) + 0.0 * np.asarray(t_d_nm)


@dataclass(frozen=True)
class ActiveDifferential(Differential):
    """The controlled clutch differential: its map is the plate's characteristic plus the
    speed-difference term (the table), its command and actuator in the kernel record."""

    plate: PlateParams
    control: ActiveParams

    kind: ClassVar[str] = "active"
    label: ClassVar[str] = (
        "actively controlled clutch: a commanded locking torque through an actuator")
    colour: ClassVar[str] = "#17becf"  # its line in every figure
    parts: ClassVar[dict[str, type]] = {"plate": PlateParams, "control": ActiveParams}

    def model(self) -> DiffModel:
        return self.table().model()._replace(
            controlled=True, lateral_gain_nmpmps2=self.control.lateral_gain_nmpmps2,
            torque_limit_nm=self.control.torque_limit_nm,
            actuator_time_constant_s=self.control.actuator_time_constant_s)
