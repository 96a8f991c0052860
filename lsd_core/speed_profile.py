"""Quasi-steady speed profile of a lap: the car's acceleration envelope at each speed, and the
fastest speed along a closed race line that stays inside it.

Quasi-steady-state lap simulation (Brayshaw and Harrison, "A quasi steady state approach to
race car lap simulation in order to understand the effects of racing line and centre of
gravity location", Proc. IMechE Part D 219 (2005) 725-739; Heilmeier, Geisslinger and Betz,
"A quasi-steady-state lap time simulation for electrified race cars", EVER 2019): at each
point the speed the curvature allows at the car's lateral limit; a forward pass that
accelerates within the drive envelope and a backward pass that brakes within the brake
envelope, each sharing the tyres' grip with the cornering on a friction ellipse.

The envelope is this car's and this tyre's: the wheel loads of the car model
(:func:`lsd_core.vehicle.wheel_loads_n`: aerodynamic downforce, longitudinal and lateral load
transfer, an inner wheel's lift) at the steady roll angle, each tyre at its pure-slip peak
friction at its load (:meth:`lsd_core.tyre.MagicFormula.peak_friction`) on its road. Cornering:
each axle gives at most its two tyres' peak side force, and in a steady turn the front axle
carries b/L of the car's side force and the rear a/L.

Drive: the front (driven) tyres' peak drive force less drag and rolling resistance over the
car's mass, or the engine's full-load force less them over the mass with the rotating parts in
the best gear (wheels and engine, Gillespie's mass factor), whichever is less. Braking: the
brake force split as the car's brakes split their torque (its brake balance), and on an axle
equally between its two wheels (one brake pressure per axle, no ABS), plus drag and rolling
resistance. In a turn each tyre keeps for braking what its axle's side force leaves it on its
friction ellipse (each tyre of an axle at the same fraction of its peak side force), and the
inner wheels, lighter, reach their peak first: the driver brakes to the peak of the first wheel
that carries its share of its axle's load (``JUDGED_LOAD_SHARE``, the driver's threshold
braking, :mod:`lsd_core.driver`), while a wheel lighter than that (an inner rear in the air)
gives what it can. The braking limit is tabled against speed and the used fraction of the
lateral limit (``LATERAL_FRACTIONS``).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from lsd_core.compiled import jit
from lsd_core.driver import judges_wheel
from lsd_core.tyre import MagicFormula, peak_friction_scalar
from lsd_core.vehicle import (
    AXF,
    AYF,
    GRAVITY_MPS2,
    N_STATE,
    PHI,
    VX,
    VehicleConstants,
    aero_drag_n,
    case_torque_nm,
    engine_torque_nm,
    equivalent_mass_kg,
    front_brake_share,
    rolling_resistance_force_n,
    static_loads_n,
    steady_roll_angle_or_nan,
    wheel_loads_n,
)

#: The braking envelope's grid of cornering: fractions of the lateral limit at each speed
LATERAL_FRACTIONS = np.linspace(0.0, 1.0, 11)
#: Bisections of each limit (the loads depend on the acceleration they allow): forty halve
#: 49 m/s^2 to 5e-11 m/s^2.
ITERATIONS = 40


class Envelope(NamedTuple):
    """The car's limits on a grid of speeds (m/s): the lateral acceleration of a steady turn,
    the forward acceleration on full drive, straight, and the deceleration on full braking at
    each of ``LATERAL_FRACTIONS`` of the lateral limit (a row a speed; m/s^2, each >= 0)."""

    speed_mps: np.ndarray
    lateral_mps2: np.ndarray
    drive_mps2: np.ndarray
    brake_mps2: np.ndarray

    def lateral_at(self, speed_mps):
        return np.interp(speed_mps, self.speed_mps, self.lateral_mps2)

    def drive_at(self, speed_mps, lateral_mps2):
        """Forward acceleration with ``lateral_mps2`` of cornering: the grip-limited part on
        the friction ellipse (Heilmeier et al. 2019, Eq. 3)."""
        used = np.abs(lateral_mps2) / self.lateral_at(speed_mps)
        return np.interp(speed_mps, self.speed_mps, self.drive_mps2) * np.sqrt(
            np.clip(1.0 - used * used, 0.0, 1.0))

    def brake_at(self, speed_mps, lateral_mps2):
        """Deceleration on full braking with ``lateral_mps2`` of cornering: the table
        interpolated linearly in speed and in the used fraction of the lateral limit."""
        speed = np.asarray(speed_mps, dtype=float)
        used = np.clip(np.abs(lateral_mps2) / self.lateral_at(speed), 0.0, 1.0)
        top = len(self.speed_mps) - 2
        i = np.clip(np.searchsorted(self.speed_mps, speed) - 1, 0, top)
        w = np.clip((speed - self.speed_mps[i]) / (self.speed_mps[i + 1] - self.speed_mps[i]),
                    0.0, 1.0)
        place = used * (len(LATERAL_FRACTIONS) - 1)
        j = np.minimum(place.astype(int), len(LATERAL_FRACTIONS) - 2)
        t = place - j
        table = self.brake_mps2
        at_speed = [table[i, k] * (1.0 - w) + table[i + 1, k] * w for k in (j, j + 1)]
        return at_speed[0] * (1.0 - t) + at_speed[1] * t


def steady_wheel_loads_n(car: VehicleConstants, speed_mps: float, ax_mps2: float,
                 ay_mps2: float) -> np.ndarray:
    """The car model's four wheel loads (N, FL FR RL RR) in a steady state; a ValueError where
    the car would stand on two wheels."""
    loads = np.empty(4)
    if not _steady_loads(car, speed_mps, ax_mps2, ay_mps2, loads):
        raise ValueError("no steady state: the car would stand on two wheels")
    return loads


@jit
def _steady_loads(car: VehicleConstants, speed_mps: float, ax_mps2: float, ay_mps2: float,
                  loads: np.ndarray) -> bool:
    """The steady wheel loads into ``loads`` (each >= 0), at the steady roll angle; False,
    ``loads`` unset, where the car would stand on two wheels."""
    state = np.zeros(N_STATE)
    state[VX], state[AXF], state[AYF] = speed_mps, ax_mps2, ay_mps2
    ms_hs = car.sprung_mass_kg * car.sprung_height_above_axis_m
    stiffness = car.roll_stiffness_front_nmprad + car.roll_stiffness_rear_nmprad
    phi = steady_roll_angle_or_nan(car, state,
                                   ms_hs * ay_mps2 / (stiffness - ms_hs * GRAVITY_MPS2))
    if math.isnan(phi):
        return False
    state[PHI] = phi
    wheel_loads_n(car, state, loads)
    for i in range(4):
        loads[i] = max(loads[i], 0.0)
    return True


def peak_forces_n(tyre: MagicFormula, car: VehicleConstants, loads_n: np.ndarray
          ) -> tuple[np.ndarray, np.ndarray]:
    """Each tyre's peak drive/brake force and side force (N) at its load on its road."""
    mu_x, mu_y = tyre.peak_friction(np.maximum(loads_n, 1.0))
    road = np.asarray(car.road_friction_scale)
    return road * mu_x * loads_n, road * mu_y * loads_n


