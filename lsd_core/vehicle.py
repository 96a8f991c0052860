"""8-DOF front-wheel-drive car: longitudinal, lateral, yaw and roll, and four wheel spins.

Axes: ISO 8855 vehicle axes at the CG (x forward, y left, z up; yaw and roll positive by the
right-hand rule, so a left turn has r > 0 and rolls the body right side down, phi > 0);
ground axes X, Y with heading psi from X. Wheels are numbered FL, FR, RL, RR.

Model (after the 8-DOF handling model of [PAPER] Sec. 3 and its ref. [12]):
- Body: m (dvx/dt - vy r) = sum Fx - F_drag; m a_y - m_s h_s phi'' = sum Fy with
  a_y = dvy/dt + vx r; (I_xx + m_s h_s^2) phi'' = m_s h_s a_y + m_s g h_s phi - K_phi phi -
  C_phi phi' (sprung mass rolling about the roll axis; Gillespie, *Fundamentals of Vehicle
  Dynamics*, Ch. 8); I_z dr/dt = sum of tyre force moments about the CG + sum Mz.
- Loads: static axle loads from the CG position, aerodynamic downforce split front/rear,
  longitudinal transfer (m a_x + F_drag) h / L, lateral transfer per axle from the roll
  spring and damper (K_phi_i phi + C_phi_i phi') / t_i plus the roll-centre and unsprung parts
  (m_s,i h_rc,i + m_u,i R) a_y / t_i (Milliken & Milliken, *Race Car Vehicle Dynamics*,
  Ch. 18); an axle whose inner wheel is off the ground transfers half its load and its
  suspension carries only the roll moment that leaves (:func:`axle_lateral_transfer_n`),
  so the body rolls on against the other axle; on two wheels the run ends. The accelerations
  in the load transfer are first-order filtered states (time constant
  ``load_transfer_time_constant_s``): this breaks the algebraic loop between loads and tyre
  forces and stands for the pitch and heave dynamics the model leaves out.
- Wheels: J_w domega/dt = T_drive - Fx R - T_rr - T_brake; the front pair is driven through
  the differential of :mod:`lsd_core.differential`, with the engine and gearbox inertia
  reflected to its case; the rear wheels roll free. Rolling resistance T_rr = C_rr Fz R
  tanh(omega/1). Each wheel's brake (:func:`brake_torque_nm`, no ABS) acts on its wheel
  directly, the front ones outside the differential: only the engine's torque (its coast
  torque under braking) reaches the differential's case.
- Engine: T = throttle T_full(n) + (1 - throttle) T_coast(n), linear in the rpm table; above
  the table's last speed the rev limiter cuts the fuel (coast torque). Closed throttle gives the
  coast (engine braking) torque, so the coast ramp of a plate differential is exercised. The
  engine turns with the driven wheels through the engaged gear; during a gear shift
  (``shift_time_s``) the gearbox is in neutral, overall ratio 0: no engine torque or inertia
  at the differential's case.
- Tyres: :func:`lsd_core.tyre.road_tyre_forces` (the road's friction under each wheel set
  by the manoeuvre), slip from the wheel-centre velocities
  (yaw rate, track, steer angle); both front wheels steer by the road wheel angle (parallel
  steer); zero camber. Rolling radius = the tyre's unloaded radius. The longitudinal slip
  lags the kinematic one over the tyre's relaxation length (a state per tyre,
  :func:`lsd_core.tyre.relaxed_slip_rate`); the slip angle does not lag.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import pairwise
from typing import ClassVar, NamedTuple

import numpy as np

from lsd_core.compiled import jit, jit_inline
from lsd_core.differential import LEFT_FASTER, RIGHT_FASTER, STUCK, DiffModel, axle_torques
from lsd_core.params import ParameterError, check_fields
from lsd_core.tyre import (
    MagicFormula,
    friction_power_w,
    longitudinal_relaxation_length_m,
    mf_forces_scalar,
    relaxed_slip_rate,
    road_tyre_forces,
    slip_lag_rate_per_s,
    slip_quantities,
)
from lsd_core.units import GRAVITY_MPS2, RADPS_PER_RPM

# State vector layout
X, Y, PSI, VX, VY, R, PHI, PHID, W_FL, W_FR, W_RL, W_RR, AXF, AYF, STEER = range(15)
KAPPA_FL = 15  # lagging slip ratios kappa' of the four tyres (FL FR RL RR), 15..18
TW_FL = 19  # frictional work of the four tyres (J), 19..22: the tyre-wear proxy
BRAKE_WORK = 23  # work of the four brakes (J): the energy they turned into heat
# the lap's energy account (J): the engine's work at the crank; what the gearbox's efficiency
# and the differential's friction take of it; the work against drag and rolling resistance
ENGINE_WORK, DRIVELINE_LOSS, DRAG_WORK, ROLLING_WORK = range(24, 28)
N_STATE = 28

# Auxiliary outputs of one derivative evaluation
(A_KAPPA, A_ALPHA, A_FX, A_FY, A_FZ) = (0, 4, 8, 12, 16)  # four wheels each, FL FR RL RR
A_TROAD = 20  # external torque on each wheel, -Fx R - T_rr - T_brake, four wheels
(A_TD, A_TLOCK, A_TBIAS, A_MDIFF, A_MTOTAL, A_AX, A_AY) = range(24, 31)
A_ROLL_MOMENT = 31  # roll moment the suspension carries to the body (N m)
A_AXLES_LIFTED = 32  # axles with an inner wheel off the ground (0, 1 or 2: on two wheels)
A_LAG_RATE = 33  # the lagging slips' decay rates |Vcx| / sigma (1/s), four wheels, 33..36
A_TTYRE = 37  # the tyre's torque on each wheel, -Fx R - T_rr (A_TROAD without the brake), 37..40
N_AUX = 41


class VehicleConstants(NamedTuple):
    """The car in SI units as the compiled loop reads it, engine map and gearing included
    (built by :meth:`VehicleParams.constants`, the one place)."""

    mass_kg: float
    sprung_mass_kg: float
    unsprung_front_kg: float
    unsprung_rear_kg: float
    yaw_inertia_kgm2: float
    roll_inertia_axis_kgm2: float
    cg_to_front_m: float
    cg_to_rear_m: float
    wheelbase_m: float
    cg_height_m: float
    sprung_height_above_axis_m: float
    track_front_m: float
    track_rear_m: float
    roll_stiffness_front_nmprad: float
    roll_stiffness_rear_nmprad: float
    roll_damping_front_nmsprad: float
    roll_damping_rear_nmsprad: float
    roll_centre_front_m: float
    roll_centre_rear_m: float
    drag_coefficient_kgpm: float  # 0.5 rho Cd A: drag force = this * v^2
    downforce_coefficient_kgpm: float  # 0.5 rho (-Cl) A: downforce = this * v^2
    downforce_front_fraction: float
    wheel_inertia_kgm2: float
    wheel_radius_m: float
    rolling_resistance_coefficient: float
    engine_inertia_kgm2: float
    driveline_efficiency: float
    filter_time_constant_s: float
    steer_time_constant_s: float
    vx_low_mps: float
    # Engine map (speeds, full-load and coast torques) and the engine-to-wheel ratio of each
    # gear (first gear first): tuples, values the compiled code reads without reference counts
    engine_speed_radps: tuple[float, ...]
    engine_full_load_nm: tuple[float, ...]
    engine_coast_nm: tuple[float, ...]
    overall_ratios: tuple[float, ...]
    shift_time_s: float  # a gear shift's time in neutral (0: instant)
    # each brake's torque at full pedal (N m): a front and a rear wheel's
    brake_torque_front_nm: float
    brake_torque_rear_nm: float
    # The road under each wheel (FL FR RL RR), set by the manoeuvre: its friction over the
    # tyre file's (lsd_core.tyre.road_tyre_forces)
    road_friction_scale: tuple[float, float, float, float]


class Commands(NamedTuple):
    """The driver's and the differential controller's commands, held over a step."""

    steer_rad: float  # road wheel angle commanded (reached through the steering lag)
    throttle: float  # 0..1
    brake: float  # brake pedal 0..1 (of the brakes' torque at full pedal)
    overall_ratio: float  # engine-to-wheel ratio of the engaged gear
    clutch_torque_nm: float  # a controlled differential's clutch torque (others: unused)


@dataclass(frozen=True)
class VehicleParams:
    """A front-wheel-drive saloon racing car (values: conf/vehicle/).

    Config units at the edge: engine speed in rpm. Every field is validated on creation.
    """

    mass_kg: float
    weight_distribution_front: float
    wheelbase_m: float
    track_front_m: float
    track_rear_m: float
    cg_height_m: float
    yaw_inertia_kgm2: float
    roll_inertia_kgm2: float
    unsprung_mass_front_kg: float
    unsprung_mass_rear_kg: float
    roll_stiffness_nmprad: float
    roll_stiffness_front_fraction: float
    roll_damping_nmsprad: float
    roll_centre_height_front_m: float
    roll_centre_height_rear_m: float
    air_density_kgpm3: float
    drag_area_m2: float
    lift_area_m2: float
    downforce_front_fraction: float
    wheel_inertia_kgm2: float
    rolling_resistance_coefficient: float
    engine_speed_rpm: tuple[float, ...]
    engine_full_load_torque_nm: tuple[float, ...]
    engine_coast_torque_nm: tuple[float, ...]
    engine_inertia_kgm2: float
    gear_ratios: tuple[float, ...]
    final_drive_ratio: float
    driveline_efficiency: float
    load_transfer_time_constant_s: float
    # The brakes (four discs, no ABS): torque of the four together at full pedal and the
    # front axle's share of it (the brake balance). The defaults are a car without brakes:
    # the runs stored before the car had brakes, whose manoeuvres never braked.
    brake_torque_max_nm: float = 0.0
    brake_front_share: float = 0.5
    # A gear shift's time with the engine's torque interrupted (the runs stored before it was
    # modelled shifted instantly: 0)
    shift_time_s: float = 0.0

    prefix: ClassVar[str] = "vehicle"

    def __post_init__(self) -> None:
        # Upper bounds: the envelope of road and racing cars, not the limits of the equations;
        # a value beyond one is a typo or a unit slip (kg vs t, mm vs m).
        check_fields(self, self.prefix, {
            "mass_kg": (0.0, 5000.0, True, False, "kg"),
            "weight_distribution_front": (0.0, 1.0, True, True, ""),
            "wheelbase_m": (0.0, 6.0, True, False, "m"),
            "track_front_m": (0.0, 3.0, True, False, "m"),
            "track_rear_m": (0.0, 3.0, True, False, "m"),
            "cg_height_m": (0.0, 2.0, True, False, "m"),
            "yaw_inertia_kgm2": (0.0, 20000.0, True, False, "kg m^2"),
            "roll_inertia_kgm2": (0.0, 5000.0, True, False, "kg m^2"),
            "unsprung_mass_front_kg": (0.0, 1000.0, False, False, "kg"),
            "unsprung_mass_rear_kg": (0.0, 1000.0, False, False, "kg"),
            "roll_stiffness_nmprad": (0.0, 1e7, True, False, "N m/rad"),
            "roll_stiffness_front_fraction": (0.0, 1.0, False, False, ""),
            "roll_damping_nmsprad": (0.0, 1e6, False, False, "N m s/rad"),
            "roll_centre_height_front_m": (-1.0, 2.0, False, False, "m"),
            "roll_centre_height_rear_m": (-1.0, 2.0, False, False, "m"),
            "air_density_kgpm3": (0.0, 2.0, False, False, "kg/m^3"),
            "drag_area_m2": (0.0, 10.0, False, False, "m^2"),
            "lift_area_m2": (0.0, 10.0, False, False, "m^2"),
            "downforce_front_fraction": (0.0, 1.0, False, False, ""),
            "wheel_inertia_kgm2": (0.0, 20.0, True, False, "kg m^2"),
            "rolling_resistance_coefficient": (0.0, 0.1, False, False, ""),
            "engine_inertia_kgm2": (0.0, 5.0, False, False, "kg m^2"),
            "final_drive_ratio": (0.0, 20.0, True, False, ""),
            "driveline_efficiency": (0.0, 1.0, True, False, ""),
            "load_transfer_time_constant_s": (0.0, 1.0, True, False, "s"),
            "brake_torque_max_nm": (0.0, 50000.0, False, False, "N m"),
            "brake_front_share": (0.0, 1.0, False, False, ""),
            "shift_time_s": (0.0, 1.0, False, False, "s"),
        })
        unsprung = self.unsprung_mass_front_kg + self.unsprung_mass_rear_kg
        if unsprung >= self.mass_kg:
            raise ParameterError(f"{self.prefix}.unsprung_mass_front_kg",
                                 self.unsprung_mass_front_kg,
                                 "front + rear unsprung mass must be below mass_kg="
                                 f"{self.mass_kg:g}")
        rpm = self._float_tuple("engine_speed_rpm", 0.0, 30000.0)
        if any(b <= a for a, b in pairwise(rpm)) or len(rpm) < 2:
            raise ParameterError(f"{self.prefix}.engine_speed_rpm", list(rpm),
                                 "must be at least two increasing speeds")
        for name in ("engine_full_load_torque_nm", "engine_coast_torque_nm"):
            values = self._float_tuple(name, -5000.0, 5000.0)
            if len(values) != len(rpm):
                raise ParameterError(f"{self.prefix}.{name}", list(values),
                                     f"must have one value per engine_speed_rpm ({len(rpm)})")
        if any(v < 0 for v in self.engine_full_load_torque_nm):
            raise ParameterError(f"{self.prefix}.engine_full_load_torque_nm",
                                 list(self.engine_full_load_torque_nm), "must be >= 0 N m")
        if any(v > 0 for v in self.engine_coast_torque_nm):
            raise ParameterError(f"{self.prefix}.engine_coast_torque_nm",
                                 list(self.engine_coast_torque_nm), "must be <= 0 N m")
        gears = self._float_tuple("gear_ratios", 0.0, 20.0)
        if not gears or any(b >= a for a, b in pairwise(gears)):
            raise ParameterError(f"{self.prefix}.gear_ratios", list(gears),
                                 "must be positive and decreasing from first gear")

    def _float_tuple(self, name: str, low: float, high: float) -> tuple[float, ...]:
        values = getattr(self, name)
        try:
            values = tuple(float(v) for v in values)
        except (TypeError, ValueError):
            raise ParameterError(f"{self.prefix}.{name}", values,
                                 "must be a list of numbers") from None
        if not all(low < v <= high for v in values):
            raise ParameterError(f"{self.prefix}.{name}", list(values),
                                 f"must be numbers above {low:g} and up to {high:g}")
        object.__setattr__(self, name, values)
        return values

    def constants(self, wheel_radius_m: float, vx_low_mps: float, steer_time_constant_s: float,
                  road_friction_scale: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
                  ) -> VehicleConstants:
        """The SI constants of the compiled model, derived from these parameters (and the
        road's friction under each wheel)."""
        m = self.mass_kg
        unsprung = self.unsprung_mass_front_kg + self.unsprung_mass_rear_kg
        sprung = m - unsprung
        b = self.wheelbase_m * self.weight_distribution_front  # CG to rear axle
        a = self.wheelbase_m - b
        sprung_cg_height = (m * self.cg_height_m - unsprung * wheel_radius_m) / sprung
        axis_height = (self.roll_centre_height_front_m
                       + (self.roll_centre_height_rear_m - self.roll_centre_height_front_m)
                       * a / self.wheelbase_m)
        h_s = sprung_cg_height - axis_height
        k_front = self.roll_stiffness_front_fraction
        return VehicleConstants(
            mass_kg=m, sprung_mass_kg=sprung, unsprung_front_kg=self.unsprung_mass_front_kg,
            unsprung_rear_kg=self.unsprung_mass_rear_kg,
            yaw_inertia_kgm2=self.yaw_inertia_kgm2,
            roll_inertia_axis_kgm2=self.roll_inertia_kgm2 + sprung * h_s**2,
            cg_to_front_m=a, cg_to_rear_m=b, wheelbase_m=self.wheelbase_m,
            cg_height_m=self.cg_height_m, sprung_height_above_axis_m=h_s,
            track_front_m=self.track_front_m, track_rear_m=self.track_rear_m,
            roll_stiffness_front_nmprad=k_front * self.roll_stiffness_nmprad,
            roll_stiffness_rear_nmprad=(1.0 - k_front) * self.roll_stiffness_nmprad,
            roll_damping_front_nmsprad=k_front * self.roll_damping_nmsprad,
            roll_damping_rear_nmsprad=(1.0 - k_front) * self.roll_damping_nmsprad,
            roll_centre_front_m=self.roll_centre_height_front_m,
            roll_centre_rear_m=self.roll_centre_height_rear_m,
            drag_coefficient_kgpm=0.5 * self.air_density_kgpm3 * self.drag_area_m2,
            downforce_coefficient_kgpm=0.5 * self.air_density_kgpm3 * self.lift_area_m2,
            downforce_front_fraction=self.downforce_front_fraction,
            wheel_inertia_kgm2=self.wheel_inertia_kgm2, wheel_radius_m=wheel_radius_m,
            rolling_resistance_coefficient=self.rolling_resistance_coefficient,
            engine_inertia_kgm2=self.engine_inertia_kgm2,
            driveline_efficiency=self.driveline_efficiency,
            filter_time_constant_s=self.load_transfer_time_constant_s,
            steer_time_constant_s=steer_time_constant_s, vx_low_mps=vx_low_mps,
            engine_speed_radps=tuple(float(v) for v in np.array(self.engine_speed_rpm)
                                     * RADPS_PER_RPM),
            engine_full_load_nm=self.engine_full_load_torque_nm,
            engine_coast_nm=self.engine_coast_torque_nm,
            overall_ratios=tuple(float(v) for v in np.array(self.gear_ratios)
                                 * self.final_drive_ratio),
            shift_time_s=self.shift_time_s,
            brake_torque_front_nm=0.5 * self.brake_front_share * self.brake_torque_max_nm,
            brake_torque_rear_nm=0.5 * (1.0 - self.brake_front_share) * self.brake_torque_max_nm,
            road_friction_scale=tuple(float(v) for v in road_friction_scale))



@jit_inline
def engine_torque_nm(c: VehicleConstants, engine_speed_radps: float, throttle: float) -> float:
    """Engine torque: throttle-weighted blend of the full-load and coast (motoring) curves.

    Linear in the table; below its first speed the first values hold; above its last speed the
    rev limiter cuts the fuel, so the engine gives its coast torque whatever the throttle.
    """
    speeds, full_nm, coast_nm = c.engine_speed_radps, c.engine_full_load_nm, c.engine_coast_nm
    n = len(speeds)
    w = engine_speed_radps
    if w <= speeds[0]:
        full, coast = full_nm[0], coast_nm[0]
    elif w >= speeds[n - 1]:
        full = coast = coast_nm[n - 1]
    else:
        i = 0  # the table is short: a linear search (no temporary, as searchsorted makes)
        while speeds[i + 1] < w:
            i += 1
        f = (w - speeds[i]) / (speeds[i + 1] - speeds[i])
        full = full_nm[i] + f * (full_nm[i + 1] - full_nm[i])
        coast = coast_nm[i] + f * (coast_nm[i + 1] - coast_nm[i])
    return throttle * full + (1.0 - throttle) * coast


def max_power_engine_speed_radps(c: VehicleConstants) -> float:
    """The engine speed of the full-load curve's maximum power P = T(w) w (rad/s).

    The map is linear between its points, so on each segment P is a quadratic in w whose
    maximum is at a segment end or at its vertex w* = -a / (2 b) (T = a + b w, b < 0). The
    speed "at the maximum power point" of ISO 9816:2018 clause 8.2 for this map.
    """
    speeds, torques = c.engine_speed_radps, c.engine_full_load_nm
    best_w, best_p = speeds[0], speeds[0] * torques[0]
    for i in range(len(speeds) - 1):
        w0, w1, t0, t1 = speeds[i], speeds[i + 1], torques[i], torques[i + 1]
        slope = (t1 - t0) / (w1 - w0)
        candidates = [w1]
        if slope < 0.0:
            vertex = -(t0 - slope * w0) / (2.0 * slope)
            if w0 < vertex < w1:
                candidates.append(vertex)
        for w in candidates:
            power = w * (t0 + slope * (w - w0))
            if power > best_p:
                best_w, best_p = w, power
    return best_w


@jit_inline
def case_torque_nm(c: VehicleConstants, overall_ratio: float, engine_torque: float) -> float:
    """Torque at the differential case: engine torque times the gearing, less the driveline
    losses (efficiency eta in drive; in coast the wheels drive the engine, so 1/eta)."""
    eff = c.driveline_efficiency if engine_torque >= 0.0 else 1.0 / c.driveline_efficiency
    return overall_ratio * engine_torque * eff


@jit_inline
def equivalent_mass_kg(c: VehicleConstants, overall_ratio: float) -> float:
    """The mass that a force at the wheels accelerates in a straight line on rolling wheels,
    the rotating parts' inertia included: m + (4 J_wheel + J_engine i^2) / R^2, i the overall
    ratio engaged (0 in neutral; the mass factor, Gillespie, *Fundamentals of Vehicle
    Dynamics*, 1992, Ch. 2)."""
    return c.mass_kg + (4.0 * c.wheel_inertia_kgm2
                        + c.engine_inertia_kgm2 * overall_ratio * overall_ratio
                        ) / (c.wheel_radius_m * c.wheel_radius_m)


#: Wheel speed below which a brake's torque falls linearly to zero (rad/s): Coulomb friction
#: regularised (Karnopp's stick band in its simplest form) so that a locked wheel is not a
#: stiff mode; the brake's rate T / (J band) keeps |lambda dt| within RK4's limit for any
#: brake below 2.78 J band / dt (5.6 kN m at 2.5 ms). A locked wheel creeps below 5 rad/s
#: (slip ratio below -0.94 at 25 m/s).
BRAKE_STICK_BAND_RADPS = 5.0


@jit_inline
def brake_torque_nm(c: VehicleConstants, wheel: int, pedal: float, omega_radps: float) -> float:
    """A brake's torque (N m, > 0 opposing a forward-spinning wheel): the pedal times the
    wheel's full-pedal torque (the front or rear share of the total, split equally between
    the axle's wheels), opposing the spin, linear in it within the stick band."""
    full = c.brake_torque_front_nm if wheel < 2 else c.brake_torque_rear_nm
    return pedal * full * min(max(omega_radps / BRAKE_STICK_BAND_RADPS, -1.0), 1.0)


def front_brake_share(c: VehicleConstants) -> float:
    """The front axle's share of the brake torque (the brake balance); a ValueError for a car
    without brakes."""
    total = c.brake_torque_front_nm + c.brake_torque_rear_nm
    if total <= 0.0:
        raise ValueError("the car has no brakes (vehicle.brake_torque_max_nm = 0)")
    return c.brake_torque_front_nm / total


@jit_inline
def aero_drag_n(c: VehicleConstants, vx_mps: float) -> float:
    """Aerodynamic drag F = 0.5 rho Cd A v|v| (N, opposing the motion)."""
    return c.drag_coefficient_kgpm * vx_mps * abs(vx_mps)


@jit_inline
def rolling_resistance_force_n(c: VehicleConstants, fz_n: float) -> float:
    """Rolling resistance force C_rr Fz of a tyre (N; Gillespie Ch. 4), zero off the ground."""
    return c.rolling_resistance_coefficient * max(fz_n, 0.0)


@jit_inline
def wheel_position_m(c: VehicleConstants, wheel: int) -> tuple[float, float]:
    """(x, y) of a wheel centre from the CG in vehicle axes (wheels FL, FR, RL, RR)."""
    front = wheel < 2
    half_track = 0.5 * (c.track_front_m if front else c.track_rear_m)
    return (c.cg_to_front_m if front else -c.cg_to_rear_m,
            half_track if wheel % 2 == 0 else -half_track)


@jit_inline
def wheel_centre_velocity_mps(c: VehicleConstants, state: np.ndarray, wheel: int,
                              cos_d: float, sin_d: float) -> tuple[float, float]:
    """(Vcx, Vcy) of a wheel centre in its own axes: the body velocity plus r x the wheel's
    position, turned by the wheel's steer angle (``cos_d``, ``sin_d``: its cosine and sine)."""
    xi, yi = wheel_position_m(c, wheel)
    vwx, vwy = state[VX] - state[R] * yi, state[VY] + state[R] * xi
    return vwx * cos_d + vwy * sin_d, -vwx * sin_d + vwy * cos_d


@jit_inline
def static_loads_n(c: VehicleConstants, vx_mps: float) -> tuple[float, float]:
    """Front and rear axle loads (N) at rest plus aerodynamic downforce at ``vx_mps``."""
    down = c.downforce_coefficient_kgpm * vx_mps * vx_mps
    weight = c.mass_kg * GRAVITY_MPS2
    return (weight * c.cg_to_rear_m / c.wheelbase_m + c.downforce_front_fraction * down,
            weight * c.cg_to_front_m / c.wheelbase_m
            + (1.0 - c.downforce_front_fraction) * down)


@jit_inline
def wheel_loads_n(c: VehicleConstants, state: np.ndarray, out: np.ndarray) -> tuple[float, int]:
    """Vertical loads of the four wheels (N, FL FR RL RR) into ``out`` (see module docstring);
    returns the roll moment the suspension carries to the body (N m, the axles' spring and
    damper moments as bounded by :func:`axle_lateral_transfer_n`) and how many axles have an
    inner wheel off the ground."""
    vx = state[VX]
    front, rear = static_loads_n(c, vx)
    transfer_long = (c.mass_kg * state[AXF] + aero_drag_n(c, vx)) * c.cg_height_m / c.wheelbase_m
    front -= transfer_long
    rear += transfer_long
    ay = state[AYF]
    ms_front = c.sprung_mass_kg * c.cg_to_rear_m / c.wheelbase_m
    ms_rear = c.sprung_mass_kg - ms_front
    d_front, m_front, lifted_front = axle_lateral_transfer_n(
        front, c.roll_stiffness_front_nmprad * state[PHI]
        + c.roll_damping_front_nmsprad * state[PHID],
        (ms_front * c.roll_centre_front_m + c.unsprung_front_kg * c.wheel_radius_m) * ay,
        c.track_front_m)
    d_rear, m_rear, lifted_rear = axle_lateral_transfer_n(
        rear, c.roll_stiffness_rear_nmprad * state[PHI] + c.roll_damping_rear_nmsprad * state[PHID],
        (ms_rear * c.roll_centre_rear_m + c.unsprung_rear_kg * c.wheel_radius_m) * ay,
        c.track_rear_m)
    out[0] = 0.5 * front - d_front
    out[1] = 0.5 * front + d_front
    out[2] = 0.5 * rear - d_rear
    out[3] = 0.5 * rear + d_rear
    return m_front + m_rear, int(lifted_front) + int(lifted_rear)


@jit_inline
def axle_lateral_transfer_n(axle_load_n: float, suspension_moment_nm: float,
                            link_moment_nm: float, track_m: float) -> tuple[float, float, bool]:
    """One axle's lateral load transfer (N, > 0 loads its right wheel), the roll moment its
    suspension carries (N m) and whether its inner wheel is off the ground.

    The transfer is (M_susp + M_link) / t: the spring and damper moment K_phi,i phi +
    C_phi,i phi' and the moment passed through the roll centre and the unsprung mass,
    (m_s,i h_rc,i + m_u,i R) a_y (Milliken and Milliken, *Race Car Vehicle Dynamics*, Ch. 18).
    An axle cannot transfer more than half its load: then its inner wheel is off the ground,
    the transfer is held at F_axle / 2, and its suspension carries only the moment that
    leaves, M_susp = (F_axle / 2) t - |M_link| (never more than the spring and damper give,
    nor of the other sign). The body then rolls further until the other axle takes the rest
    (the "tripod" of a front-drive car with its inner rear wheel in the air); nothing of the
    roll moment is lost or moved between the axles without the body's roll.
    """
    limit = 0.5 * max(axle_load_n, 0.0)
    transfer = (suspension_moment_nm + link_moment_nm) / track_m
    if abs(transfer) <= limit:
        return transfer, suspension_moment_nm, False
    transfer = math.copysign(limit, transfer)
    carried = transfer * track_m - link_moment_nm
    if carried * suspension_moment_nm < 0.0:  # the link alone lifts the wheel
        carried = 0.0
    return transfer, carried, True


@jit_inline
def tyre_forces(c: VehicleConstants, tyre, state: np.ndarray, aux: np.ndarray,
                dstate: np.ndarray) -> tuple[float, float, float]:
    """Loads, slips and forces of the four tyres, the road torque on each wheel and the lagging
    slips' decay rates into ``aux``, the slips' rates of change into ``dstate``; returns the
    body forces and yaw moment (sum Fx, sum Fy, sum Mz about the CG). The force comes from the
    lagging slip ratio."""
    aux[A_ROLL_MOMENT], lifted = wheel_loads_n(c, state, aux[A_FZ:A_FZ + 4])
    aux[A_AXLES_LIFTED] = lifted
    sum_fx = 0.0
    sum_fy = 0.0
    sum_mz = 0.0
    rolling_power = 0.0
    for i in range(4):
        xi, yi = wheel_position_m(c, i)
        di = state[STEER] if i < 2 else 0.0
        cos_d, sin_d = math.cos(di), math.sin(di)
        vcx, vcy = wheel_centre_velocity_mps(c, state, i, cos_d, sin_d)
        _, alpha = slip_quantities(vcx, vcy, state[W_FL + i], c.wheel_radius_m, c.vx_low_mps)
        fz = aux[A_FZ + i]
        kappa = state[KAPPA_FL + i]
        sigma = longitudinal_relaxation_length_m(tyre, fz)
        dstate[KAPPA_FL + i] = relaxed_slip_rate(vcx, state[W_FL + i], c.wheel_radius_m,
                                                 c.vx_low_mps, kappa, sigma)
        aux[A_LAG_RATE + i] = slip_lag_rate_per_s(vcx, c.vx_low_mps, sigma)
        fx, fy, mz = road_tyre_forces(tyre, c.road_friction_scale[i], fz, kappa, alpha, 0.0, vcx,
                                      i % 2 == 1)
        aux[A_KAPPA + i], aux[A_ALPHA + i], aux[A_FX + i], aux[A_FY + i] = kappa, alpha, fx, fy
        dstate[TW_FL + i] = friction_power_w(fx, fy, vcx - state[W_FL + i] * c.wheel_radius_m,
                                             vcy)
        fxb = fx * cos_d - fy * sin_d
        fyb = fx * sin_d + fy * cos_d
        sum_fx += fxb
        sum_fy += fyb
        sum_mz += xi * fyb - yi * fxb + mz
        t_rr = rolling_resistance_force_n(c, fz) * c.wheel_radius_m * math.tanh(state[W_FL + i])
        aux[A_TTYRE + i] = -fx * c.wheel_radius_m - t_rr
        rolling_power += t_rr * state[W_FL + i]
    dstate[ROLLING_WORK] = rolling_power
    return sum_fx, sum_fy, sum_mz


@jit_inline
def body_derivatives(c: VehicleConstants, state: np.ndarray, sum_fx: float, sum_fy: float,
                     sum_mz: float, suspension_roll_moment_nm: float,
                     dstate: np.ndarray) -> tuple[float, float]:
    """Body, roll, filter and steering-lag rows of ``dstate``; returns (a_x, a_y) at the CG.

    Longitudinal, lateral-roll (sprung mass about the roll axis, solved together) and yaw
    equations of the module docstring; the suspension's roll moment (K_phi phi + C_phi phi'
    while every wheel is on the ground) is that of :func:`wheel_loads_n`.
    """
    vx, vy, r, phi, phid = state[VX], state[VY], state[R], state[PHI], state[PHID]
    ax_cg = (sum_fx - aero_drag_n(c, vx)) / c.mass_kg
    ms, hs = c.sprung_mass_kg, c.sprung_height_above_axis_m
    roll_moment = ms * GRAVITY_MPS2 * hs * phi - suspension_roll_moment_nm
    det = c.mass_kg * c.roll_inertia_axis_kgm2 - (ms * hs) ** 2
    ay_axis = (c.roll_inertia_axis_kgm2 * sum_fy + ms * hs * roll_moment) / det
    phidd = (ms * hs * sum_fy + c.mass_kg * roll_moment) / det
    cos_p, sin_p = math.cos(state[PSI]), math.sin(state[PSI])
    dstate[X] = vx * cos_p - vy * sin_p
    dstate[Y] = vx * sin_p + vy * cos_p
    dstate[PSI] = r
    dstate[VX] = ax_cg + vy * r
    dstate[VY] = ay_axis - vx * r
    dstate[R] = sum_mz / c.yaw_inertia_kgm2
    dstate[PHI] = phid
    dstate[PHID] = phidd
    ay_cg = sum_fy / c.mass_kg
    dstate[AXF] = (ax_cg - state[AXF]) / c.filter_time_constant_s
    dstate[AYF] = (ay_cg - state[AYF]) / c.filter_time_constant_s
    return ax_cg, ay_cg


@jit
def derivatives(c: VehicleConstants, tyre, diff: DiffModel, state: np.ndarray,
                commands: Commands, lock_mode: int, dstate: np.ndarray,
                aux: np.ndarray) -> None:
    """State derivative of the 8-DOF car (and its aux outputs) for held driver commands.

    ``lock_mode`` is the differential's stick/slip mode, held over the step. Writes ``dstate``
    (length N_STATE) and ``aux`` (length N_AUX): :func:`tyre_forces`, which depends on the
    state alone, then :func:`driveline_derivatives`.
    """
    driveline_derivatives(c, diff, state, commands, lock_mode,
                          tyre_forces(c, tyre, state, aux, dstate), dstate, aux)


@jit_inline
def driveline_derivatives(c: VehicleConstants, diff: DiffModel, state: np.ndarray,
                          commands: Commands, lock_mode: int,
                          body_forces: tuple[float, float, float], dstate: np.ndarray,
                          aux: np.ndarray) -> None:
    """The rows of :func:`derivatives` the commands act on (brakes, engine, differential and
    wheels, body, steering lag), from the tyres' ``body_forces`` (sum Fx, sum Fy, sum Mz) and
    aux rows as :func:`tyre_forces` left them for ``state``."""
    sum_fx, sum_fy, sum_mz = body_forces
    # the brakes act on each wheel, outside the differential (A_TROAD is written here alone,
    # from the tyre's A_TTYRE: a second call on the same tyres leaves no brake behind)
    brake_power = 0.0
    for i in range(4):
        t_brake = (brake_torque_nm(c, i, commands.brake, state[W_FL + i])
                   if commands.brake > 0.0 else 0.0)
        aux[A_TROAD + i] = aux[A_TTYRE + i] - t_brake
        brake_power += t_brake * state[W_FL + i]
    dstate[BRAKE_WORK] = brake_power
    # wheels and driveline: the front pair through the differential, the rear wheels free
    road_fl, road_fr = aux[A_TROAD], aux[A_TROAD + 1]
    ratio = commands.overall_ratio
    case_speed = 0.5 * (state[W_FL] + state[W_FR])
    engine_torque = engine_torque_nm(c, ratio * case_speed, commands.throttle)
    t_case = case_torque_nm(c, ratio, engine_torque)
    omega_d = state[W_FL] - state[W_FR]
    t_d, t_lock, t_bias, acc_fl, acc_fr = axle_torques(
        diff, t_case, road_fl, road_fr, omega_d, c.wheel_inertia_kgm2,
        c.engine_inertia_kgm2 * ratio * ratio, lock_mode, commands.clutch_torque_nm)
    # the crank's power; the gearbox keeps T_case omega_case of it, and of T_d omega_case the
    # wheels get T_left omega_left + T_right omega_right = T_d omega_case - T_b omega_d / 2
    dstate[ENGINE_WORK] = engine_torque * ratio * case_speed
    dstate[DRIVELINE_LOSS] = (engine_torque * ratio - t_case) * case_speed + 0.5 * t_bias * omega_d
    dstate[DRAG_WORK] = aero_drag_n(c, state[VX]) * state[VX]
    dstate[W_FL] = acc_fl
    dstate[W_FR] = acc_fr
    dstate[W_RL] = aux[A_TROAD + 2] / c.wheel_inertia_kgm2
    dstate[W_RR] = aux[A_TROAD + 3] / c.wheel_inertia_kgm2
    ax_cg, ay_cg = body_derivatives(c, state, sum_fx, sum_fy, sum_mz, aux[A_ROLL_MOMENT],
                                    dstate)
    dstate[STEER] = (commands.steer_rad - state[STEER]) / c.steer_time_constant_s
    aux[A_TD], aux[A_TLOCK], aux[A_TBIAS] = t_d, t_lock, t_bias
    aux[A_MDIFF] = 0.5 * c.track_front_m * (aux[A_FX + 1] - aux[A_FX])
    aux[A_MTOTAL] = sum_mz
    aux[A_AX], aux[A_AY] = ax_cg, ay_cg


# --------------------------------------------------------------------------------------------
# Steady states of the same model (the start of a manoeuvre)
# --------------------------------------------------------------------------------------------


@jit
def slip_ratio_for_force(p, fz_n: float, fx_n: float, vx_mps: float) -> float:
    """The slip ratio at which the pure-slip Fx of the tyre ``p`` is ``fx_n`` (N), by bisection
    on [-0.2, 0.2] (Fx increases there) to round-off (deterministic)."""
    lo, hi = -0.2, 0.2
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if not lo < mid < hi:  # round-off reached
            break
        if mf_forces_scalar(p, fz_n, mid, 0.0, 0.0, vx_mps)[0] - fx_n < 0.0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def steady_straight_state(c: VehicleConstants, tyre: MagicFormula, speed_mps: float,
                          overall_ratio: float) -> tuple[np.ndarray, float]:
    """State of steady straight running at ``speed_mps`` and the throttle that holds it.

    Force balance of :func:`derivatives` with zero accelerations: the driven front tyres
    together give the drag plus the free-rolling rear tyres' rolling resistance; each wheel
    spins at the slip ratio that gives its force (:func:`slip_ratio_for_force`); the
    engine gives the case torque that balances the front wheels' road torques.
    """
    state = np.zeros(N_STATE)
    state[VX] = speed_mps
    loads = np.empty(4)
    wheel_loads_n(c, state, loads)
    radius = c.wheel_radius_m
    rr = np.array([rolling_resistance_force_n(c, fz) for fz in loads])
    fx_rear = -rr[2:]  # free-rolling rear tyres push back by their rolling resistance
    # aero_drag_n's law (v|v| = v^2 for v > 0), its product rounded as the stored studies were
    drag = c.drag_coefficient_kgpm * speed_mps**2
    fx_front = 0.5 * (drag - fx_rear.sum())
    for i in range(4):
        target = fx_front if i < 2 else fx_rear[i - 2]
        kappa = slip_ratio_for_force(tyre.coefficients, loads[i], target, speed_mps)
        state[W_FL + i] = speed_mps * (1.0 + kappa) / radius
    settle_slips(c, state)
    t_case = 2.0 * (fx_front * radius + rr[0] * radius)
    engine_speed = overall_ratio * state[W_FL]
    t_engine = t_case / (overall_ratio * c.driveline_efficiency)  # inverse of case_torque_nm
    full = engine_torque_nm(c, engine_speed, 1.0)
    coast = engine_torque_nm(c, engine_speed, 0.0)
    return state, (t_engine - coast) / (full - coast)


def steady_turn_state(c: VehicleConstants, tyre, diff: DiffModel, state: np.ndarray,
                      radius_m: float, direction: int, overall_ratio: float) -> float:
    """Turn a steady straight ``state`` into steady running on a circle, in place; returns the
    throttle that holds it (``tyre``: the Magic Formula coefficients).

    At the straight state's speed V the yaw rate is r = V / R. With the steady body-axis
    accelerations (a_x = -v_y r, a_y = v_x r) and the steady roll angle of
    :func:`body_derivatives` (phi = m_s h_s a_y / (K_phi - m_s h_s g)), Newton's method (finite-
    difference Jacobian) finds the lateral velocity, the road wheel angle, the wheel speeds and
    the throttle for which the lateral, yaw, longitudinal and wheel equations of
    :func:`derivatives` balance, each tyre at its steady (kinematic) slip, from the kinematic
    guess (zero rear slip angle, steer L / R, wheel speeds from their centres' velocities
    v - r y_i). The driven pair turns as one if the differential can hold it so (|T_hold| <=
    T_lock, :mod:`lsd_core.differential`); else it slips, the outer wheel faster, and each
    front wheel balances on its own. The heading is set so the velocity is tangent to the
    circle.
    """
    speed = state[VX]
    yaw_rate = direction * speed / radius_m
    state[R] = yaw_rate
    ms_hs = c.sprung_mass_kg * c.sprung_height_above_axis_m
    roll_stiffness = c.roll_stiffness_front_nmprad + c.roll_stiffness_rear_nmprad
    wheels = np.empty(4)
    for i in range(4):
        _, y_i = wheel_position_m(c, i)
        wheels[i] = state[W_FL + i] * (speed - yaw_rate * y_i) / speed
    guess = [yaw_rate * c.cg_to_rear_m, direction * c.wheelbase_m / radius_m]
    dstate, aux = np.empty(N_STATE), np.empty(N_AUX)

    def balance(x: np.ndarray, mode: int) -> np.ndarray:
        vy, steer, throttle = x[0], x[1], x[-1]
        state[VY], state[VX], state[STEER] = vy, math.sqrt(speed**2 - vy**2), steer
        front = (x[2], x[2]) if mode == STUCK else (x[2], x[3])
        state[W_FL], state[W_FR], state[W_RL], state[W_RR] = *front, x[-3], x[-2]
        # the steady body-axis accelerations, and the roll angle that balances a_y
        state[AXF], state[AYF] = -vy * yaw_rate, state[VX] * yaw_rate
        state[PHI] = steady_roll_angle_rad(c, state, ms_hs * state[AYF] / (
            roll_stiffness - ms_hs * GRAVITY_MPS2))
        settle_slips(c, state)
        derivatives(c, tyre, diff, state, Commands(steer, throttle, 0.0, overall_ratio, math.nan),
                    mode, dstate, aux)
        rows = [VY, R, VX, W_FL] + ([] if mode == STUCK else [W_FR]) + [W_RL, W_RR]
        return dstate[np.array(rows)]

    stuck = _newton(balance, STUCK, np.array(
        [*guess, 0.5 * (wheels[0] + wheels[1]), wheels[2], wheels[3], 0.3]))
    x, mode = stuck, STUCK
    balance(x, mode)
    if not diff.spool and abs(aux[A_TROAD] - aux[A_TROAD + 1]) > aux[A_TLOCK]:
        mode = LEFT_FASTER if direction < 0 else RIGHT_FASTER  # the outer wheel is faster
        x = _newton(balance, mode, np.array([*stuck[:2], wheels[0], wheels[1], *stuck[3:]]))
    balance(x, mode)
    state[PSI] = -math.atan2(x[0], state[VX])  # velocity along the path's start tangent
    return float(x[-1])


@jit
def _roll_excess_nm(c: VehicleConstants, work: np.ndarray, loads: np.ndarray,
                    phi_rad: float) -> tuple[float, int]:
    """The suspension's roll moment less m_s h_s (a_y + g phi) at roll angle ``phi_rad``,
    and the number of wheels lifted there."""
    work[PHI] = phi_rad
    moment, lifted = wheel_loads_n(c, work, loads)
    return moment - c.sprung_mass_kg * c.sprung_height_above_axis_m * (
        work[AYF] + GRAVITY_MPS2 * phi_rad), lifted


def steady_roll_angle_rad(c: VehicleConstants, state: np.ndarray, linear_rad: float) -> float:
    """The steady roll angle at the lateral acceleration ``state[AYF]`` (no roll rate): the
    suspension's roll moment of :func:`wheel_loads_n` balancing m_s h_s (a_y + g phi)
    (:func:`body_derivatives` at rest). ``linear_rad``, the angle with every wheel on the
    ground, is the answer unless an inner wheel lifts there; then the balance is solved by
    bisection to round-off (deterministic). A car that would stand on two wheels has no steady
    roll angle: a ValueError."""
    phi = steady_roll_angle_or_nan(c, state, linear_rad)
    if math.isnan(phi):
        raise ValueError("no steady state: the car would stand on two wheels")
    return phi


@jit
def steady_roll_angle_or_nan(c: VehicleConstants, state: np.ndarray,
                             linear_rad: float) -> float:
    """:func:`steady_roll_angle_rad`, NaN where the car would stand on two wheels."""
    loads = np.empty(4)
    work = state.copy()
    work[PHID] = 0.0
    if _roll_excess_nm(c, work, loads, linear_rad)[1] == 0:
        return linear_rad
    lo, hi = linear_rad, linear_rad
    for _ in range(60):  # widen until the suspension holds the body (or two wheels)
        hi *= 2.0
        f, lifted = _roll_excess_nm(c, work, loads, hi)
        if (f > 0.0) == (linear_rad > 0.0):
            break  # held: the balance is in [lo, hi], on three wheels or four
        if lifted == 2:
            return math.nan
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if not min(lo, hi) < mid < max(lo, hi):
            break
        if (_roll_excess_nm(c, work, loads, mid)[0] > 0.0) == (linear_rad > 0.0):
            hi = mid
        else:
            lo = mid
    phi = 0.5 * (lo + hi)
    return math.nan if _roll_excess_nm(c, work, loads, phi)[1] == 2 else phi


def _newton(balance, mode: int, x: np.ndarray) -> np.ndarray:
    """Newton's method with a forward-difference Jacobian on ``balance(x, mode)`` (steps:
    1e-5 m/s and 1e-6 rad for v_y and steer, 1e-4 rad/s for wheel speeds, 1e-5 of throttle).

    A wheel off the ground (the inner rear on a tight, fast circle) has no force to balance,
    so its speed is free and the Jacobian singular: the step is then the least-squares one,
    which leaves that speed as guessed (its kinematic free-rolling speed). No convergence in 20
    iterations (a circle beyond the car's steady limit) is a ValueError.
    """
    steps = np.array([1e-5, 1e-6] + [1e-4] * (x.size - 3) + [1e-5])
    for _ in range(20):
        try:
            f = balance(x, mode)
            jacobian = np.column_stack([(balance(x + np.eye(x.size)[k] * steps[k], mode) - f)
                                        / steps[k] for k in range(x.size)])
            try:
                dx = np.linalg.solve(jacobian, -f)
            except np.linalg.LinAlgError:
                dx = np.linalg.lstsq(jacobian, -f, rcond=None)[0]
        except (ValueError, ArithmeticError):
            break
        x = x + dx
        if np.all(np.abs(dx) <= steps):
            return x
    raise ValueError("no steady state: the steady-turn solver did not converge")


def settle_slips(c: VehicleConstants, state: np.ndarray) -> None:
    """Set each tyre's lagging slip ratio to its kinematic value (its steady state) in place."""
    for i in range(4):
        delta = state[STEER] if i < 2 else 0.0
        vcx, vcy = wheel_centre_velocity_mps(c, state, i, math.cos(delta), math.sin(delta))
        state[KAPPA_FL + i] = slip_quantities(vcx, vcy, state[W_FL + i], c.wheel_radius_m,
                                              c.vx_low_mps)[0]
