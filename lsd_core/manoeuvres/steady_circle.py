"""Steady-state circular driving, constant-radius method with a continuous slow speed increase,
after ISO 4138:2021 (Method 1).

The skid pan's circle and end rules (:mod:`lsd_core.manoeuvres.skidpan`) with a speed request
slow enough to be quasi-steady (0.1 m/s^2 by default: the lateral acceleration rises by well
under ISO 4138's 0.5 m/s^2 per data point over the time the car takes to settle). The
understeer gradient (ISO 4138, constant radius: the slope of the road wheel angle against
lateral acceleration, in deg/g) is the least-squares slope over ``linear_range_mps2``;
the lateral acceleration limit is the skid pan's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from lsd_core.manoeuvres.skidpan import SkidpanManoeuvre
from lsd_core.params import ParameterError
from lsd_core.units import GRAVITY_MPS2


@dataclass(frozen=True)
class SteadyCircleManoeuvre(SkidpanManoeuvre):
    """The quasi-steady circle; ``linear_range_mps2`` = [low, high] lateral acceleration of
    the understeer gradient's fit."""

    linear_range_mps2: tuple[float, float]

    kind: ClassVar[str] = "steady_circle"
    measured: ClassVar[tuple[str, ...]] = ("understeer_gradient_degpg",)

    def __post_init__(self) -> None:
        super().__post_init__()
        low, high = (float(v) for v in self.linear_range_mps2)
        start_mps2 = self.initial_speed_mps**2 / self.radius_m
        if not start_mps2 <= low < high <= 30.0:
            raise ParameterError(f"{self.prefix}.linear_range_mps2", [low, high],
                                 f"must be [low, high] with {start_mps2:.2f} (the start's "
                                 "lateral acceleration) <= low < high <= 30 m/s^2")
        object.__setattr__(self, "linear_range_mps2", (low, high))

    def measures(self, channels: dict[str, np.ndarray]) -> dict[str, float]:
        """The understeer gradient, d(road wheel angle)/d(a_y) over the linear range."""
        ay = np.abs(channels["lateral_acceleration_mps2"])
        low, high = self.linear_range_mps2
        fit = (channels["time_s"] >= self.hold_time_s) & (ay >= low) & (ay <= high)
        if fit.sum() < 2:
            return {"understeer_gradient_degpg": math.nan}
        steer_deg = np.degrees(np.abs(channels["road_wheel_angle_rad"][fit]))
        slope = np.polyfit(ay[fit] / GRAVITY_MPS2, steer_deg, 1)[0]
        return {"understeer_gradient_degpg": float(slope)}