def resistance_n(car: VehicleConstants, speed_mps: float) -> float:
    """Aerodynamic drag and the tyres' rolling resistance (N) on a straight at this speed."""
    return aero_drag_n(car, speed_mps) + rolling_resistance_force_n(
        car, sum(static_loads_n(car, speed_mps)))


def _largest(holds, high: float) -> float:
    """The largest a in [0, high] with ``holds(a)``, by bisection (the limits here hold on an
    interval from 0: beyond them the tyres, the engine or the wheels' contact run out)."""
    low = 0.0
    for _ in range(ITERATIONS):
        middle = 0.5 * (low + high)
        low, high = (middle, high) if holds(middle) else (low, middle)
    return low


def _loads_or_none(car: VehicleConstants, speed_mps: float, ax_mps2: float,
                   ay_mps2: float) -> np.ndarray | None:
    loads = np.empty(4)
    return loads if _steady_loads(car, speed_mps, ax_mps2, ay_mps2, loads) else None


def turn_holds(car: VehicleConstants, tyre: MagicFormula, speed_mps: float,
               ay_mps2: float) -> bool:
    """Whether the car can turn steadily at ``ay_mps2``: on four wheels, each axle's tyres at
    the loads that a_y gives carrying its share, F_y,front >= m a_y b / L and F_y,rear >=
    m a_y a / L (module docstring)."""
    loads = _loads_or_none(car, speed_mps, 0.0, ay_mps2)
    if loads is None:
        return False
    _, side = peak_forces_n(tyre, car, loads)
    front_share = car.cg_to_rear_m / car.wheelbase_m
    return bool(side[0] + side[1] >= car.mass_kg * ay_mps2 * front_share
                and side[2] + side[3] >= car.mass_kg * ay_mps2 * (1.0 - front_share))


