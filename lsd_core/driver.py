"""The driver: path-following steering with a previewed curvature feedforward, PI throttle
with slip saturation, gear choice.

Steering (the feedforward-feedback path tracker of Kapania and Gerdes, "Design of a feedback-
feedforward steering controller for accurate path tracking and stability at the limits of
handling", Vehicle System Dynamics 53 (2015) 1687-1704, with the path preview in the
feedforward): the feedforward is the steady-state steer of the path curvature ahead,
(L + K_ug V^2) kappa_ahead, kappa_ahead being the path's mean curvature between
``V feedforward_window_s[0]`` and ``V feedforward_window_s[1]`` ahead of the car (the heading
change of the path over that stretch over its length; it ramps the steer in over the window, as
a driver turns in before a bend). The feedback acts on the lateral error projected a lookahead
distance ahead along the car's course, e + x_la sin(chi - psi_line), where psi_line is the
path's heading averaged over a window of the same length centred on the car: the heading of
the line the feedforward steers, so the feedback does not resist the turn-in (on a straight or
an arc it is the path's own heading). A leaky integral of
the lateral error (time constant ``path_error_integral_time_s``) that trims the feedforward's
model error on a long bend or a skid pan and forgets a bend soon after it. The path gains
are given at a reference speed and scheduled with speed (:func:`scheduled_path_gains`) so the
path error's loop is the same at every speed. In the driver's own steady-state model a steer
delta turns the car on a curvature delta / (L + K_ug V^2), so with de/dt = V sin(chi - psi)
the loop on the error is, linearised, e'' + G (x_la / V) e' + G e = 0 with
G = K_p V^2 / (L + K_ug V^2), the lateral acceleration asked per metre of error: fixed gains
give G at 15 m/s a third of its value at 27.5 and let a bend's error linger. K_p and K_I are
scaled by (L + K_ug V^2) / V^2, holding G, and the lookahead grows in proportion to speed (a
fixed preview time), holding the damping G x_la / V too; the yaw rate gain is not scheduled
(it damps the car's own yaw at the limit). The course chi = psi + beta takes the share
``course_sideslip_model_share`` of its sideslip from the path's steady-state sideslip
(:func:`steady_state_sideslip_rad`, as Kapania and Gerdes' feedback does) and the rest from
the car's own: the car's sideslip swings with its yaw on the limit and would feed that swing
back into the steer, the model's follows the path (0: the car's own alone). The command is
limited to the steering range and reaches the road wheels through a first-order lag (the
driver's neuromuscular and steering response). This is the paper's driver: path preview, no
limit on the slip angle it steers the front tyres to. An option that is not the paper's,
``front_slip_limit_factor`` > 0, also keeps the steer within that factor times the front tyres'
peak slip angle (:func:`front_slip_limited_steer_rad`); 0, the default, leaves it off.

Speed: a PI controller on the speed error gives a throttle in [0, 1]. As in [PAPER] Sec. 3,
the throttle is saturated when a driven tyre passes the slip ratio of its peak longitudinal
force (at its current load). The throttle is scaled by a factor in [0, 1] that integrates
slip_saturation_rate_per_s (1 - kappa / kappa_peak): it falls while a driven tyre is past its
peak and returns to 1 below it, so a spinning wheel is held at its peak slip in steady state
(integral action, as a traction control's slip controller; a proportional cut leaves the wheel
spinning past the peak, and a high proportional gain makes a limit cycle with the wheel's spin
mode). The integral (of the
speed error: the distance lag) only moves while the error is within
``speed_integral_band_mps`` and no limit is pushed (conditional integration, Astrom and
Hagglund, *Advanced PID Control*, 2006, Sec. 3.5): it trims the throttle that holds a speed,
but distance lost while the car could not hold its speed is not won back by running above the
target afterwards.

Brakes, where the manoeuvre lets the driver brake to its target (the paper's driver only
drives): the same PI's demand below zero is the brake pedal, within [0, 1], and the pedal is
scaled by a second slip saturation on the largest braking slip, -kappa / kappa_peak, of the
tyres that carry their share of their axle's load (``JUDGED_LOAD_SHARE``; the
throttle's integral rate, its own proportional gain; in a turn the inner front, with the
same brake torque on less load, reaches its peak first), so a driver at the limit
holds the tyres near their peak braking slip instead of locking them (a racing driver's
threshold braking); ``brake_slip_saturation`` false turns it off, leaving the wheels free to
lock as a car without ABS does under a full pedal.

The driver is a sampled controller: it runs every ``sample_time_s`` (a whole number of
integration steps; 0, the default: every step) on the state at the start of its sample, and
its commands are held until the next; given a time, the integration step can be refined
without changing the controller (the car's convergence is then the integrator's alone).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar, NamedTuple

from lsd_core.compiled import jit
from lsd_core.params import ParameterError, check_below, check_fields
from lsd_core.path import Path, mean_curvature_1pm, mean_heading_rad
from lsd_core.tyre import (
    SideForceCurve,
    side_force_curve,
    side_force_on_curve_n,
    side_force_peak_tan,
)
from lsd_core.units import GRAVITY_MPS2, RADPS_PER_RPM
from lsd_core.vehicle import (
    VehicleConstants,
    aero_drag_n,
    case_torque_nm,
    engine_torque_nm,
    equivalent_mass_kg,
    rolling_resistance_force_n,
)

#: The brake slip saturation judges a wheel carrying at least this share of its axle's mean
#: load: in a turn under braking this car's inner front carries a quarter to a half of it and
#: is judged (a racing driver does not lock it), an inner rear in the air is not.
JUDGED_LOAD_SHARE = 0.25


@jit
def judges_wheel(fz_n: float, axle_fz_n: float) -> bool:
    """Whether the brake slip saturation judges a wheel of load ``fz_n`` on an axle carrying
    ``axle_fz_n``: at least ``JUDGED_LOAD_SHARE`` of the axle's mean load."""
    return fz_n >= 0.5 * JUDGED_LOAD_SHARE * axle_fz_n


