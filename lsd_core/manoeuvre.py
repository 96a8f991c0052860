"""The paper's manoeuvres: the constant-velocity corner and the skid pan acceleration test.

- Corner ([PAPER] Sec. 4.2): straight, bend, straight at a held target speed; the manoeuvre
  time is the time from the path start to the path end, interpolated at the crossing. Default
  geometry: 60 m straight, 90 degree right-hand bend of 50 m radius, 60 m straight (the path
  length that Table 1's times imply).
- Skid pan ([PAPER] Sec. 4.1): a 30 m radius right-hand circle, first at a steady speed, then
  with a 0.2 g acceleration request (a target speed rising at 0.2 g); the test ends when the
  path error exceeds 0.2 m or the speed can no longer follow the request; the lateral
  acceleration limit is the highest lateral acceleration reached while on the path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import ClassVar

from lsd_core.params import ParameterError, check_fields
from lsd_core.path import Path, circle_path, corner_path
from lsd_core.vehicle import GRAVITY_MPS2

KINDS = ("corner", "skidpan")


_CORNER_FIELDS = ("speed_mps", "entry_length_m", "radius_m", "turn_angle_deg", "exit_length_m",
                  "direction", "max_path_error_m", "time_limit_s")
_SKIDPAN_FIELDS = ("radius_m", "direction", "initial_speed_mps", "hold_time_s",
                   "acceleration_request_g", "path_error_limit_m", "speed_shortfall_mps",
                   "laps", "time_limit_s")


@dataclass(frozen=True)
class ManoeuvreParams:
    """One manoeuvre (angles in degrees). Each kind needs its own fields and no others.

    corner: speed_mps, entry_length_m, radius_m, turn_angle_deg, exit_length_m, direction,
    max_path_error_m (beyond it the run fails), time_limit_s. skidpan: radius_m, direction,
    initial_speed_mps, hold_time_s, acceleration_request_g, path_error_limit_m (passing it
    ends the test), speed_shortfall_mps (a target this far above the speed ends the test),
    laps (circle length), time_limit_s.
    """

    kind: str
    speed_mps: float | None = None
    entry_length_m: float | None = None
    radius_m: float | None = None
    turn_angle_deg: float | None = None
    exit_length_m: float | None = None
    direction: int | None = None
    max_path_error_m: float | None = None
    initial_speed_mps: float | None = None
    hold_time_s: float | None = None
    acceleration_request_g: float | None = None
    path_error_limit_m: float | None = None
    speed_shortfall_mps: float | None = None
    laps: float | None = None
    time_limit_s: float | None = None

    prefix: ClassVar[str] = "manoeuvre"

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ParameterError(f"{self.prefix}.kind", self.kind,
                                 "must be one of " + ", ".join(KINDS))
        needed = _CORNER_FIELDS if self.kind == "corner" else _SKIDPAN_FIELDS
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in needed and value is None:
                raise ParameterError(f"{self.prefix}.{f.name}", value,
                                     f"required for manoeuvre kind {self.kind!r}")
            if f.name not in needed and f.name != "kind" and value is not None:
                raise ParameterError(f"{self.prefix}.{f.name}", value,
                                     f"not a parameter of manoeuvre kind {self.kind!r}")
        # upper bounds: test-track sizes and durations (a run stays bounded in time and memory)
        ranges = {
            "speed_mps": (0.0, 100.0, True, False, "m/s"),
            "entry_length_m": (0.0, 10000.0, True, False, "m"),
            "radius_m": (0.0, 10000.0, True, False, "m"),
            "turn_angle_deg": (0.0, 360.0, True, False, "degrees"),
            "exit_length_m": (0.0, 10000.0, True, False, "m"),
            "max_path_error_m": (0.0, 100.0, True, False, "m"),
            "initial_speed_mps": (0.0, 100.0, True, False, "m/s"),
            "hold_time_s": (0.0, 600.0, False, False, "s"),
            "acceleration_request_g": (0.0, 2.0, True, False, "g"),
            "path_error_limit_m": (0.0, 100.0, True, False, "m"),
            "speed_shortfall_mps": (0.0, 100.0, True, False, "m/s"),
            "laps": (0.0, 1000.0, True, False, ""),
            "time_limit_s": (0.0, 3600.0, True, False, "s"),
        }
        check_fields(self, self.prefix, {k: v for k, v in ranges.items() if k in needed})
        if self.direction not in (-1, 1):
            raise ParameterError(f"{self.prefix}.direction", self.direction,
                                 "must be 1 (left) or -1 (right)")

    @property
    def is_corner(self) -> bool:
        return self.kind == "corner"

    def path(self) -> Path:
        """The racing line of this manoeuvre."""
        if self.is_corner:
            return corner_path(self.entry_length_m, self.radius_m,
                               math.radians(self.turn_angle_deg), self.exit_length_m,
                               self.direction)
        return circle_path(self.radius_m, self.direction, self.laps)

    @property
    def start_speed_mps(self) -> float:
        return self.speed_mps if self.is_corner else self.initial_speed_mps

    @property
    def end_conditions(self) -> tuple[float, float, float, float]:
        """(hold time s, failing path error m, test-ending path error m, speed shortfall m/s).

        inf where a condition does not apply to this kind.
        """
        if self.is_corner:
            return 0.0, self.max_path_error_m, math.inf, math.inf
        return self.hold_time_s, math.inf, self.path_error_limit_m, self.speed_shortfall_mps

    @property
    def acceleration_request_mps2(self) -> float:
        """Rate of rise of the target speed after the hold (0 for the corner)."""
        return 0.0 if self.is_corner else self.acceleration_request_g * GRAVITY_MPS2
