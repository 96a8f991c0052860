"""Power-off reaction in a turn, constant-radius method, after ISO 9816:2018.

A steady circular run (ISO 15037-1, as in ISO 4138) on a circle of ``radius_m`` at the speed
that gives ``initial_lateral_acceleration_mps2``, driven on the path with the throttle holding
the speed, in the gear of clause 8.2 (:meth:`LiftoffManoeuvre.start_gear`). At t0 =
``hold_time_s`` the throttle is released in a step and the steering wheel and the gear are
held (open loop); the test ends ``run_after_release_s`` later. The characteristic values of
Annex B (:func:`power_off_reaction`) are read at tn = t0 + each of ``response_times_s``
(the standard's usual 1 s first) against the state at t0 and against the reference motion,
the car kept on its initial circle at its actual speed. Run from run to run at initial
lateral accelerations from 4 m/s^2 up in steps of at most 1 m/s^2 (clause 8.2;
``conf/experiment/liftoff.yaml``).

Signs (the test's turn direction taken out, so left and right turns read alike): sideslip
angles > 0 when the body points further into the turn than its path (the rear out), the yaw
angle difference > 0 when the car has turned further in than the reference (tuck-in), the path
deviation > 0 outwards (the car runs wide).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import ClassVar, NamedTuple

import numpy as np

from lsd_core.differential import DiffModel
from lsd_core.manoeuvre import Manoeuvre, ManoeuvreModel, Measure
from lsd_core.params import ParameterError, check_fields
from lsd_core.path import Path, circle_path
from lsd_core.units import RPM_PER_RADPS
from lsd_core.vehicle import VehicleConstants, max_power_engine_speed_radps, steady_turn_state

#: ISO 9816:2018 clause 8.2: the engine speed of the initial run at most 80 % of the speed of
#: maximum power.
ENGINE_SPEED_FRACTION_OF_MAX_POWER = 0.8


class PowerOffReaction(NamedTuple):
    """The characteristic values of ISO 9816:2018 Annex B at one time tn after the release
    (SI units; signs as the module docstring)."""

    mean_deceleration_mps2: float  # B.1: a_X,tn, the mean deceleration from t0 to tn
    max_sideslip_rad: float  # B.2: beta_max over the observation period
    max_sideslip_change_rad: float  # B.3: beta_max - beta_0
    sideslip_change_rad: float  # B.4: beta_tn - beta_0
    path_radius_ratio: float  # B.5: R_tn / R_0, the path radius of the centre of gravity
    yaw_angle_difference_rad: float  # B.6: psi_tn - psi_tn,ref
    yaw_velocity_ratio: float  # B.7: psi'_tn / psi'_tn,ref
    path_deviation_m: float  # the lateral deviation from the initial circle, tn against t0


def power_off_reaction(channels: dict[str, np.ndarray], release_time_s: float,
                       response_time_s: float, observation_period_s: float,
                       direction: int) -> PowerOffReaction:
    """ISO 9816:2018 Annex B's characteristic values at tn = t0 + ``response_time_s``.

    t0 = ``release_time_s``. The reference motion is the car kept on its initial circle at
    its actual speed v(t): yaw velocity psi'_ref(t) = psi'_0 v(t) / v_0 (B.7) and yaw angle
    psi_ref(tn) = psi_0 + integral of psi'_ref from t0 to tn (B.6, trapezoidal over the
    samples). The path radius is R = v / chi', chi = psi + beta the course angle (B.5). The
    mean deceleration is (v_0 - v_tn) / (tn - t0) (B.1); beta_max is the largest sideslip
    from t0 to t0 + ``observation_period_s`` (B.2, B.3). ``direction``: +1 a left turn, -1 a
    right one (its sign is taken out of every angle).
    """
    t, speed = channels["time_s"], channels["speed_mps"]
    t0, tn = release_time_s, release_time_s + response_time_s

    def at(values: np.ndarray, time_s: float) -> float:
        return float(np.interp(time_s, t, values))

    # sideslip > 0 with the body pointing into the turn: -direction * beta (ISO 8855 signs)
    sideslip = -direction * channels["sideslip_rad"]
    yaw_rate, heading = channels["yaw_rate_radps"], channels["heading_rad"]
    course_rate = np.gradient(np.unwrap(heading + channels["sideslip_rad"]), t)
    v0, vn = at(speed, t0), at(speed, tn)
    window = (t >= t0) & (t <= t0 + observation_period_s)
    max_sideslip = float(sideslip[window].max())
    inside = (t > t0) & (t < tn)
    ref_t = np.concatenate(([t0], t[inside], [tn]))
    ref_rate = at(yaw_rate, t0) * np.interp(ref_t, t, speed) / v0
    yaw_ref = at(heading, t0) + float(np.sum(0.5 * (ref_rate[1:] + ref_rate[:-1])
                                             * np.diff(ref_t)))
    radius_0, radius_n = v0 / at(course_rate, t0), vn / at(course_rate, tn)
    return PowerOffReaction(
        mean_deceleration_mps2=(v0 - vn) / response_time_s,
        max_sideslip_rad=max_sideslip,
        max_sideslip_change_rad=max_sideslip - at(sideslip, t0),
        sideslip_change_rad=at(sideslip, tn) - at(sideslip, t0),
        path_radius_ratio=radius_n / radius_0,
        yaw_angle_difference_rad=direction * (at(heading, tn) - yaw_ref),
        yaw_velocity_ratio=at(yaw_rate, tn) / ref_rate[-1],
        # the path error is positive to the left: outwards in a right turn
        path_deviation_m=-direction * (at(channels["path_error_m"], tn)
                                       - at(channels["path_error_m"], t0)))


@dataclass(frozen=True)
class LiftoffManoeuvre(Manoeuvre):
    """Lift-off in a steady turn; beyond ``max_path_error_m`` before the release the initial
    circle is not held and the run fails. ``gear_above_rule``: gears above clause 8.2's (1:
    the second run clause 8.2 asks for at the level before a gear change)."""

    radius_m: float
    direction: int
    initial_lateral_acceleration_mps2: float
    gear_above_rule: int
    hold_time_s: float
    response_times_s: tuple[float, ...]
    observation_period_s: float
    run_after_release_s: float
    max_path_error_m: float

    kind: ClassVar[str] = "liftoff"
    description: ClassVar[str] = (
        "lift-off in a turn (ISO 9816): steady on a 40 m circle, throttle released")
    start_speed_key: ClassVar[str] = "manoeuvre.initial_lateral_acceleration_mps2"
    measured: ClassVar[tuple[Measure, ...]] = (
        Measure("initial_lateral_acceleration_mps2", "m/s^2",
                "initial lateral acceleration a_Y,0"),
        Measure("liftoff_gear", "", "gear (clause 8.2)"),
        Measure("liftoff_engine_speed_radps", "rad/s", "engine speed at t0"),
        # Annex B's values, in PowerOffReaction's order (its fields name them)
        *(Measure(f"liftoff_{name}", unit, text) for name, (unit, text) in zip(
            PowerOffReaction._fields, (
                ("m/s^2", "B.1 mean deceleration t0..tn"),
                ("rad", "B.2 max sideslip, observation period"),
                ("rad", "B.3 max sideslip - initial"),
                ("rad", "B.4 sideslip change at tn"),
                ("", "B.5 path radius ratio R_tn / R_0"),
                ("rad", "B.6 yaw angle - reference"),
                ("", "B.7 yaw velocity / reference"),
                ("m", "path deviation at tn (> 0 outwards)")), strict=True)))

    def __post_init__(self) -> None:
        # upper bounds: test-track sizes and durations, and beyond any car's steady limit
        check_fields(self, self.prefix, {
            "radius_m": (0.0, 1000.0, True, False, "m"),
            "initial_lateral_acceleration_mps2": (0.0, 30.0, True, False, "m/s^2"),
            "hold_time_s": (0.0, 60.0, True, False, "s"),
            "observation_period_s": (0.0, 10.0, True, False, "s"),
            "max_path_error_m": (0.0, 100.0, True, False, "m"),
        })
        if self.gear_above_rule not in range(6):
            raise ParameterError(f"{self.prefix}.gear_above_rule", self.gear_above_rule,
                                 "must be a whole number of gears, 0 to 5")
        times = tuple(float(v) for v in self.response_times_s)
        if not times or any(not 0.0 < v <= 10.0 for v in times):
            raise ParameterError(f"{self.prefix}.response_times_s", list(times),
                                 "must be one or more times after the release in (0, 10] s")
        object.__setattr__(self, "response_times_s", times)
        reach = max(*times, self.observation_period_s)
        check_fields(self, self.prefix, {"run_after_release_s": (
            reach, 10.0, False, False,
            "s (at least the longest response time and the observation period)")})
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
            time_limit_s=end_s + 1.0, release_time_s=self.hold_time_s, end_time_s=end_s,
            holds_gear=True)  # clause 8.2's gear, all through the test

    def start_gear(self, car: VehicleConstants, gear: int,
                   engine_speed_radps: Callable[[int], float]) -> int:
        """ISO 9816:2018 clause 8.2: the lowest gear but first whose steady initial run keeps
        the engine at most :data:`ENGINE_SPEED_FRACTION_OF_MAX_POWER` of its maximum-power
        speed, then ``gear_above_rule`` gears higher."""
        limit = ENGINE_SPEED_FRACTION_OF_MAX_POWER * max_power_engine_speed_radps(car)
        top = len(car.overall_ratios) - 1
        rule = next((g for g in range(1, top + 1) if engine_speed_radps(g) <= limit), None)
        if rule is None:
            raise ValueError(f"no gear but first keeps the engine at or below "
                             f"{limit * RPM_PER_RADPS:.0f} rpm, ISO 9816's 80 % of the "
                             "maximum-power speed")
        if rule + self.gear_above_rule > top:
            raise ParameterError(f"{self.prefix}.gear_above_rule", self.gear_above_rule,
                                 f"must be at most {top - rule} here: clause 8.2 chooses gear "
                                 f"{rule + 1} of {top + 1}")
        return rule + self.gear_above_rule

    def start_state(self, car: VehicleConstants, tyre, diff: DiffModel, state: np.ndarray,
                    overall_ratio: float, throttle: float) -> float:
        """Steady running on the circle (:func:`lsd_core.vehicle.steady_turn_state`)."""
        return steady_turn_state(car, tyre, diff, state, self.radius_m, self.direction,
                                 overall_ratio)

    def measures(self, channels: dict[str, np.ndarray]) -> dict[str, float]:
        """The state at t0 (a_Y,0, gear, engine speed) and Annex B's values at the first of
        ``response_times_s``."""
        t0 = self.hold_time_s
        reaction = power_off_reaction(channels, t0, self.response_times_s[0],
                                      self.observation_period_s, self.direction)

        def at(name: str) -> float:
            return float(np.interp(t0, channels["time_s"], channels[name]))

        return {"initial_lateral_acceleration_mps2": abs(at("lateral_acceleration_mps2")),
                "liftoff_gear": at("gear"), "liftoff_engine_speed_radps": at("engine_speed_radps"),
                **{f"liftoff_{name}": value for name, value in reaction._asdict().items()}}