class DriverGains(NamedTuple):
    """The driver as the compiled loop reads it (SI units), from :meth:`DriverParams.gains`."""

    path_error_gain_radpm: float
    lookahead_distance_m: float
    feedforward_window_s: tuple[float, float]
    understeer_gradient_radpmps2: float
    yaw_rate_gain_s: float
    steer_limit_rad: float
    path_error_integral_gain_radpms: float
    path_error_integral_time_s: float
    front_slip_limit_factor: float
    speed_kp_per_mps: float
    speed_ki_per_m: float
    speed_integral_band_mps: float
    slip_saturation_gain: float
    slip_saturation_rate_per_s: float
    upshift_radps: float
    downshift_radps: float
    brake_slip_saturation: bool
    brake_slip_saturation_gain: float
    gain_reference_speed_mps: float
    course_sideslip_model_share: float


@dataclass(frozen=True)
class DriverParams:
    """Driver model gains and limits (degrees and rpm at this config edge)."""

    path_error_gain_radpm: float
    lookahead_distance_m: float
    feedforward_window_s: tuple[float, float]
    understeer_gradient_degpg: float
    yaw_rate_gain_s: float
    path_error_integral_gain_radpms: float
    path_error_integral_time_s: float
    steer_limit_deg: float
    steer_time_constant_s: float
    front_slip_limit_factor: float
    speed_kp_per_mps: float
    speed_ki_per_m: float
    speed_integral_band_mps: float
    slip_saturation_gain: float
    slip_saturation_rate_per_s: float
    upshift_rpm: float
    downshift_rpm: float
    # the runs stored before the driver braked have no such keys (none of them braked)
    brake_slip_saturation: bool = True
    brake_slip_saturation_gain: float = 1.0
    # the runs stored before the driver had its own sample time were sampled every step (0)
    sample_time_s: float = 0.0
    # the runs stored before the path gains were scheduled with speed had them fixed (0)
    gain_reference_speed_mps: float = 0.0
    # the runs stored before the course feedback had a sideslip model fed back the car's own
    course_sideslip_model_share: float = 0.0

    prefix: ClassVar[str] = "driver"

    def __post_init__(self) -> None:
        # upper bounds: far beyond any tuning that keeps a car on its path
        check_fields(self, self.prefix, {
            "path_error_gain_radpm": (0.0, 10.0, True, False, "rad/m"),
            "lookahead_distance_m": (0.0, 100.0, False, False, "m"),
            "understeer_gradient_degpg": (-10.0, 10.0, False, False, "deg/g"),
            "yaw_rate_gain_s": (0.0, 10.0, False, False, "rad per rad/s"),
            "path_error_integral_gain_radpms": (0.0, 100.0, False, False, "rad/(m s)"),
            "path_error_integral_time_s": (0.0, 1000.0, True, False, "s"),
            "steer_limit_deg": (0.0, 90.0, True, True, "degrees"),
            "steer_time_constant_s": (0.0, 1.0, True, False, "s"),
            "front_slip_limit_factor": (0.0, 100.0, False, False,
                                        "x peak slip angle (0: no limit)"),
            "speed_kp_per_mps": (0.0, 100.0, False, False, "1/(m/s)"),
            "speed_ki_per_m": (0.0, 100.0, False, False, "1/m"),
            "speed_integral_band_mps": (0.0, 100.0, True, False, "m/s"),
            "slip_saturation_gain": (0.0, 1000.0, False, False, ""),
            "slip_saturation_rate_per_s": (0.0, 10000.0, False, False, "1/s"),
            "brake_slip_saturation_gain": (0.0, 1000.0, False, False, ""),
            "upshift_rpm": (0.0, 30000.0, True, False, "rpm"),
            "downshift_rpm": (0.0, 30000.0, True, False, "rpm"),
            "sample_time_s": (0.0, 0.1, False, False, "s (0: every integration step)"),
            "gain_reference_speed_mps": (0.0, 100.0, False, False,
                                         "m/s (0: gains fixed at every speed)"),
            "course_sideslip_model_share": (0.0, 1.0, False, False,
                                            "(0: the car's own sideslip)"),
        })
        window = tuple(float(t) for t in self.feedforward_window_s)
        if len(window) != 2 or not 0.0 <= window[0] < window[1] <= 5.0:
            raise ParameterError(f"{self.prefix}.feedforward_window_s", list(window),
                                 "must be two preview times [start, end], 0 <= start < end "
                                 "<= 5 s")
        check_below(self, self.prefix, "downshift_rpm", "upshift_rpm")
        if not isinstance(self.brake_slip_saturation, bool):
            raise ParameterError(f"{self.prefix}.brake_slip_saturation",
                                 self.brake_slip_saturation, "must be true or false")
        object.__setattr__(self, "feedforward_window_s", window)

    def gains(self) -> DriverGains:
        """The kernel record of this driver (degrees, g and rpm converted to SI)."""
        return DriverGains(
            self.path_error_gain_radpm, self.lookahead_distance_m, self.feedforward_window_s,
            math.radians(self.understeer_gradient_degpg) / GRAVITY_MPS2,
            self.yaw_rate_gain_s, math.radians(self.steer_limit_deg),
            self.path_error_integral_gain_radpms,
            self.path_error_integral_time_s, self.front_slip_limit_factor,
            self.speed_kp_per_mps, self.speed_ki_per_m,
            self.speed_integral_band_mps, self.slip_saturation_gain,
            self.slip_saturation_rate_per_s,
            self.upshift_rpm * RADPS_PER_RPM, self.downshift_rpm * RADPS_PER_RPM,
            self.brake_slip_saturation, self.brake_slip_saturation_gain,
            self.gain_reference_speed_mps, self.course_sideslip_model_share)


