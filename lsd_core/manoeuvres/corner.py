"""Constant-velocity corner ([PAPER] Sec. 4.2): straight, bend, straight at a held speed.

The manoeuvre time is the time from the path start to the path end, interpolated at the
crossing. Default geometry (conf/manoeuvre/corner.yaml): 60 m straight, 90 degree right-hand
bend of 50 m radius, 60 m straight (the path length that Table 1's times imply).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from lsd_core.manoeuvre import Manoeuvre, ManoeuvreModel
from lsd_core.params import check_fields
from lsd_core.path import Path, corner_path


@dataclass(frozen=True)
class CornerManoeuvre(Manoeuvre):
    """The corner (angles in degrees); beyond ``max_path_error_m`` off the line the run fails."""

    speed_mps: float
    entry_length_m: float
    radius_m: float
    turn_angle_deg: float
    exit_length_m: float
    direction: int
    max_path_error_m: float
    time_limit_s: float

    kind: ClassVar[str] = "corner"
    description: ClassVar[str] = (
        "the paper's constant-velocity corner: a straight, a 50 m radius bend and a straight "
        "at a held speed; the manoeuvre time is start to end of the path")
    start_speed_key: ClassVar[str] = "manoeuvre.speed_mps"

    def __post_init__(self) -> None:
        # upper bounds: test-track sizes and durations (a run stays bounded in time and memory)
        check_fields(self, self.prefix, {
            "speed_mps": (0.0, 100.0, True, False, "m/s"),
            "entry_length_m": (0.0, 10000.0, True, False, "m"),
            "radius_m": (0.0, 10000.0, True, False, "m"),
            "turn_angle_deg": (0.0, 360.0, True, False, "degrees"),
            "exit_length_m": (0.0, 10000.0, True, False, "m"),
            "max_path_error_m": (0.0, 100.0, True, False, "m"),
            "time_limit_s": (0.0, 3600.0, True, False, "s"),
        })
        self.path()  # checks the direction

    def path(self) -> Path:
        return corner_path(self.entry_length_m, self.radius_m, math.radians(self.turn_angle_deg),
                           self.exit_length_m, self.direction)

    def model(self) -> ManoeuvreModel:
        return ManoeuvreModel(
            start_speed_mps=self.speed_mps, acceleration_request_mps2=0.0, hold_time_s=0.0,
            fail_path_error_m=self.max_path_error_m, end_path_error_m=math.inf,
            speed_shortfall_mps=math.inf, finishes_at_path_end=True,
            time_limit_s=self.time_limit_s, release_time_s=math.inf, end_time_s=math.inf)
