"""Power-off reaction in a turn, constant-radius method, after ISO 9816:2018.

A steady circular run (ISO 15037-1, as in ISO 4138) on a circle of ``radius_m`` at the speed
that gives ``initial_lateral_acceleration_mps2``, driven on the path with the throttle holding
the speed, in the lowest gear other than first. At t0 = ``hold_time_s`` the throttle is
released in a step and the steering wheel and the gear are held (open loop); the test ends
``run_after_release_s`` later. The reaction is read ``response_time_s`` after the release
(ISO 9816's usual 1 s): the yaw rate over its value at t0, the change of sideslip angle and the
path deviation from the circle. Run from run to run at initial lateral accelerations from
4 m/s^2 up in steps of at most 1 m/s^2 (``conf/experiment/liftoff.yaml``).

Signs (the test's turn direction taken out, so left and right turns read alike):
``liftoff_sideslip_change_rad`` > 0 when the body turns further into the turn than its path
(the rear steps out), ``liftoff_path_deviation_m`` > 0 outwards (the car runs wide).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from lsd_core.differential import DiffModel
from lsd_core.manoeuvre import Manoeuvre, ManoeuvreModel
from lsd_core.params import check_fields
from lsd_core.path import Path, circle_path
from lsd_core.vehicle import VehicleConstants, steady_turn_state


@dataclass(frozen=True)
class LiftoffManoeuvre(Manoeuvre):
    """Lift-off in a steady turn; beyond ``max_path_error_m`` before the release the initial
    circle is not held and the run fails."""

    radius_m: float
    direction: int
    initial_lateral_acceleration_mps2: float
    hold_time_s: float
    response_time_s: float
    run_after_release_s: float
    max_path_error_m: float

    kind: ClassVar[str] = "liftoff"
    start_speed_key: ClassVar[str] = "manoeuvre.initial_lateral_acceleration_mps2"
    measured: ClassVar[tuple[str, ...]] = (
        "initial_lateral_acceleration_mps2", "liftoff_yaw_rate_ratio",
        "liftoff_sideslip_change_rad", "liftoff_path_deviation_m")
    lowest_gear: ClassVar[int] = 1  # ISO 9816: the lowest gear possible, but not first

    def __post_init__(self) -> None:
        # upper bounds: test-track sizes and durations, and beyond any car's steady limit
        check_fields(self, self.prefix, {
            "radius_m": (0.0, 1000.0, True, False, "m"),
            "initial_lateral_acceleration_mps2": (0.0, 30.0, True, False, "m/s^2"),
            "hold_time_s": (0.0, 60.0, True, False, "s"),
            "response_time_s": (0.0, 10.0, True, False, "s"),
            "run_after_release_s": (0.0, 10.0, True, False, "s"),
            "max_path_error_m": (0.0, 100.0, True, False, "m"),
        })
        if self.run_after_release_s < self.response_time_s:
            check_fields(self, self.prefix, {"run_after_release_s": (
                self.response_time_s, 10.0, False, False, "s (at least response_time_s)")})
        self.path()  # checks the direction

    @property
    def speed_mps(self) -> float:
        """The speed of the initial steady run, sqrt(a_y R)."""
        return math.sqrt(self.initial_lateral_acceleration_mps2 * self.radius_m)

    def path(self) -> Path:
        # the circle, long enough for the whole run
        length_m = self.speed_mps * (self.hold_time_s + self.run_after_release_s)
        return circle_path(self.radius_m, self.direction,
                           1.0 + length_m / (2.0 * math.pi * self.radius_m))

    def model(self) -> ManoeuvreModel:
        end_s = self.hold_time_s + self.run_after_release_s
        return ManoeuvreModel(
            start_speed_mps=self.speed_mps, acceleration_request_mps2=0.0, hold_time_s=0.0,
            fail_path_error_m=self.max_path_error_m, end_path_error_m=math.inf,
            speed_shortfall_mps=math.inf, finishes_at_path_end=False,
            time_limit_s=end_s + 1.0, release_time_s=self.hold_time_s, end_time_s=end_s)

    def start_state(self, car: VehicleConstants, tyre, diff: DiffModel, state: np.ndarray,
                    overall_ratio: float, throttle: float) -> float:
        """Steady running on the circle (:func:`lsd_core.vehicle.steady_turn_state`)."""
        return steady_turn_state(car, tyre, diff, state, self.radius_m, self.direction,
                                 overall_ratio)

    def measures(self, channels: dict[str, np.ndarray]) -> dict[str, float]:
        """The ISO 9816 reaction at t0 + ``response_time_s`` against the state at t0."""
        t = channels["time_s"]
        t0, t1 = self.hold_time_s, self.hold_time_s + self.response_time_s

        def at(name: str, time_s: float) -> float:
            return float(np.interp(time_s, t, channels[name]))

        return {
            "initial_lateral_acceleration_mps2": abs(at("lateral_acceleration_mps2", t0)),
            "liftoff_yaw_rate_ratio": at("yaw_rate_radps", t1) / at("yaw_rate_radps", t0),
            # sideslip is negative in a left turn at speed (nose in): more negative = rear out
            "liftoff_sideslip_change_rad": -self.direction * (at("sideslip_rad", t1)
                                                              - at("sideslip_rad", t0)),
            # the path error is positive to the left: outwards in a right turn
            "liftoff_path_deviation_m": -self.direction * (at("path_error_m", t1)
                                                           - at("path_error_m", t0)),
        }
