"""Steady-state circular driving, constant-radius method with a continuous slow speed increase,
after ISO 4138:2021 (Method 1).

The skid pan's circle and end rules (:mod:`lsd_core.manoeuvres.skidpan`) with a speed request
slow enough to be quasi-steady (0.1 m/s^2 by default: the lateral acceleration rises by well
under ISO 4138's 0.5 m/s^2 per data point over the time the car takes to settle). The steady
state results (ISO 4138, constant radius; vocabulary of ISO 8855) are least-squares lines
against lateral acceleration over ``linear_range_mps2``, with the signs of a left turn
(:func:`steady_state_gradients`); the lateral acceleration limit is the skid pan's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, NamedTuple

import numpy as np

from lsd_core.manoeuvre import Measure
from lsd_core.manoeuvres.skidpan import SkidpanManoeuvre
from lsd_core.params import ParameterError
from lsd_core.units import GRAVITY_MPS2


class SteadyStateGradients(NamedTuple):
    """ISO 4138's steady-state values from the linear range (NaN where they do not apply)."""

    understeer_gradient_degpg: float  # d(delta)/d(a_y), road wheel angle
    sideslip_gradient_degpg: float  # d(beta)/d(a_y), < 0: the nose turns in as a_y rises
    roll_gradient_degpg: float  # d(phi)/d(a_y), > 0: the body rolls out of the turn
    characteristic_speed_mps: float  # an understeering car's: sqrt(delta_0 R / K)
    critical_speed_mps: float  # an oversteering car's: sqrt(-delta_0 R / K)


def steady_state_gradients(channels: dict[str, np.ndarray], radius_m: float, direction: int,
                           after_s: float, linear_range_mps2: tuple[float, float]
                           ) -> SteadyStateGradients:
    """ISO 4138:2021 constant-radius steady-state values from a quasi-steady run.

    Over the samples after ``after_s`` with |a_y| in ``linear_range_mps2``, least-squares
    lines against a_y (in g) of the road wheel angle delta (the understeer gradient K, the
    constant-radius method's steer angle gradient less the zero Ackermann gradient), the body
    sideslip beta and the roll angle phi, each in deg/g with a left turn's signs (ISO 8855;
    ``direction`` -1, a right turn, is mirrored). The line's intercept delta_0 is the
    Ackermann steer L / R, so the characteristic speed, at which delta is twice delta_0, is
    v_ch = sqrt(delta_0 R / K) for K > 0 and the critical speed, at which the steer needed
    falls to zero, v_crit = sqrt(-delta_0 R / K) for K < 0 (ISO 8855, from the linear
    single-track model delta = L / R + K a_y).
    """
    ay = np.abs(channels["lateral_acceleration_mps2"])
    low, high = linear_range_mps2
    fit = (channels["time_s"] >= after_s) & (ay >= low) & (ay <= high)
    if fit.sum() < 2:
        return SteadyStateGradients(*([math.nan] * 5))
    ay_g = ay[fit] / GRAVITY_MPS2

    def line(name: str) -> tuple[float, float]:
        slope, intercept = np.polyfit(ay_g, np.degrees(direction * channels[name][fit]), 1)
        return float(slope), float(intercept)

    understeer, steer_0 = line("road_wheel_angle_rad")
    # K in rad per m/s^2 and delta_0 in rad: v^2 = delta_0 R / |K|
    speed = math.sqrt(abs(steer_0 * radius_m / understeer) * GRAVITY_MPS2) \
        if understeer != 0.0 else math.inf
    return SteadyStateGradients(
        understeer_gradient_degpg=understeer,
        sideslip_gradient_degpg=line("sideslip_rad")[0],
        roll_gradient_degpg=line("roll_rad")[0],
        characteristic_speed_mps=speed if understeer > 0.0 else math.nan,
        critical_speed_mps=speed if understeer < 0.0 else math.nan)


@dataclass(frozen=True)
class SteadyCircleManoeuvre(SkidpanManoeuvre):
    """The quasi-steady circle; ``linear_range_mps2`` = [low, high] lateral acceleration of
    the understeer gradient's fit."""

    linear_range_mps2: tuple[float, float]

    kind: ClassVar[str] = "steady_circle"
    description: ClassVar[str] = (
        "steady-state circular driving (ISO 4138): a slow speed ramp on a 40 m circle, the "
        "understeer gradient from the steer")
    measured: ClassVar[tuple[Measure, ...]] = tuple(  # SteadyStateGradients' fields name them
        Measure(name, unit, text) for name, (unit, text) in zip(SteadyStateGradients._fields, (
            ("deg/g", "understeer gradient K"), ("deg/g", "sideslip gradient"),
            ("deg/g", "roll gradient"), ("m/s", "characteristic speed (K > 0)"),
            ("m/s", "critical speed (K < 0)")), strict=True))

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
        """ISO 4138's steady-state values over the linear range
        (:func:`steady_state_gradients`)."""
        return steady_state_gradients(channels, self.radius_m, self.direction,
                                      self.hold_time_s, self.linear_range_mps2)._asdict()