class PathGains(NamedTuple):
    """The path feedback's gains at one speed (:func:`scheduled_path_gains`)."""

    error_gain_radpm: float
    lookahead_m: float
    integral_gain_radpms: float


#: Below this speed the scheduled path gains stay at their value here (the schedule's 1/V^2
#: grows without bound as the car stops).
SCHEDULE_MIN_SPEED_MPS = 5.0


@jit
def steady_steer_per_lateral_acceleration(wheelbase_m: float, gains: DriverGains,
                                          speed_mps: float) -> float:
    """The driver's steady-state steer per m/s^2 of lateral acceleration at ``speed_mps``,
    (L + K_ug V^2) / V^2 (rad s^2/m; the bicycle model's steady turn, Gillespie, *Fundamentals
    of Vehicle Dynamics*, Ch. 6)."""
    return (wheelbase_m + gains.understeer_gradient_radpmps2 * speed_mps**2) / speed_mps**2


@jit
def scheduled_path_gains(gains: DriverGains, wheelbase_m: float,
                         speed_mps: float) -> PathGains:
    """The path error gain (rad/m), lookahead (m) and error integral gain (rad/(m s)) at
    ``speed_mps``: the config's values at ``gains.gain_reference_speed_mps``, the two gains
    scaled by the steady steer per lateral acceleration
    (:func:`steady_steer_per_lateral_acceleration`) and the lookahead in proportion to speed
    (below ``SCHEDULE_MIN_SPEED_MPS``, their values there); a reference speed of 0: the values
    as they are at every speed."""
    reference = gains.gain_reference_speed_mps
    if reference <= 0.0:
        return PathGains(gains.path_error_gain_radpm, gains.lookahead_distance_m,
                         gains.path_error_integral_gain_radpms)
    speed = max(speed_mps, SCHEDULE_MIN_SPEED_MPS)
    scale = (steady_steer_per_lateral_acceleration(wheelbase_m, gains, speed)
             / steady_steer_per_lateral_acceleration(wheelbase_m, gains, reference))
    return PathGains(gains.path_error_gain_radpm * scale,
                     gains.lookahead_distance_m * speed / reference,
                     gains.path_error_integral_gain_radpms * scale)


