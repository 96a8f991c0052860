"""The driver: path-preview steering, PI throttle with slip saturation, gear choice.

Steering (after Sharp, Casanova and Symonds, "A mathematical model for driver steering
control, with design, tuning and performance results", VSD 33 (2000) 289-326): the path's
lateral offsets at several preview points ahead of the car, along its heading at
``speed * preview_time``, each saturated and weighted by a gain that falls with preview
distance, plus a heading-error term and a leaky integral of the car's own lateral error
(time constant ``path_error_integral_time_s``), which takes out most of the steady offset on a
long bend or a skid pan, where a purely proportional preview driver settles off the line, yet
forgets a bend soon after it. The command is limited to the steering range and reaches the road
wheels through a first-order lag (the driver's neuromuscular and steering response).

Speed: a PI controller on the speed error gives a throttle in [0, 1]. As in [PAPER] Sec. 3,
the throttle is saturated when a driven tyre passes the slip ratio of its peak longitudinal
force (at its current load): beyond it the throttle is scaled by
1 - slip_saturation_gain (kappa / kappa_peak - 1), and the integrator holds (anti-windup).

The driver runs once per integration step on the state at the step's start (a sampled
controller) and its commands are held over the step.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar, NamedTuple

import numpy as np

from lsd_core.compiled import jit
from lsd_core.params import ParameterError, check_below, check_fields
from lsd_core.path import Path, project
from lsd_core.units import RADPS_PER_RPM


class DriverGains(NamedTuple):
    """The driver as the compiled loop reads it (SI units), from :meth:`DriverParams.gains`."""

    preview_times_s: np.ndarray
    preview_gains_radpm: np.ndarray
    heading_gain: float
    preview_error_limit_m: float
    minimum_preview_speed_mps: float
    steer_limit_rad: float
    path_error_integral_gain_radpms: float
    path_error_integral_time_s: float
    speed_kp_per_mps: float
    speed_ki_per_m: float
    slip_saturation_gain: float
    upshift_radps: float
    downshift_radps: float


@dataclass(frozen=True)
class DriverParams:
    """Driver model gains and limits (degrees and rpm at this config edge)."""

    preview_times_s: tuple[float, ...]
    preview_gains_radpm: tuple[float, ...]
    heading_gain: float
    path_error_integral_gain_radpms: float
    path_error_integral_time_s: float
    preview_error_limit_m: float
    minimum_preview_speed_mps: float
    steer_limit_deg: float
    steer_time_constant_s: float
    speed_kp_per_mps: float
    speed_ki_per_m: float
    slip_saturation_gain: float
    upshift_rpm: float
    downshift_rpm: float

    prefix: ClassVar[str] = "driver"

    def __post_init__(self) -> None:
        # upper bounds: far beyond any tuning that keeps a car on its path
        check_fields(self, self.prefix, {
            "heading_gain": (0.0, 100.0, False, False, "rad/rad"),
            "path_error_integral_gain_radpms": (0.0, 100.0, False, False, "rad/(m s)"),
            "path_error_integral_time_s": (0.0, 1000.0, True, False, "s"),
            "preview_error_limit_m": (0.0, 100.0, True, False, "m"),
            "minimum_preview_speed_mps": (0.0, 100.0, True, False, "m/s"),
            "steer_limit_deg": (0.0, 90.0, True, True, "degrees"),
            "steer_time_constant_s": (0.0, 1.0, True, False, "s"),
            "speed_kp_per_mps": (0.0, 100.0, False, False, "1/(m/s)"),
            "speed_ki_per_m": (0.0, 100.0, False, False, "1/m"),
            "slip_saturation_gain": (0.0, 1000.0, True, False, ""),
            "upshift_rpm": (0.0, 30000.0, True, False, "rpm"),
            "downshift_rpm": (0.0, 30000.0, True, False, "rpm"),
        })
        times = tuple(float(t) for t in self.preview_times_s)
        gains = tuple(float(g) for g in self.preview_gains_radpm)
        if not times or len(times) != len(gains):
            raise ParameterError(f"{self.prefix}.preview_gains_radpm", list(gains),
                                 f"must have one gain per preview time ({len(times)})")
        if any(not (0.0 < t < 10.0) for t in times):
            raise ParameterError(f"{self.prefix}.preview_times_s", list(times),
                                 "must be between 0 and 10 s")
        if any(not (0.0 <= g <= 100.0) for g in gains):
            raise ParameterError(f"{self.prefix}.preview_gains_radpm", list(gains),
                                 "must be between 0 and 100 rad/m")
        check_below(self, self.prefix, "downshift_rpm", "upshift_rpm")
        object.__setattr__(self, "preview_times_s", times)
        object.__setattr__(self, "preview_gains_radpm", gains)

    def gains(self) -> DriverGains:
        """The kernel record of this driver (degrees and rpm converted to SI)."""
        return DriverGains(
            np.array(self.preview_times_s), np.array(self.preview_gains_radpm),
            self.heading_gain, self.preview_error_limit_m, self.minimum_preview_speed_mps,
            math.radians(self.steer_limit_deg), self.path_error_integral_gain_radpms,
            self.path_error_integral_time_s, self.speed_kp_per_mps, self.speed_ki_per_m,
            self.slip_saturation_gain, self.upshift_rpm * RADPS_PER_RPM,
            self.downshift_rpm * RADPS_PER_RPM)


@jit
def preview_steer_rad(path: Path, gains: DriverGains, x_m: float, y_m: float,
                      heading_rad: float, speed_mps: float, s_hint_m: float,
                      path_heading_rad: float, error_integral_ms: float) -> float:
    """Steering command (road wheel angle, rad; > 0 steers left) from path preview (after
    Sharp, Casanova and Symonds 2000, see the module docstring).

    delta = -sum_i K_i sat(e_i) - K_psi (psi - psi_path) - K_I int(e_0 dt), with e_i the
    lateral offset from the path (> 0 to its left) of the point ``max(speed, v_min) t_i`` ahead
    along the car's heading and e_0 that of the car itself; ``s_hint_m`` and
    ``path_heading_rad`` are the car's own projection on the path (the caller has it).
    """
    reach = max(speed_mps, gains.minimum_preview_speed_mps)
    c, s = math.cos(heading_rad), math.sin(heading_rad)
    error_limit_m = gains.preview_error_limit_m
    times_s, weights_radpm = gains.preview_times_s, gains.preview_gains_radpm
    delta = 0.0
    for i in range(times_s.size):
        d = reach * times_s[i]
        _, e, _, _ = project(path, x_m + d * c, y_m + d * s, s_hint_m + d)
        delta -= weights_radpm[i] * min(max(e, -error_limit_m), error_limit_m)
    heading_error = (heading_rad - path_heading_rad + math.pi) % (2.0 * math.pi) - math.pi
    delta -= (gains.heading_gain * heading_error
              + gains.path_error_integral_gain_radpms * error_integral_ms)
    return min(max(delta, -gains.steer_limit_rad), gains.steer_limit_rad)


@jit
def throttle_update(speed_error_mps: float, integral_m: float, dt_s: float, kp: float,
                    ki: float, slip_over_peak: float,
                    saturation_gain: float) -> tuple[float, float]:
    """PI throttle in [0, 1] with slip saturation; returns (throttle, new integral).

    ``slip_over_peak`` is the largest kappa / kappa_peak of the driven wheels. The integral of
    the speed error (m) only moves when that does not push further into a limit.
    """
    raw = kp * speed_error_mps + ki * integral_m
    scale = 1.0
    if slip_over_peak > 1.0:
        scale = max(0.0, 1.0 - saturation_gain * (slip_over_peak - 1.0))
    throttle = min(max(raw, 0.0), 1.0) * scale
    pushing_up = speed_error_mps > 0.0 and (raw >= 1.0 or scale < 1.0)
    pushing_down = speed_error_mps < 0.0 and raw <= 0.0
    if not (pushing_up or pushing_down):
        integral_m += speed_error_mps * dt_s
    return throttle, integral_m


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
