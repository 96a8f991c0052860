"""The manoeuvre interface: a path, a start, the driver's targets and a stop rule.

The manoeuvres themselves (the paper's corner and skid pan) live one per module in
:mod:`lsd_core.manoeuvres`, which is their registry. The compiled loop reads a manoeuvre as a
:class:`ManoeuvreModel` record; the start state comes from the vehicle model's steady states.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import ClassVar, NamedTuple

import numpy as np

from lsd_core.differential import DiffModel
from lsd_core.path import Path, straight_path
from lsd_core.vehicle import VehicleConstants


class Measure(NamedTuple):
    """A number a manoeuvre measures: its :class:`lsd_core.simulate.Summary` field, SI unit
    and what it is (the report's label, with its standard's clause where it has one)."""

    name: str
    unit: str
    description: str


#: The numbers of :func:`lane_corrections`.
LANE_CORRECTIONS = (
    Measure("max_steer_correction_rad", "rad", "largest road wheel angle the driver needs"),
    Measure("max_yaw_rate_radps", "rad/s", "largest yaw rate"))


def lane_corrections(channels: dict[str, np.ndarray]) -> dict[str, float]:
    """On a straight lane, the largest road wheel angle the driver needs (every degree a
    correction) and the largest yaw rate (:data:`LANE_CORRECTIONS`)."""
    return {"max_steer_correction_rad": float(np.abs(channels["road_wheel_angle_rad"]).max()),
            "max_yaw_rate_radps": float(np.abs(channels["yaw_rate_radps"]).max())}


#: No speed table: the target speed follows the time rule.
NO_TABLE = np.empty(0)


class ManoeuvreModel(NamedTuple):
    """What the compiled loop reads of a manoeuvre: the target speed and the stop rule.

    Target speed: ``start_speed_mps`` until ``hold_time_s``, then rising at
    ``acceleration_request_mps2``. After the hold, a path error beyond ``end_path_error_m`` or
    a speed ``speed_shortfall_mps`` behind the target ends the test (status ok); a path error
    beyond ``fail_path_error_m`` (before any release) fails the run. Reaching the path end
    finishes the run when ``finishes_at_path_end`` (a timed manoeuvre), else fails it. From
    ``release_time_s`` on the throttle is closed and the steering and gear are held (open
    loop); ``end_time_s`` ends the test (status ok), and so does a speed below
    ``end_speed_mps``. ``holds_gear``: the start's gear is kept all through the test (the
    driver does not shift); ``brakes``: the driver brakes to the target speed (the paper's
    manoeuvres only drive). A speed table (``speed_table_s_m``, ``speed_table_mps``: target
    speeds along the path) replaces the time rule where it has points: the target is the
    table's speed ``speed_preview_s`` of travel ahead of the car (a driver looks ahead to the
    braking point). Track edges (``edge_table_s_m``, ``left_room_m``, ``right_room_m``: the
    room from the path sideways to each edge along it) fail a run that takes an axle's two
    wheels beyond the same edge. inf (0 for the end speed) where a rule does not apply. The
    lateral acceleration limit is reported by the tests that end at one (a finite
    ``end_path_error_m``).
    """

    start_speed_mps: float
    acceleration_request_mps2: float
    hold_time_s: float
    fail_path_error_m: float
    end_path_error_m: float
    speed_shortfall_mps: float
    finishes_at_path_end: bool
    time_limit_s: float
    release_time_s: float
    end_time_s: float
    holds_gear: bool = False
    brakes: bool = False
    end_speed_mps: float = 0.0
    speed_table_s_m: np.ndarray = NO_TABLE
    speed_table_mps: np.ndarray = NO_TABLE
    speed_preview_s: float = 0.0
    edge_table_s_m: np.ndarray = NO_TABLE
    left_room_m: np.ndarray = NO_TABLE
    right_room_m: np.ndarray = NO_TABLE


@dataclass(frozen=True)
class Manoeuvre:
    """The interface of a manoeuvre (one subclass per module of :mod:`lsd_core.manoeuvres`).

    A timed manoeuvre (``finishes_at_path_end``) reports its manoeuvre time; the others report
    the lateral acceleration limit reached after the hold.
    """

    kind: ClassVar[str]
    #: what the manoeuvre is, in a line (the report's list of manoeuvres)
    description: ClassVar[str]
    prefix: ClassVar[str] = "manoeuvre"
    #: the config key that sets the start speed, named in errors about it
    start_speed_key: ClassVar[str]
    #: the fields that name data files (the pipeline resolves them from conf/track/)
    files: ClassVar[tuple[str, ...]] = ()
    #: the numbers :meth:`measures` sets (each a :class:`lsd_core.simulate.Summary` field)
    measured: ClassVar[tuple[Measure, ...]] = ()

    def path(self) -> Path:
        """The racing line."""
        raise NotImplementedError

    def model(self) -> ManoeuvreModel:
        """The kernel record of this manoeuvre."""
        raise NotImplementedError

    def model_for(self, car: VehicleConstants, tyre) -> ManoeuvreModel:
        """The kernel record for this car and tyre (:class:`lsd_core.tyre.MagicFormula`): a
        manoeuvre whose targets come from the car's limits (a lap's speed profile) sets them
        here; :meth:`model` by default."""
        return self.model()

    @property
    def start_speed_mps(self) -> float:
        return self.model().start_speed_mps

    @property
    def start_value(self) -> float:
        """The value of :attr:`start_speed_key` (for errors about the start)."""
        return getattr(self, self.start_speed_key.rpartition(".")[2])

    def road_friction_scale(self) -> tuple[float, float, float, float]:
        """The road's friction under each wheel (FL FR RL RR) over the tyre file's."""
        return (1.0, 1.0, 1.0, 1.0)

    def where(self, s_m: float) -> str:
        """A distance along the path in this test's terms (an end reason's where)."""
        return f"{s_m:,.0f} m along the path"

    def measures(self, channels: dict[str, np.ndarray]) -> dict[str, float]:
        """This test's own summary numbers (:class:`lsd_core.simulate.Summary` fields) from
        the run's time series; none by default."""
        return {}

    def start_gear(self, car: VehicleConstants, gear: int,
                   engine_speed_radps: Callable[[int], float]) -> int:
        """The gear (index, 0 = first) of the start, given ``gear``, the lowest below the
        upshift speed, and ``engine_speed_radps(g)``, the engine speed of the steady start in
        gear g; ``gear`` by default. A ValueError where the test's rule finds no gear."""
        return gear

    def start_state(self, car: VehicleConstants, tyre, diff: DiffModel, state: np.ndarray,
                    overall_ratio: float, throttle: float) -> float:
        """Turn the steady straight-running ``state`` (held by ``throttle``) into this
        manoeuvre's steady start, in place, and return the throttle that holds it; the
        default starts on the straight."""
        return throttle


class StraightLane(Manoeuvre):
    """A manoeuvre on a straight lane of ``length_m`` whose left wheels run on
    ``low_friction_scale`` of the tyre file's friction, the right on its own (a wet or icy
    strip against dry asphalt; 1: uniform): its subclasses have both fields."""

    length_m: float
    low_friction_scale: float

    def path(self) -> Path:
        return straight_path(self.length_m)

    def road_friction_scale(self) -> tuple[float, float, float, float]:
        low = self.low_friction_scale
        return (low, 1.0, low, 1.0)