#: :func:`axle_slip_angle_for_force_rad` stops once the axle's force is this close to the one
#: asked, relative to it (a slip angle within about 1e-8 rad), or after this many steps.
SLIP_ANGLE_FORCE_TOLERANCE = 1e-7
SLIP_ANGLE_MAX_STEPS = 60


@jit
def _axle_force_and_slope(left: SideForceCurve, right: SideForceCurve,
                          tan_alpha: float) -> tuple[float, float]:
    """An axle's Fy0 (N) at tan(alpha) and its slope per unit tan(alpha): the left tyre as its
    file describes it, the right one its mirror image, Fy(t) = -Fy_file(-t)
    (:func:`lsd_core.tyre.mounted_tyre_forces`)."""
    f_left, k_left = side_force_on_curve_n(left, tan_alpha)
    f_right, k_right = side_force_on_curve_n(right, -tan_alpha)
    return f_left - f_right, k_left + k_right


@jit
def axle_side_force_n(left: SideForceCurve, right: SideForceCurve, alpha_rad: float) -> float:
    """The pure-slip side force (N, ISO-W) of an axle's two tyres at the slip angle
    ``alpha_rad`` (Pacejka's Fy0 on each tyre's :class:`lsd_core.tyre.SideForceCurve`; the right
    tyre mounted as the mirror image of the left)."""
    return _axle_force_and_slope(left, right, math.tan(alpha_rad))[0]


