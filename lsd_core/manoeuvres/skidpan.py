"""Skid pan acceleration test ([PAPER] Sec. 4.1).

A circle (the paper's: 30 m radius, right-hand), first at a steady speed, then with an
acceleration request (a target speed rising at 0.2 g); the test ends when the path error
exceeds its limit (the paper's 0.2 m) or the speed can no longer follow the request; the
lateral acceleration limit is the highest the car sustains while on the path, its mean over
0.1 s (:data:`lsd_core.simulate.LIMIT_WINDOW_S`). The
lock point is the lateral acceleration at which a locking differential first holds the front
wheels together once the acceleration request has begun ([PAPER] Sec. 4.1: the plate and VCP
differentials lock at about 12 m/s^2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from lsd_core.differential import DiffModel
from lsd_core.manoeuvre import Manoeuvre, ManoeuvreModel, Measure
from lsd_core.params import check_fields
from lsd_core.path import Path, circle_path
from lsd_core.units import GRAVITY_MPS2
from lsd_core.vehicle import VehicleConstants, steady_turn_state


@dataclass(frozen=True)
class SkidpanManoeuvre(Manoeuvre):
    """The skid pan: ``path_error_limit_m`` and ``speed_shortfall_mps`` end the test (ok);
    ``laps`` sets the circle length available."""

    radius_m: float
    direction: int
    initial_speed_mps: float
    hold_time_s: float
    acceleration_request_g: float
    path_error_limit_m: float
    speed_shortfall_mps: float
    laps: float
    time_limit_s: float

    kind: ClassVar[str] = "skidpan"
    description: ClassVar[str] = (
        "the paper's 30 m skid pan: steady, then a 0.2 g speed-up request until the path "
        "error limit; the limit is the highest lateral acceleration held over 0.1 s")
    start_speed_key: ClassVar[str] = "manoeuvre.initial_speed_mps"
    measured: ClassVar[tuple[Measure, ...]] = (Measure(
        "lock_lateral_acceleration_mps2", "m/s^2",
        "lock point: lateral acceleration at which the slipping front wheels lock together"),)

    def __post_init__(self) -> None:
        # upper bounds: test-track sizes and durations (a run stays bounded in time and memory)
        check_fields(self, self.prefix, {
            "radius_m": (0.0, 10000.0, True, False, "m"),
            "initial_speed_mps": (0.0, 100.0, True, False, "m/s"),
            "hold_time_s": (0.0, 600.0, False, False, "s"),
            "acceleration_request_g": (0.0, 2.0, True, False, "g"),
            "path_error_limit_m": (0.0, 100.0, True, False, "m"),
            "speed_shortfall_mps": (0.0, 100.0, True, False, "m/s"),
            "laps": (0.0, 1000.0, True, False, ""),
            "time_limit_s": (0.0, 3600.0, True, False, "s"),
        })
        self.path()  # checks the direction

    def path(self) -> Path:
        return circle_path(self.radius_m, self.direction, self.laps)

    def model(self) -> ManoeuvreModel:
        return ManoeuvreModel(
            start_speed_mps=self.initial_speed_mps,
            acceleration_request_mps2=self.acceleration_request_g * GRAVITY_MPS2,
            hold_time_s=self.hold_time_s, fail_path_error_m=math.inf,
            end_path_error_m=self.path_error_limit_m,
            speed_shortfall_mps=self.speed_shortfall_mps, finishes_at_path_end=False,
            time_limit_s=self.time_limit_s, release_time_s=math.inf, end_time_s=math.inf)

    def start_state(self, car: VehicleConstants, tyre, diff: DiffModel, state: np.ndarray,
                    overall_ratio: float, throttle: float) -> float:
        """Steady running on the circle (:func:`lsd_core.vehicle.steady_turn_state`)."""
        return steady_turn_state(car, tyre, diff, state, self.radius_m, self.direction,
                                 overall_ratio)

    def measures(self, channels: dict[str, np.ndarray]) -> dict[str, float]:
        """The lock point: |a_y| at the first logged sample after the hold at which the front
        wheels, slipping before, are locked together (NaN for a differential that never
        locks there, and for a spool, which never slips)."""
        after = channels["time_s"] >= self.hold_time_s
        locked = channels["diff_locked"] > 0.5
        slipped = np.cumsum(after & ~locked) > 0  # a slipping sample after the hold came first
        locking = after & locked & slipped
        if not locking.any():
            return {"lock_lateral_acceleration_mps2": math.nan}
        first = int(np.argmax(locking))
        return {"lock_lateral_acceleration_mps2":
                float(abs(channels["lateral_acceleration_mps2"][first]))}
