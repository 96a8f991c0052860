"""Differential models: open, locked (spool), plate/Salisbury, viscous coupling (VC) and VCP.

Each model maps the differential input torque T_d (N m; drive > 0, coast < 0) and the driven
wheel speed difference omega_d (rad/s) to a locking-torque capacity T_lock >= 0 (N m), as in
[PAPER] Eqs. 1-6. The simulation uses them as look-up tables (:class:`LockingTable`), as the
paper does ("perfect actuators", no clutch engagement dynamics).

Sources
-------
[PAPER] "The Influence of Torque and Speed Sensitive Differential Characteristics in a Front
        Wheel Drive Vehicle During On-Limit Manoeuvres", Eqs. 1-6.
[SHIG]  Uniform-pressure clutch theory: Shigley's Mechanical Engineering Design, Sec. 16-5
        (friction torque of an annular face = mu F (2/3)(Ro^3 - Ri^3)/(Ro^2 - Ri^2)).
[CROSS] M. M. Cross, "Rheology of non-Newtonian fluids: a new flow equation for pseudoplastic
        systems", J. Colloid Sci. 20 (1965) 417-437.

Lock-up (stick-slip) rule
-------------------------
The bias torque T_b = T_right - T_left flows from the faster to the slower wheel, and
|T_b| <= T_lock. The axle is in one of three modes, held constant over an integration step
(as Modelica's ``PartialFriction`` keeps its Forward/Stuck/Backward mode between events):

- ``STUCK`` (0): the wheels turn at one speed. T_b is the torque that keeps them together,
  T_hold = T_road_left - T_road_right (equal wheel inertias), and both wheels get the same
  angular acceleration, so their speeds stay equal to the last bit.
- ``LEFT_FASTER`` (+1) / ``RIGHT_FASTER`` (-1): slipping; T_b = +T_lock / -T_lock.

After each step :func:`next_lock_mode` switches modes: a stuck pair breaks free when
|T_hold| > T_lock; a slipping pair whose speed difference reaches or crosses zero sticks when
|T_hold| <= T_lock (the two speeds are set to their mean, conserving the pair's angular
momentum), or else slips the other way. A locked differential is a spool: always stuck. This is
an event rule, not a smooth tanh law, so the wheels truly lock.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from functools import lru_cache
from typing import Any, ClassVar

import numpy as np

from lsd_core.compiled import jit
from lsd_core.params import ParameterError, check_below, check_count, check_fields

RPM_PER_RADPS = 60.0 / (2.0 * math.pi)
M2PS_PER_MM2PS = 1e-6

STUCK, LEFT_FASTER, RIGHT_FASTER = 0, 1, -1
KINDS = ("open", "locked", "plate", "vc", "vcp")

# Gauss-Legendre nodes on [-1, 1] for the radial integral of the VC torque: exact for the
# Newtonian integrand r^3, and converged to < 1e-6 for the Cross fluid (tests check both).
_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(16)


# --------------------------------------------------------------------------------------------
# Equations (plain vectorised functions, SI units)
# --------------------------------------------------------------------------------------------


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


def cross_viscosity_m2ps(shear_rate_1ps, nu_zero_m2ps, critical_shear_rate_1ps, exponent):
    """Kinematic viscosity of a shear-thinning fluid, Cross model [CROSS].

    nu = nu_0 / (1 + (gamma_dot / gamma_dot_c)^m), isothermal (the paper's 25 degC).
    """
    return nu_zero_m2ps / (1.0 + (np.abs(shear_rate_1ps) / critical_shear_rate_1ps) ** exponent)


def viscous_coupling_locking_torque_nm(omega_d_radps, shear_faces, geometry_factor,
                                       density_kgpm3, viscosity_m2ps, gap_m, r_outer_m,
                                       r_inner_m):
    """VC locking torque for one viscosity, [PAPER] Eq. 4 (Newtonian fluid).

    T_vc = Z_f K_g rho pi nu |omega_d| (Ro^4 - Ri^4) / (2 s).
    """
    return (shear_faces * geometry_factor * density_kgpm3 * math.pi * viscosity_m2ps
            * np.abs(omega_d_radps) * (r_outer_m**4 - r_inner_m**4) / (2.0 * gap_m))


def shear_thinning_vc_locking_torque_nm(omega_d_radps, shear_faces, geometry_factor,
                                        density_kgpm3, nu_zero_m2ps, critical_shear_rate_1ps,
                                        exponent, gap_m, r_outer_m, r_inner_m):
    """VC locking torque with a Cross fluid: [PAPER] Eq. 4 integrated over the plate radius.

    The shear rate grows with radius, gamma_dot(r) = |omega_d| r / s, so the viscosity of
    :func:`cross_viscosity_m2ps` is taken locally: T = Z_f K_g rho int_Ri^Ro 2 pi r^2
    nu(gamma_dot(r)) gamma_dot(r) dr (Gauss-Legendre). For constant nu this is exactly Eq. 4.
    """
    w = np.abs(np.asarray(omega_d_radps, dtype=float))[..., None]
    half = 0.5 * (r_outer_m - r_inner_m)
    r = 0.5 * (r_outer_m + r_inner_m) + half * _GL_NODES
    shear_rate = w * r / gap_m
    nu = cross_viscosity_m2ps(shear_rate, nu_zero_m2ps, critical_shear_rate_1ps, exponent)
    integral = half * np.sum(_GL_WEIGHTS * 2.0 * math.pi * r**2 * nu * shear_rate, axis=-1)
    return shear_faces * geometry_factor * density_kgpm3 * integral


# --------------------------------------------------------------------------------------------
# Parameter sets (config units at the edge: degrees, rpm, mm^2/s; SI inside)
# --------------------------------------------------------------------------------------------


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
        """T_p of [PAPER] Eqs. 1-3: preload region below T_dd/T_dc, ramp region above."""
        t_d = np.asarray(t_d_nm, dtype=float)
        mu_p = self.friction_coefficient(omega_d_radps)
        angle = np.radians(np.where(t_d >= 0.0, self.ramp_angle_drive_deg,
                                    self.ramp_angle_coast_deg))
        ro, ri, z = self.plate_outer_radius_m, self.plate_inner_radius_m, self.friction_faces
        t_crit = plate_critical_torque_nm(angle, self.ramp_friction, self.ramp_radius_m, mu_p,
                                          self.preload_n, z, ro, ri, self.housing_friction)
        ramp = plate_ramp_locking_torque_nm(t_d, angle, self.ramp_friction,
                                            self.ramp_radius_m, mu_p, z, ro, ri)
        preload = plate_preload_locking_torque_nm(t_d, self.preload_n, mu_p, z, ro, ri,
                                                  self.housing_friction)
        return np.where(np.abs(t_d) < t_crit, preload, ramp)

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
class ViscousParams:
    """Viscous coupling with a shear-thinning (Cross) silicone fluid, [PAPER] Eq. 4."""

    vc_shear_faces: int
    vc_outer_radius_m: float
    vc_inner_radius_m: float
    vc_gap_m: float
    vc_geometry_factor: float
    vc_density_kgpm3: float
    vc_viscosity_zero_shear_mm2ps: float
    vc_critical_shear_rate_1ps: float
    vc_shear_thinning_exponent: float

    prefix: ClassVar[str] = "diff"

    def __post_init__(self) -> None:
        # upper bounds: the envelope of automotive viscous couplings and silicone fluids
        check_count(f"{self.prefix}.vc_shear_faces", self.vc_shear_faces, high=500)
        check_fields(self, self.prefix, {
            "vc_outer_radius_m": (0.0, 0.5, True, False, "m"),
            "vc_inner_radius_m": (0.0, 0.5, False, False, "m"),
            "vc_gap_m": (0.0, 0.01, True, False, "m"),
            "vc_geometry_factor": (0.0, 1.0, True, False, ""),
            "vc_density_kgpm3": (0.0, 5000.0, True, False, "kg/m^3"),
            "vc_viscosity_zero_shear_mm2ps": (0.0, 1e7, True, False, "mm^2/s"),
            "vc_critical_shear_rate_1ps": (0.0, 1e6, True, False, "1/s"),
            "vc_shear_thinning_exponent": (0.0, 1.0, False, False, ""),
        })
        check_below(self, self.prefix, "vc_inner_radius_m", "vc_outer_radius_m")

    def viscosity_m2ps(self, shear_rate_1ps):
        """Kinematic viscosity (m^2/s) of the fluid at a shear rate (1/s)."""
        return cross_viscosity_m2ps(shear_rate_1ps,
                                    self.vc_viscosity_zero_shear_mm2ps * M2PS_PER_MM2PS,
                                    self.vc_critical_shear_rate_1ps,
                                    self.vc_shear_thinning_exponent)

    def locking_torque_nm(self, t_d_nm, omega_d_radps):
        """T_vc of [PAPER] Eq. 4 with the shear-thinning fluid; independent of T_d."""
        torque = shear_thinning_vc_locking_torque_nm(
            omega_d_radps, self.vc_shear_faces, self.vc_geometry_factor, self.vc_density_kgpm3,
            self.vc_viscosity_zero_shear_mm2ps * M2PS_PER_MM2PS,
            self.vc_critical_shear_rate_1ps, self.vc_shear_thinning_exponent, self.vc_gap_m,
            self.vc_outer_radius_m, self.vc_inner_radius_m)
        return torque + 0.0 * np.asarray(t_d_nm, dtype=float)


# --------------------------------------------------------------------------------------------
# The differential as the vehicle sees it
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class LockingTable:
    """T_lock on a uniform (T_d, omega_d) grid, bilinear in between (the paper's look-up table).

    ``t_lock_nm[i, j]`` is at ``t_d_nm[i]``, ``omega_d_radps[j]`` (omega_d >= 0; the models are
    even in omega_d). Outside the grid the edge cells are extrapolated linearly, which is exact
    for the linear ramp region of Eq. 1. ``spool`` marks the locked differential (T_lock = inf).
    """

    t_d_nm: np.ndarray
    omega_d_radps: np.ndarray
    t_lock_nm: np.ndarray
    spool: bool = False

    def __post_init__(self) -> None:
        assert self.omega_d_radps[0] == 0.0 and self.t_lock_nm.shape == (
            self.t_d_nm.size, self.omega_d_radps.size)


    def lookup(self, t_d_nm: float, omega_d_radps: float) -> float:
        """T_lock at one point (inf for the spool), through :func:`lookup_locking_torque_nm`."""
        if self.spool:
            return math.inf
        return lookup_locking_torque_nm(self.t_d_nm[0], self.t_d_nm[1] - self.t_d_nm[0],
                                        self.omega_d_radps[1] - self.omega_d_radps[0],
                                        self.t_lock_nm, t_d_nm, omega_d_radps)


@jit
def lookup_locking_torque_nm(t_d_start_nm: float, t_d_step_nm: float, omega_d_step_radps: float,
                             t_lock_nm: np.ndarray, t_d_nm: float,
                             omega_d_radps: float) -> float:
    """Bilinear interpolation in a uniform table whose omega_d axis starts at 0 (hot loop)."""
    nt, nw = t_lock_nm.shape
    u = (t_d_nm - t_d_start_nm) / t_d_step_nm
    v = abs(omega_d_radps) / omega_d_step_radps
    i = min(max(math.floor(u), 0), nt - 2)
    j = min(max(math.floor(v), 0), nw - 2)
    fu, fv = u - i, v - j
    t = t_lock_nm
    return ((1.0 - fu) * ((1.0 - fv) * t[i, j] + fv * t[i, j + 1])
            + fu * ((1.0 - fv) * t[i + 1, j] + fv * t[i + 1, j + 1]))


@dataclass(frozen=True)
class Differential:
    """One of the five differential models with its parameters."""

    kind: str
    plate: PlateParams | None = None
    viscous: ViscousParams | None = None

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ParameterError("diff.kind", self.kind, "must be one of " + ", ".join(KINDS))
        needs_plate, needs_vc = self.kind in ("plate", "vcp"), self.kind in ("vc", "vcp")
        if needs_plate != (self.plate is not None) or needs_vc != (self.viscous is not None):
            raise ValueError(f"diff.kind={self.kind!r}: needs plate parameters: {needs_plate},"
                             f" viscous-coupling parameters: {needs_vc}")

    @classmethod
    def from_config(cls, config: dict[str, Any], prefix: str = "diff") -> Differential:
        """Build from a flat mapping such as ``conf/diff/vcp.yaml`` (``kind`` plus fields)."""
        config = dict(config)
        kind = config.pop("kind", None)
        groups = {"plate": PlateParams, "viscous": ViscousParams}
        wanted = {"plate": kind in ("plate", "vcp"), "viscous": kind in ("vc", "vcp")}
        parts: dict[str, Any] = {}
        for part, params in groups.items():
            names = {f.name for f in fields(params)}
            values = {k: config.pop(k) for k in list(config) if k in names}
            if wanted[part]:
                missing = sorted(names - set(values) - {"prefix"})
                if missing:
                    raise ParameterError(f"{prefix}.{missing[0]}", None,
                                         f"required for diff kind {kind!r}")
                parts[part] = params(**values)
            elif values:
                name = sorted(values)[0]
                raise ParameterError(f"{prefix}.{name}", values[name],
                                     f"not a parameter of diff kind {kind!r}")
        if config:
            name = sorted(config)[0]
            raise ParameterError(f"{prefix}.{name}", config[name], "unknown differential key")
        return cls(str(kind), **parts)

    def locking_torque_nm(self, t_d_nm, omega_d_radps):
        """T_lock (N m) from the equations: 0 (open), inf (locked), Eqs. 1-3, 4, 5-6."""
        shape = np.broadcast(np.asarray(t_d_nm), np.asarray(omega_d_radps)).shape
        if self.kind == "open":
            return np.zeros(shape)
        if self.kind == "locked":
            return np.full(shape, np.inf)
        total = np.zeros(shape)
        if self.plate is not None:
            total = total + self.plate.locking_torque_nm(t_d_nm, omega_d_radps)
        if self.viscous is not None:
            total = total + self.viscous.locking_torque_nm(t_d_nm, omega_d_radps)
        return total

    def table(self, t_d_max_nm: float = 5000.0, omega_d_max_radps: float = 150.0,
              n_t_d: int = 401, n_omega_d: int = 1501) -> LockingTable:
        """Tabulate :meth:`locking_torque_nm` on a uniform grid (T_d symmetric about 0).

        The default steps, 25 N m and 0.1 rad/s, keep bilinear interpolation within 0.5 % +
        0.05 N m of the equations (tests/test_differential.py), also where a thick
        shear-thinning fluid bends the VC curve at small speed differences.

        Tables are kept per parameter set (read-only arrays), so a sweep that runs the same
        differential again reuses its table.
        """
        return _tabulate(self, t_d_max_nm, omega_d_max_radps, n_t_d, n_omega_d)


@lru_cache(maxsize=16)  # 4.8 MB each
def _tabulate(diff: Differential, t_d_max_nm: float, omega_d_max_radps: float, n_t_d: int,
              n_omega_d: int) -> LockingTable:
    t_d = np.linspace(-t_d_max_nm, t_d_max_nm, n_t_d)
    omega = np.linspace(0.0, omega_d_max_radps, n_omega_d)
    if diff.kind == "locked":
        values = np.zeros((n_t_d, n_omega_d))
    else:
        values = np.ascontiguousarray(diff.locking_torque_nm(t_d[:, None], omega[None, :]))
    for array in (t_d, omega, values):
        array.setflags(write=False)
    return LockingTable(t_d, omega, values, spool=diff.kind == "locked")


# --------------------------------------------------------------------------------------------
# Axle torque split with the lock-up rule (called by the vehicle every step)
# --------------------------------------------------------------------------------------------


@jit
def differential_input_torque_nm(t_engine_nm: float, t_road_left_nm: float,
                                 t_road_right_nm: float, j_wheel_kgm2: float,
                                 j_input_kgm2: float) -> tuple[float, float]:
    """Differential input torque T_d and the mean wheel acceleration (rad/s^2).

    The case (with the engine and gearbox inertia reflected to it, J_in) turns at the mean of
    the wheel speeds; summing the two wheels' and the case's equations gives
    (J_in + 2 J_w) d(omega_mean)/dt = T_engine + T_road_left + T_road_right, and the case
    passes T_d = T_engine - J_in d(omega_mean)/dt to the gears. ``t_road_*`` are the road's
    torques on the wheels (-Fx R, less rolling resistance), ``t_engine_nm`` the engine torque
    at the case.
    """
    mean_acc = (t_engine_nm + t_road_left_nm + t_road_right_nm) / (j_input_kgm2
                                                                   + 2.0 * j_wheel_kgm2)
    return t_engine_nm - j_input_kgm2 * mean_acc, mean_acc


@jit
def bias_torque_nm(t_road_left_nm: float, t_road_right_nm: float, t_lock_nm: float,
                   mode: int) -> float:
    """Bias torque T_b = T_right - T_left for the current lock mode (see module docstring)."""
    if mode == STUCK:
        return t_road_left_nm - t_road_right_nm
    return mode * t_lock_nm


@jit
def wheel_accelerations_radps2(t_d_nm: float, mean_acc_radps2: float, t_road_left_nm: float,
                               t_road_right_nm: float, t_bias_nm: float, j_wheel_kgm2: float,
                               mode: int) -> tuple[float, float]:
    """Angular accelerations of the left and right driven wheels.

    T_left = (T_d - T_b) / 2, T_right = (T_d + T_b) / 2; J_w dw/dt = T_side + T_road_side.
    When stuck both wheels get the mean acceleration itself, so equal speeds stay equal exactly.
    """
    if mode == STUCK:
        return mean_acc_radps2, mean_acc_radps2
    return ((0.5 * (t_d_nm - t_bias_nm) + t_road_left_nm) / j_wheel_kgm2,
            (0.5 * (t_d_nm + t_bias_nm) + t_road_right_nm) / j_wheel_kgm2)


@jit
def next_lock_mode(mode: int, omega_left_radps: float, omega_right_radps: float,
                   t_road_left_nm: float, t_road_right_nm: float,
                   t_lock_nm: float) -> tuple[int, float, float]:
    """The lock mode for the next step and the (possibly merged) wheel speeds.

    Stuck pairs break free when the torque needed to hold them, |T_hold|, exceeds T_lock, towards
    the side T_hold drives; slipping pairs whose speed difference has reached or crossed zero
    stick if |T_hold| <= T_lock, their speeds set to the mean.
    """
    t_hold = t_road_left_nm - t_road_right_nm
    if mode == STUCK:
        if abs(t_hold) > t_lock_nm:
            return (LEFT_FASTER if t_hold > 0.0 else RIGHT_FASTER), omega_left_radps, \
                omega_right_radps
        return STUCK, omega_left_radps, omega_right_radps
    if mode * (omega_left_radps - omega_right_radps) > 0.0:
        return mode, omega_left_radps, omega_right_radps
    if abs(t_hold) <= t_lock_nm:
        mean = 0.5 * (omega_left_radps + omega_right_radps)
        return STUCK, mean, mean
    return (LEFT_FASTER if t_hold > 0.0 else RIGHT_FASTER), omega_left_radps, omega_right_radps