@jit
def axle_slip_angle_for_force_rad(left: SideForceCurve, right: SideForceCurve,
                                  fy_n: float) -> float:
    """The slip angle (rad) at which an axle's two tyres carry ``fy_n`` between them
    (:func:`axle_side_force_n` inverted by Newton's method on tan(alpha) from zero slip, kept
    inside the bracket the steps find and bisecting where a step leaves it: Press et al.,
    *Numerical Recipes*, 3rd ed., 2007, Sec. 9.4, rtsafe; deterministic); beyond what they carry,
    the slip angle of the larger of the two tyres' peaks; 0 for no force or one they carry at
    zero slip (the tyres' fitted offsets)."""
    if fy_n == 0.0:
        return 0.0
    sign = 1.0 if fy_n > 0.0 else -1.0
    force, slope = _axle_force_and_slope(left, right, 0.0)
    residual = sign * (force - fy_n)  # rises along tan(alpha) = toward * tau from here
    if residual >= 0.0 or slope == 0.0:  # carried at zero slip, or both tyres in the air
        return 0.0
    toward = math.copysign(1.0, sign * slope)
    rise = abs(slope)
    tau, low, high = 0.0, 0.0, math.inf
    for _ in range(SLIP_ANGLE_MAX_STEPS):
        step = tau - residual / rise if rise > 0.0 else math.inf
        if not low < step < high:
            if high == math.inf:  # no slip yet above the root: is the force within reach?
                high = max(toward * side_force_peak_tan(left, toward) if left.d_n > 0.0 else 0.0,
                           -toward * side_force_peak_tan(right, -toward)
                           if right.d_n > 0.0 else 0.0)
                if sign * (_axle_force_and_slope(left, right, toward * high)[0] - fy_n) <= 0.0:
                    return math.atan(toward * high)
            step = 0.5 * (low + high)
        tau = step
        force, slope = _axle_force_and_slope(left, right, toward * tau)
        residual = sign * (force - fy_n)
        rise = sign * toward * slope
        if abs(residual) <= SLIP_ANGLE_FORCE_TOLERANCE * abs(fy_n):
            break
        if residual < 0.0:
            low = tau
        else:
            high = tau
    return math.atan(toward * tau)


@jit
def steady_state_sideslip_rad(car: VehicleConstants, tyre, curvature_1pm: float,
                              speed_mps: float, fz_rear_left_n: float,
                              fz_rear_right_n: float) -> float:
    """The sideslip (rad) of a steady turn of ``curvature_1pm`` at ``speed_mps``,
    beta_ss = b kappa + alpha_r (ISO-W: tan(alpha) = Vcy / Vcx): the rear axle carries its share
    a / L of the turn's lateral force m V^2 kappa (Gillespie, *Fundamentals of Vehicle
    Dynamics*, Ch. 6) at the slip angle alpha_r its tyres take for it at their loads
    (:func:`axle_slip_angle_for_force_rad`), as the steady-state sideslip of Kapania and
    Gerdes (VSD 53 (2015)) from the tyre's own curve."""
    if curvature_1pm == 0.0:  # a straight: no evaluation of the tyre
        return 0.0
    rear_force = (car.mass_kg * speed_mps**2 * curvature_1pm * car.cg_to_front_m
                  / car.wheelbase_m)
    alpha_rear = axle_slip_angle_for_force_rad(side_force_curve(tyre, fz_rear_left_n),
                                               side_force_curve(tyre, fz_rear_right_n),
                                               rear_force)
    return car.cg_to_rear_m * curvature_1pm + alpha_rear


@jit
def feedback_course_rad(gains: DriverGains, heading_rad: float, sideslip_rad: float,
                        model_sideslip_rad: float) -> float:
    """The course the lookahead feedback projects the error along, chi = psi + beta with the
    sideslip beta the share ``course_sideslip_model_share`` of the steady-state model's
    (:func:`steady_state_sideslip_rad`) and the rest the car's own."""
    share = gains.course_sideslip_model_share
    return heading_rad + (1.0 - share) * sideslip_rad + share * model_sideslip_rad


