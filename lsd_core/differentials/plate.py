"""Plate (Salisbury) limited-slip differential, [PAPER] Eqs. 1-3.

Ramp-loaded friction plates: below the critical input torque (T_dd in drive, T_dc in coast)
the preload and the housing friction A_p set the locking torque (Eq. 2), above it the ramp
thrust (Eq. 1); the plate friction coefficient depends on the speed difference (Eq. 3).

[PAPER] "The Influence of Torque and Speed Sensitive Differential Characteristics in a Front
        Wheel Drive Vehicle During On-Limit Manoeuvres", Eqs. 1-3.
[SHIG]  Uniform-pressure clutch theory: Shigley's Mechanical Engineering Design, Sec. 16-5
        (friction torque of an annular face = mu F (2/3)(Ro^3 - Ri^3)/(Ro^2 - Ri^2)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from lsd_core.differential import Differential
from lsd_core.params import check_below, check_count, check_fields
from lsd_core.units import RPM_PER_RADPS


def clutch_mean_radius_m(r_outer_m, r_inner_m):
    """Friction radius of an annular face under uniform pressure [SHIG], as in [PAPER] Eqs. 1-2.

    R_m = (2/3) (Ro^3 - Ri^3) / (Ro^2 - Ri^2).
    """
    return (2.0 / 3.0) * (r_outer_m**3 - r_inner_m**3) / (r_outer_m**2 - r_inner_m**2)


def plate_friction_coefficient(omega_d_radps, c_mu1, c_mu2_s_per_rad, c_mu3):
    """Plate friction coefficient vs speed difference, [PAPER] Eq. 3.

    mu_p = C_mu1 tanh(C_mu2 |omega_d|) + C_mu3. The paper writes omega_d in rpm; here C_mu2 is
    per rad/s (C_mu2 [s/rad] = C_mu2 [1/rpm] * 60 / 2 pi). |omega_d| makes the law even: the
    friction of a face does not depend on which wheel is faster.
    """
    return c_mu1 * np.tanh(c_mu2_s_per_rad * np.abs(omega_d_radps)) + c_mu3


def ramp_thrust_per_torque_per_m(ramp_angle_rad, ramp_friction, ramp_radius_m):
    """Axial clamp force per unit input torque of the ramp/crosspin pair, 1/m ([PAPER] Eq. 1).

    (cos(theta) - mu_r sin(theta)) / (R_r (sin(theta) + mu_r cos(theta))).
    """
    c, s = np.cos(ramp_angle_rad), np.sin(ramp_angle_rad)
    return (c - ramp_friction * s) / (ramp_radius_m * (s + ramp_friction * c))


def plate_ramp_locking_torque_nm(t_d_nm, ramp_angle_rad, ramp_friction, ramp_radius_m, mu_p,
                                 friction_faces, r_outer_m, r_inner_m):
    """Ramp locking torque T_lr, [PAPER] Eq. 1, for input torque |T_d| (N m).

    T_lr = (2/3) [ |T_d| / R_r (cos(th) - mu_r sin(th)) / (sin(th) + mu_r cos(th)) ] mu_p Z_f
    (Ro^3 - Ri^3) / (Ro^2 - Ri^2).
    """
    return (np.abs(t_d_nm)
            * ramp_thrust_per_torque_per_m(ramp_angle_rad, ramp_friction, ramp_radius_m)
            * mu_p * friction_faces * clutch_mean_radius_m(r_outer_m, r_inner_m))


def plate_preload_locking_torque_nm(t_d_nm, preload_n, mu_p, friction_faces, r_outer_m,
                                    r_inner_m, housing_friction):
    """Preload locking torque T_lp, [PAPER] Eq. 2.

    T_lp = (2/3) (Ro^3 - Ri^3) / (Ro^2 - Ri^2) mu_p F_p Z_f + A_p |T_d|.
    """
    return (clutch_mean_radius_m(r_outer_m, r_inner_m) * mu_p * preload_n * friction_faces
            + housing_friction * np.abs(t_d_nm))


def plate_critical_torque_nm(ramp_angle_rad, ramp_friction, ramp_radius_m, mu_p, preload_n,
                             friction_faces, r_outer_m, r_inner_m, housing_friction):
    """Critical input torque T_dd (drive angle) or T_dc (coast angle) where Eq. 1 = Eq. 2.

    From k |T| mu_p Z R_m = mu_p F_p Z R_m + A_p |T| with k the ramp thrust per torque:
    |T_crit| = mu_p F_p Z R_m / (k mu_p Z R_m - A_p); infinite when the ramp never overtakes.
    """
    ramp = (ramp_thrust_per_torque_per_m(ramp_angle_rad, ramp_friction, ramp_radius_m)
            * mu_p * friction_faces * clutch_mean_radius_m(r_outer_m, r_inner_m))
    slope = ramp - housing_friction
    preload = clutch_mean_radius_m(r_outer_m, r_inner_m) * mu_p * preload_n * friction_faces
    return np.where(slope > 0.0, preload / np.where(slope > 0.0, slope, 1.0), np.inf)


@dataclass(frozen=True)
class PlateParams:
    """Plate (Salisbury) differential, [PAPER] Eqs. 1-3."""

    ramp_angle_drive_deg: float
    ramp_angle_coast_deg: float
    ramp_friction: float
    ramp_radius_m: float
    friction_faces: int
    plate_outer_radius_m: float
    plate_inner_radius_m: float
    preload_n: float
    housing_friction: float
    c_mu1: float
    c_mu2_per_rpm: float
    c_mu3: float

    prefix: ClassVar[str] = "diff"

    def __post_init__(self) -> None:
        # upper bounds: the envelope of automotive plate differentials
        check_fields(self, self.prefix, {
            "ramp_friction": (0.0, 1.0, False, True, ""),
            "ramp_radius_m": (0.0, 0.5, True, False, "m"),
            "plate_outer_radius_m": (0.0, 0.5, True, False, "m"),
            "plate_inner_radius_m": (0.0, 0.5, False, False, "m"),
            "preload_n": (0.0, 1e5, False, False, "N"),
            "housing_friction": (0.0, 1.0, False, True, ""),
            "c_mu1": (0.0, 1.0, False, False, ""),
            "c_mu2_per_rpm": (0.0, 10.0, False, False, "1/rpm"),
            "c_mu3": (0.0, 1.0, True, False, ""),
        })
        check_count(f"{self.prefix}.friction_faces", self.friction_faces, high=100)
        check_below(self, self.prefix, "plate_inner_radius_m", "plate_outer_radius_m")
        # The ramp only clamps the plates while cos(th) > mu_r sin(th): th < atan(1/mu_r).
        limit = math.degrees(math.atan(1.0 / self.ramp_friction)) if self.ramp_friction else 90.0
        for name in ("ramp_angle_drive_deg", "ramp_angle_coast_deg"):
            check_fields(self, self.prefix, {name: (0.0, limit, True, True, "degrees")})

    def friction_coefficient(self, omega_d_radps):
        """mu_p of [PAPER] Eq. 3 at a speed difference (rad/s)."""
        return plate_friction_coefficient(omega_d_radps, self.c_mu1,
                                          self.c_mu2_per_rpm * RPM_PER_RADPS, self.c_mu3)

    def locking_torque_nm(self, t_d_nm, omega_d_radps):
        """T_p of [PAPER] Eqs. 1-3: preload region below T_dd/T_dc, ramp region above.

        That is the larger of Eqs. 1 and 2: T_lr - T_lp = s |T_d| - mu_p F_p Z R_m with s the
        ramp's slope less A_p (:func:`plate_critical_torque_nm`), which is negative below
        |T_crit| and positive above it, and never positive when s <= 0 (T_crit infinite).
        """
        t_d = np.asarray(t_d_nm, dtype=float)
        mu_p = self.friction_coefficient(omega_d_radps)
        angle = np.radians(np.where(t_d >= 0.0, self.ramp_angle_drive_deg,
                                    self.ramp_angle_coast_deg))
        ro, ri, z = self.plate_outer_radius_m, self.plate_inner_radius_m, self.friction_faces
        ramp = plate_ramp_locking_torque_nm(t_d, angle, self.ramp_friction,
                                            self.ramp_radius_m, mu_p, z, ro, ri)
        preload = plate_preload_locking_torque_nm(t_d, self.preload_n, mu_p, z, ro, ri,
                                                  self.housing_friction)
        return np.maximum(ramp, preload)

    def critical_torques_nm(self, omega_d_radps: float = 0.0) -> tuple[float, float]:
        """(T_dd, T_dc): drive (> 0) and coast (< 0) critical input torques at omega_d."""
        mu_p = self.friction_coefficient(omega_d_radps)
        args = (self.ramp_friction, self.ramp_radius_m, mu_p, self.preload_n,
                self.friction_faces, self.plate_outer_radius_m, self.plate_inner_radius_m,
                self.housing_friction)
        t_dd = plate_critical_torque_nm(math.radians(self.ramp_angle_drive_deg), *args)
        t_dc = plate_critical_torque_nm(math.radians(self.ramp_angle_coast_deg), *args)
        return float(t_dd), -float(t_dc)


@dataclass(frozen=True)
class PlateDifferential(Differential):
    """The plate differential: T_lock = T_p of [PAPER] Eqs. 1-3."""

    plate: PlateParams

    kind: ClassVar[str] = "plate"
    label: ClassVar[str] = (
        "plate (Salisbury): locking torque from the input torque through ramp angles and a "
        "preload (paper Eqs. 1-3)")
    colour: ClassVar[str] = "#1f77b4"  # its line in every figure
    parts: ClassVar[dict[str, type]] = {"plate": PlateParams}
