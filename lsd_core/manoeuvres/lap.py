"""A flying lap of a closed circuit on its race line, at the car's quasi-steady speed profile.

The circuit is read from a track file and a race line file in the TUM racetrack database's
format (:mod:`lsd_core.track`); the path is the race line unrolled with a run-in before the
line (the lap's first sample) and a run-out after it. The target speed is the quasi-steady
speed profile of this car and tyre round the lap (:mod:`lsd_core.speed_profile`: the
envelope of its own model, the forward and backward passes of Brayshaw and Harrison 2005), read
``speed_preview_s`` of travel ahead of the car; the driver follows it with throttle and
brakes (:mod:`lsd_core.driver`), its gears shifting at the shift speeds. The start is steady
running at the profile's speed at the run-in's start.

Measured: the lap time, line to line (each crossing interpolated in the logged distance),
the sector times (sectors ending at ``sector_ends`` of the lap's length, and at the line),
the lap's least and greatest speed, and the tyres' and brakes' work over the lap; and, so
the time series can be read against the lap, its length and the line's distance along the
path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property, lru_cache
from typing import ClassVar

import numpy as np

from lsd_core.differential import DiffModel
from lsd_core.manoeuvre import Manoeuvre, ManoeuvreModel, Measure
from lsd_core.params import ParameterError, check_fields
from lsd_core.path import Path
from lsd_core.speed_profile import Envelope, envelope, speed_profile
from lsd_core.track import Circuit, lap_path, read_circuit
from lsd_core.tyre import MagicFormula
from lsd_core.vehicle import PSI, VehicleConstants, X, Y

#: The envelope's speed grid (m/s): fine enough that the profile moves by under 1 ms a lap
ENVELOPE_STEP_MPS = 1.0
WHEELS = ("fl", "fr", "rl", "rr")


@lru_cache(maxsize=4)
def car_envelope(car: VehicleConstants, tyre: MagicFormula) -> Envelope:
    """The car's envelope from rest to its top speed in top gear at the rev limit, computed
    once per car and tyre in a process (the laps of a sweep over differentials share it)."""
    top_mps = car.engine_speed_radps[-1] / car.overall_ratios[-1] * car.wheel_radius_m
    return envelope(car, tyre, top_mps, ENVELOPE_STEP_MPS)


def crossing_times_s(distance_m: np.ndarray, time_s: np.ndarray,
                     at_m: np.ndarray) -> np.ndarray:
    """The times the logged distance first reaches each of ``at_m`` (linear between rows; the
    distance taken as its running maximum, so a projection's jitter cannot cross twice)."""
    return np.interp(at_m, np.maximum.accumulate(distance_m), time_s)


@dataclass(frozen=True)
class LapManoeuvre(Manoeuvre):
    """A flying lap; beyond ``max_path_error_m`` off the race line, or an axle's two wheels
    beyond a track edge, the run fails."""

    track_csv: str
    race_line_csv: str
    run_in_m: float
    run_out_m: float
    search_m: float
    sector_ends: tuple[float, float]
    speed_preview_s: float
    max_path_error_m: float
    time_limit_s: float

    kind: ClassVar[str] = "lap"
    description: ClassVar[str] = (
        "a flying lap of a circuit on its race line at the car's quasi-steady speed profile, "
        "with brakes and gears; timed line to line, with sector times")
    start_speed_key: ClassVar[str] = "manoeuvre.run_in_m"
    files: ClassVar[tuple[str, ...]] = ("track_csv", "race_line_csv")
    measured: ClassVar[tuple[Measure, ...]] = (
        Measure("lap_time_s", "s", "lap time, line to line"),
        *(Measure(f"sector_{k}_time_s", "s", f"sector {k} time") for k in (1, 2, 3)),
        Measure("lap_min_speed_mps", "m/s", "least speed on the lap"),
        Measure("lap_max_speed_mps", "m/s", "greatest speed on the lap"),
        Measure("lap_tyre_work_j", "J", "the four tyres' frictional work over the lap"),
        Measure("lap_brake_work_j", "J", "the brakes' work over the lap"),
        Measure("lap_length_m", "m", "the lap's length on the race line"),
        Measure("lap_line_distance_m", "m", "the line's distance along the path (the run-in)"))

    def __post_init__(self) -> None:
        # upper bounds: a circuit's size, a driver's look-ahead, a run's duration
        check_fields(self, self.prefix, {
            "run_in_m": (0.0, 5000.0, True, False, "m"),
            "run_out_m": (0.0, 5000.0, True, False, "m"),
            "search_m": (0.0, 1000.0, True, False, "m"),
            "speed_preview_s": (0.0, 5.0, False, False, "s"),
            "max_path_error_m": (0.0, 100.0, True, False, "m"),
            "time_limit_s": (0.0, 3600.0, True, False, "s"),
        })
        ends = tuple(float(f) for f in self.sector_ends)
        if len(ends) != 2 or not 0.0 < ends[0] < ends[1] < 1.0:
            raise ParameterError(f"{self.prefix}.sector_ends", list(ends),
                                 "must be two fractions of the lap, 0 < first < second < 1")
        object.__setattr__(self, "sector_ends", ends)

    @cached_property
    def circuit(self) -> Circuit:
        return read_circuit(self.track_csv, self.race_line_csv)

    @cached_property
    def _unrolled(self) -> tuple[Path, float]:
        try:
            return lap_path(self.circuit, self.run_in_m, self.run_out_m, self.search_m)
        except ValueError as err:
            raise ParameterError(f"{self.prefix}.run_in_m", self.run_in_m, str(err)) from None

    def path(self) -> Path:
        return self._unrolled[0]

    @property
    def line_m(self) -> float:
        """The line's distance along the path."""
        return self._unrolled[1]

    def model(self) -> ManoeuvreModel:
        """The lap's rules; its start speed and speed table come from the car
        (:meth:`model_for`)."""
        return ManoeuvreModel(
            start_speed_mps=math.nan, acceleration_request_mps2=0.0, hold_time_s=0.0,
            fail_path_error_m=self.max_path_error_m, end_path_error_m=math.inf,
            speed_shortfall_mps=math.inf, finishes_at_path_end=True,
            time_limit_s=self.time_limit_s, release_time_s=math.inf, end_time_s=math.inf,
            brakes=True, speed_preview_s=self.speed_preview_s)

    def model_for(self, car: VehicleConstants, tyre) -> ManoeuvreModel:
        return _lap_model(self, car, tyre)

    def build_model(self, car: VehicleConstants, tyre) -> ManoeuvreModel:
        """The lap's rules with the speed table of the car's profile and the track edges along
        the path (:meth:`model_for` reuses it for the same lap, car and tyre)."""
        circuit, path = self.circuit, self.path()
        speed = speed_profile(car_envelope(car, tyre), circuit.curvature_1pm, circuit.length_m)
        # each of the path's arcs is one of the circuit's, the run-in's the lap's last ones
        before = int(np.searchsorted(path.s0_m, self.line_m))
        arc = (np.arange(path.s0_m.size) - before) % circuit.length_m.size
        table_s = np.append(path.s0_m, path.total_length_m)
        table_v = np.append(speed[arc], speed[(arc[-1] + 1) % circuit.length_m.size])
        # the edges' room at the samples: the arcs that start at one (every other)
        at_sample = arc % 2 == 0
        sample = np.append(arc[at_sample] // 2, (arc[-1] + 1) // 2 % circuit.sample_s_m.size)
        return self.model()._replace(
            start_speed_mps=float(table_v[0]), speed_table_s_m=table_s, speed_table_mps=table_v,
            edge_table_s_m=np.append(path.s0_m[at_sample], path.total_length_m),
            left_room_m=circuit.left_room_m[sample], right_room_m=circuit.right_room_m[sample])

    def where(self, s_m: float) -> str:
        """The lap's distance from the line."""
        lap = (s_m - self.line_m) % self.circuit.lap_length_m
        return f"{lap:,.0f} m round the lap"

    def start_state(self, car: VehicleConstants, tyre, diff: DiffModel, state: np.ndarray,
                    overall_ratio: float, throttle: float) -> float:
        """Straight running at the run-in's start, on the path's start pose."""
        path = self.path()
        state[X], state[Y], state[PSI] = path.x0_m[0], path.y0_m[0], path.heading0_rad[0]
        return throttle

    def measures(self, channels: dict[str, np.ndarray]) -> dict[str, float]:
        length = self.circuit.lap_length_m
        marks = self.line_m + length * np.array([0.0, *self.sector_ends, 1.0])
        time, distance = channels["time_s"], channels["distance_m"]
        at = crossing_times_s(distance, time, marks)
        on_lap = (distance >= marks[0]) & (distance <= marks[-1])

        def over_lap(name: str) -> float:
            return float(np.interp(at[-1], time, channels[name])
                         - np.interp(at[0], time, channels[name]))

        return {"lap_time_s": float(at[-1] - at[0]),
                **{f"sector_{k + 1}_time_s": float(at[k + 1] - at[k]) for k in range(3)},
                "lap_min_speed_mps": float(channels["speed_mps"][on_lap].min()),
                "lap_max_speed_mps": float(channels["speed_mps"][on_lap].max()),
                "lap_tyre_work_j": sum(over_lap(f"tyre_work_{w}_j") for w in WHEELS),
                "lap_brake_work_j": over_lap("brake_work_j"),
                "lap_length_m": length, "lap_line_distance_m": self.line_m}


@lru_cache(maxsize=8)
def _lap_model(lap: LapManoeuvre, car: VehicleConstants, tyre: MagicFormula) -> ManoeuvreModel:
    """:meth:`LapManoeuvre.build_model`, once per lap, car and tyre in a process (the laps of a
    sweep over differentials share the profile as they share the envelope)."""
    return lap.build_model(car, tyre)