@jit
def path_steer_rad(path: Path, gains: DriverGains, wheelbase_m: float, speed_mps: float,
                   course_rad: float, yaw_rate_radps: float, s_m: float, lateral_error_m: float,
                   error_integral_ms: float) -> float:
    """Steering command (road wheel angle, rad; > 0 steers left), see the module docstring.

    delta = (L + K_ug V^2) kappa_ahead - K_p (e + x_la sin(chi - psi_line)) - K_I int(e dt)
    - K_r (r - V kappa_ahead), with e the car's lateral offset from the path (> 0 to its left)
    at its projection ``s_m``, chi its course (velocity direction), psi_line the heading of the
    line it steers and r the yaw rate, fed back against the yaw rate of that line; K_p, x_la
    and K_I at this speed from :func:`scheduled_path_gains`.
    """
    near_s, far_s = gains.feedforward_window_s
    ahead = mean_curvature_1pm(path, s_m + speed_mps * near_s, s_m + speed_mps * far_s)
    feedforward = (wheelbase_m + gains.understeer_gradient_radpmps2 * speed_mps**2) * ahead
    # the line the feedforward steers: the path's heading averaged over a window of the same
    # length centred on the car (equal to the path's on a straight or an arc)
    half = 0.5 * speed_mps * (far_s - near_s)
    line_heading = mean_heading_rad(path, s_m - half, s_m + half)
    course_error = (course_rad - line_heading + math.pi) % (2.0 * math.pi) - math.pi
    feedback = scheduled_path_gains(gains, wheelbase_m, speed_mps)
    projected = lateral_error_m + feedback.lookahead_m * math.sin(course_error)
    yaw_rate_error = yaw_rate_radps - speed_mps * ahead
    delta = (feedforward - feedback.error_gain_radpm * projected
             - feedback.integral_gain_radpms * error_integral_ms
             - gains.yaw_rate_gain_s * yaw_rate_error)
    return min(max(delta, -gains.steer_limit_rad), gains.steer_limit_rad)


@jit
def front_slip_limited_steer_rad(steer_rad: float, front_velocity_angle_rad: float,
                                 peak_slip_angle_rad: float, factor: float) -> float:
    """The steer kept within ``factor`` times the front tyres' peak slip angle of the front
    axle's velocity direction (front slip alpha ~ beta_f - delta): steering further only
    loses side force, which a racing driver feels as the steering going light (the aligning
    moment falls past the peak; Milliken and Milliken, *Race Car Vehicle Dynamics*, Ch. 2)."""
    reach = factor * peak_slip_angle_rad
    return min(max(steer_rad, front_velocity_angle_rad - reach),
               front_velocity_angle_rad + reach)


@jit
def slip_saturation_scale(integral: float, slip_over_peak: float, gain: float,
                          rate_per_s: float, dt_s: float) -> tuple[float, float]:
    """The slip saturation's throttle scale: a PI controller on the slip beyond the peak.

    ``slip_over_peak`` is the largest kappa / kappa_peak of the driven wheels; with the error
    x = 1 - kappa / kappa_peak, the scale is ``integral`` + ``gain`` x within [0, 1], and the
    integral takes ``rate_per_s`` x dt within [0, 1] (forward Euler). Below every tyre's peak
    the scale is 1; a spinning tyre is held at its peak slip in steady state ([PAPER] Sec. 3:
    the throttle saturated at the slip of peak force). Returns (new integral, scale).
    """
    error = 1.0 - slip_over_peak
    integral = min(max(integral + rate_per_s * error * dt_s, 0.0), 1.0)
    return integral, min(max(integral + gain * error, 0.0), 1.0)