def lateral_limit_mps2(car: VehicleConstants, tyre: MagicFormula, speed_mps: float) -> float:
    """The steady turn's lateral acceleration limit: the largest a_y that :func:`turn_holds`."""
    return _largest(lambda ay: turn_holds(car, tyre, speed_mps, ay), 5.0 * GRAVITY_MPS2)


def engine_acceleration_mps2(car: VehicleConstants, speed_mps: float) -> float:
    """The engine's full-load acceleration, straight, in the gear that gives most below the
    rev limit (the engine map's last speed): the force at the wheels less drag and rolling
    resistance, over the mass with the rotating parts in that gear
    (:func:`~lsd_core.vehicle.equivalent_mass_kg`)."""
    best, resistance = -math.inf, resistance_n(car, speed_mps)
    for ratio in car.overall_ratios:
        engine = speed_mps / car.wheel_radius_m * ratio
        if engine <= car.engine_speed_radps[-1]:
            force = case_torque_nm(car, ratio, engine_torque_nm(car, engine, 1.0)
                                   ) / car.wheel_radius_m
            best = max(best, (force - resistance) / equivalent_mass_kg(car, ratio))
    return best


def drive_limit_mps2(car: VehicleConstants, tyre: MagicFormula, speed_mps: float) -> float:
    """Forward acceleration on full drive, straight: the largest a within the engine's
    (:func:`engine_acceleration_mps2`) for which m a plus drag and rolling resistance is
    within the front tyres' peak drive force at the loads that a gives (the road's force
    accelerates the car; the engine's torque the rotating parts too)."""
    engine, resistance = engine_acceleration_mps2(car, speed_mps), resistance_n(car, speed_mps)

    def holds(ax: float) -> bool:
        loads = _loads_or_none(car, speed_mps, ax, 0.0)
        if loads is None:
            return False
        drive, _ = peak_forces_n(tyre, car, loads)
        return ax <= engine and car.mass_kg * ax + resistance <= drive[0] + drive[1]

    return _largest(holds, 5.0 * GRAVITY_MPS2)


def brake_limit_mps2(car: VehicleConstants, tyre: MagicFormula, speed_mps: float,
                     lateral_mps2: float = 0.0) -> float:
    """Deceleration on full braking in a steady turn of ``lateral_mps2`` (module docstring):
    the largest d that :func:`brakes_hold`."""
    resistance = resistance_n(car, speed_mps)
    front_share = front_brake_share(car)
    return _largest(lambda decel: brakes_hold(car, tyre.coefficients, speed_mps, lateral_mps2,
                                              decel, resistance, front_share),
                    5.0 * GRAVITY_MPS2)


@jit
def brakes_hold(car: VehicleConstants, p, speed_mps: float, lateral_mps2: float,
                decel_mps2: float, resistance_n: float, front_share: float) -> bool:
    """Whether the car brakes at ``decel_mps2`` in a steady turn of ``lateral_mps2`` (tyre
    coefficients ``p``): at the loads that gives, the brake force m d less ``resistance_n``,
    split by ``front_share`` and equally across each axle, keeps every wheel the driver
    judges (:func:`lsd_core.driver.judges_wheel`) within the braking grip its side force
    leaves it on its friction ellipse, mu_x F_z sqrt(1 - u^2) (Milliken and Milliken, *Race
    Car Vehicle Dynamics*, Ch. 2; each tyre of an axle at the same fraction u of its peak
    side force, the axle carrying its share of m a_y), the lighter wheels giving at most
    theirs."""
    loads = np.empty(4)
    if not _steady_loads(car, speed_mps, -decel_mps2, lateral_mps2, loads):
        return False
    grip = np.empty(4)
    share = np.empty(4)
    most = math.inf  # the brake force the first judged wheel at its peak allows
    for axle in range(2):
        first = 2 * axle
        weight = car.cg_to_rear_m if axle == 0 else car.cg_to_front_m
        need = car.mass_kg * abs(lateral_mps2) * weight / car.wheelbase_m
        side = 0.0
        for i in (first, first + 1):
            mu_x, mu_y = peak_friction_scalar(p, max(loads[i], 1.0))
            grip[i] = car.road_friction_scale[i] * mu_x * loads[i]
            side += car.road_friction_scale[i] * mu_y * loads[i]
        if need > side:
            return False
        used = need / side if side > 0.0 else 0.0
        pair = loads[first] + loads[first + 1]
        for i in (first, first + 1):
            grip[i] *= math.sqrt(1.0 - used * used)
            share[i] = 0.5 * (front_share if axle == 0 else 1.0 - front_share)
            if share[i] > 0.0 and judges_wheel(loads[i], pair):
                most = min(most, grip[i] / share[i])
    given = 0.0
    for i in range(4):
        if share[i] > 0.0:
            given += min(share[i] * most, grip[i])
    return car.mass_kg * decel_mps2 <= given + resistance_n


