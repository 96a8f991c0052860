"""Viscous coupling (VC) differential with a shear-thinning silicone fluid, [PAPER] Eq. 4.

[PAPER] "The Influence of Torque and Speed Sensitive Differential Characteristics in a Front
        Wheel Drive Vehicle During On-Limit Manoeuvres", Eq. 4.
[CROSS] M. M. Cross, "Rheology of non-Newtonian fluids: a new flow equation for pseudoplastic
        systems", J. Colloid Sci. 20 (1965) 417-437.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from lsd_core.differential import Differential
from lsd_core.params import check_below, check_count, check_fields
from lsd_core.units import M2PS_PER_MM2PS

# Gauss-Legendre nodes on [-1, 1] for the radial integral of the VC torque: exact for the
# Newtonian integrand r^3, and converged to < 1e-6 for the Cross fluid (tests check both).
_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(16)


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


@dataclass(frozen=True)
class ViscousDifferential(Differential):
    """The viscous-coupling differential: T_lock = T_vc of [PAPER] Eq. 4."""

    viscous: ViscousParams

    kind: ClassVar[str] = "vc"
    label: ClassVar[str] = (
        "viscous coupling: locking torque from the wheel speed difference (Eq. 4)")
    colour: ClassVar[str] = "#2ca02c"  # its line in every figure
    parts: ClassVar[dict[str, type]] = {"viscous": ViscousParams}