@jit
def pedal_feedforward(car: VehicleConstants, speed_mps: float, overall_ratio: float,
                      acceleration_mps2: float) -> float:
    """The pedal that gives ``acceleration_mps2`` straight at this speed in the engaged gear:
    > 0 throttle, < 0 brake (-1: full pedal), within [-1, 1], from the longitudinal balance
    m_eq a = F_engine - F_drag - C_rr m g - F_brake (Gillespie, Ch. 2; m_eq the
    :func:`~lsd_core.vehicle.equivalent_mass_kg` in the gear engaged): the throttle between the
    engine's coast and full-load force at the wheels, the brakes below the coast force, their
    full-pedal force 2 (T_front + T_rear) / R. 0 in neutral (a shift under way)."""
    if overall_ratio == 0.0:
        return 0.0
    radius = car.wheel_radius_m
    engine_radps = overall_ratio * speed_mps / radius
    full = case_torque_nm(car, overall_ratio, engine_torque_nm(car, engine_radps, 1.0)) / radius
    coast = case_torque_nm(car, overall_ratio, engine_torque_nm(car, engine_radps, 0.0)) / radius
    need = (equivalent_mass_kg(car, overall_ratio) * acceleration_mps2
            + aero_drag_n(car, speed_mps)
            + rolling_resistance_force_n(car, car.mass_kg * GRAVITY_MPS2))
    if need >= coast:
        return min((need - coast) / (full - coast), 1.0)
    brakes_n = 2.0 * (car.brake_torque_front_nm + car.brake_torque_rear_nm) / radius
    return max((need - coast) / brakes_n, -1.0) if brakes_n > 0.0 else 0.0


@jit
def throttle_update(speed_error_mps: float, integral_m: float, dt_s: float, kp: float,
                    ki: float, integral_band_mps: float, scale: float, brakes: bool,
                    brake_scale: float, feedforward: float) -> tuple[float, float, float, float]:
    """PI throttle in [0, 1], on top of a ``feedforward`` pedal (:func:`pedal_feedforward`; 0
    for a held target), times the slip saturation's ``scale`` and, where the driver
    ``brakes``, the brake pedal: the demand below zero, within [0, 1], times the brake slip
    saturation's ``brake_scale``. Returns (throttle, brake pedal, new integral, cut), the cut
    being the throttle the saturation took off the demand.

    The integral of the speed error (m) only moves while |error| <= ``integral_band_mps`` and
    when that does not push further into a limit (conditional integration).
    """
    raw = feedforward + kp * speed_error_mps + ki * integral_m
    demand = min(max(raw, 0.0), 1.0)
    throttle = demand * scale
    brake = min(max(-raw, 0.0), 1.0) * brake_scale if brakes else 0.0
    pushing_up = speed_error_mps > 0.0 and (raw >= 1.0 or scale < 1.0)
    pushing_down = speed_error_mps < 0.0 and (
        (raw <= -1.0 or brake_scale < 1.0) if brakes else raw <= 0.0)
    if abs(speed_error_mps) <= integral_band_mps and not (pushing_up or pushing_down):
        integral_m += speed_error_mps * dt_s
    return throttle, brake, integral_m, demand - throttle


@jit
def select_gear(gear: int, driven_wheel_speed_radps: float, overall_ratios: Sequence[float],
                upshift_radps: float, downshift_radps: float) -> int:
    """Gear index (0 = first) after an instant up- or downshift at the shift speeds."""
    if gear + 1 < len(overall_ratios) and \
            driven_wheel_speed_radps * overall_ratios[gear] > upshift_radps:
        return gear + 1
    if gear > 0 and driven_wheel_speed_radps * overall_ratios[gear] < downshift_radps and \
            driven_wheel_speed_radps * overall_ratios[gear - 1] < upshift_radps:
        return gear - 1
    return gear


def starting_gear(driven_wheel_speed_radps: float, overall_ratios: Sequence[float],
                  upshift_rpm: float) -> int:
    """The lowest gear whose engine speed is below the upshift speed."""
    for gear, ratio in enumerate(overall_ratios):
        if driven_wheel_speed_radps * ratio <= upshift_rpm * RADPS_PER_RPM:
            return gear
    raise ValueError(f"speed {driven_wheel_speed_radps:.1f} rad/s at the driven wheels is above "
                     "what top gear reaches below the upshift speed")