def envelope(car: VehicleConstants, tyre: MagicFormula, top_speed_mps: float,
             step_mps: float = 1.0) -> Envelope:
    """The car's limits from 0 to ``top_speed_mps`` every ``step_mps`` (the lowest speed at
    1 m/s, where the tyre model holds)."""
    speeds = np.arange(0.0, top_speed_mps + step_mps, step_mps)
    speeds[0] = 1.0
    lateral_limits = np.array([lateral_limit_mps2(car, tyre, v) for v in speeds])
    return Envelope(speeds, lateral_limits,
                    np.array([drive_limit_mps2(car, tyre, v) for v in speeds]),
                    np.array([[brake_limit_mps2(car, tyre, v, u * lateral)
                               for u in LATERAL_FRACTIONS]
                              for v, lateral in zip(speeds, lateral_limits, strict=True)]))


def cornering_speed_mps(limits: Envelope, curvature_1pm: np.ndarray) -> np.ndarray:
    """The speed at each point where v^2 |kappa| reaches the lateral limit at that speed
    (fixed point: the limit rises with speed through downforce), at most the envelope's top
    speed."""
    top = limits.speed_mps[-1]
    speed = np.full(len(curvature_1pm), top)
    bend = curvature_1pm != 0.0
    for _ in range(ITERATIONS):
        speed[bend] = np.minimum(np.sqrt(limits.lateral_at(speed[bend])
                                         / np.abs(curvature_1pm[bend])), top)
    return speed


def speed_profile(limits: Envelope, curvature_1pm: np.ndarray, step_m: np.ndarray
                  ) -> np.ndarray:
    """The fastest speed at each point of a closed line (``curvature_1pm`` of the step from
    each point to the next, ``step_m`` its length, the last back to the first) inside the
    envelope, each step's cornering taken at the speed the pass knows: from
    the slowest corner, a forward pass at the drive limit, then a backward pass at the brake
    limit, each capped by the cornering speed (module docstring)."""
    n = len(curvature_1pm)
    speed = cornering_speed_mps(limits, curvature_1pm)
    start = int(np.argmin(speed))
    for k in range(n):  # forward from the slowest point, once round
        i, j = (start + k) % n, (start + k + 1) % n
        ay = speed[i] ** 2 * curvature_1pm[i]
        reach = math.sqrt(speed[i] ** 2 + 2.0 * step_m[i] * limits.drive_at(speed[i], ay))
        speed[j] = min(speed[j], reach)
    for k in range(n):  # backward from it
        j, i = (start - k) % n, (start - k - 1) % n
        ay = speed[j] ** 2 * curvature_1pm[i]  # the step's own curvature, from point i
        reach = math.sqrt(speed[j] ** 2 + 2.0 * step_m[i] * limits.brake_at(speed[j], ay))
        speed[i] = min(speed[i], reach)
    return speed


def lap_time_s(speed_mps: np.ndarray, step_m: np.ndarray) -> float:
    """The time round a closed line at ``speed_mps`` at each point, the speed linear in
    distance between points (its mean over each step, the trapezoidal rule)."""
    return float(np.sum(2.0 * step_m / (speed_mps + np.roll(speed_mps, -1))))
