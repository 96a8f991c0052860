"""Pacejka Magic Formula tyre (MF 5.2 and MF 6.1, steady state), read from TNO .tir files.

Sources
-------
- [P06] H. B. Pacejka, *Tire and Vehicle Dynamics*, 2nd ed., 2006, Sec. 4.3.2 (eqs. 4.E1-4.E78);
  the MF 5.2 / PAC2002 form of the camber terms (gamma_x,y,z = gamma * LGAX,Y,Z).
- [P12] H. B. Pacejka, *Tire and Vehicle Dynamics*, 3rd ed., 2012, Sec. 4.3.2, and Besselink,
  Schmeitz, Pacejka, "An improved Magic Formula/Swift tyre model that can handle inflation
  pressure changes", VSD 48 (2010): the MF 6.1 form (gamma* = sin(gamma), pressure terms,
  PKY4..7, PEY5, RBX3, RBY4, degressive friction scaling with A_mu = 10).

Choices where implementations differ (documented, applied to both versions):
- alpha* = tan(alpha) * sgn(Vcx)  [P06 4.E3]; kappa is used as given.
- No turn slip: all zeta factors are 1.
- Aligning moment: Mz = -t * (Fy - SVyk) + Mzr + s * Fx  [P06 4.E71], the pneumatic trail and
  residual moment carrying cos(alpha); the combined-slip equivalent slips of [P06 4.E77-78].
- Slip inputs are not clipped to the file's KPUMIN/ALPMIN ranges; Fz <= 0 (wheel off the
  ground) gives zero force and moment.

Axis system: ISO-W (TYDEX W-axis), as the .tir coefficients assume: x forward along the
wheel heading, y to the left, z up; kappa > 0 when driving; alpha > 0 when the contact patch
slides to the left, so a positive slip angle gives a negative (rightward) Fy.

The equations are scalar kernels compiled with numba (:mod:`lsd_core.compiled`), taking a
:data:`MFCoefficients` tuple of floats, so the vehicle's hot loop calls them directly;
:func:`mf_forces` and :class:`MagicFormula` apply the same kernels over numpy arrays.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np

from lsd_core.compiled import jit, jit_inline
from lsd_core.params import ParameterError, check_number

# --------------------------------------------------------------------------------------------
# Coefficients
# --------------------------------------------------------------------------------------------

def _names(text: str) -> tuple[str, ...]:
    return tuple(text.split())


#: Coefficients both versions use; a .tir file without one of them is rejected.
_COMMON_KEYS = _names(
    "FNOMIN UNLOADED_RADIUS LONGVL VXLOW "
    "PCX1 PDX1 PDX2 PDX3 PEX1 PEX2 PEX3 PEX4 PKX1 PKX2 PKX3 PHX1 PHX2 PVX1 PVX2 "
    "RBX1 RBX2 RCX1 REX1 REX2 RHX1 "
    "PCY1 PDY1 PDY2 PDY3 PEY1 PEY2 PEY3 PEY4 PKY1 PKY2 PKY3 PHY1 PHY2 PVY1 PVY2 PVY3 PVY4 "
    "RBY1 RBY2 RBY3 RCY1 REY1 REY2 RHY1 RHY2 RVY1 RVY2 RVY3 RVY4 RVY5 RVY6 "
    "QBZ1 QBZ2 QBZ3 QBZ4 QBZ5 QBZ9 QBZ10 QCZ1 QDZ1 QDZ2 QDZ3 QDZ4 QDZ6 QDZ7 QDZ8 QDZ9 "
    "QEZ1 QEZ2 QEZ3 QEZ4 QEZ5 QHZ1 QHZ2 QHZ3 QHZ4 SSZ1 SSZ2 SSZ3 SSZ4")
#: Coefficients only MF 5.2 uses.
_MF52_KEYS = _names("PHY3")
#: Coefficients only MF 6.1 uses.
_MF61_KEYS = _names(
    "NOMPRES INFLPRES PPX1 PPX2 PPX3 PPX4 PKY4 PKY5 PKY6 PKY7 PEY5 PPY1 PPY2 PPY3 PPY4 PPY5 "
    "RBX3 RBY4 QBZ6 QDZ10 QDZ11 PPZ1 PPZ2")
#: Scaling factors: 1 when a file leaves them out (the TNO default), LMUV 0.
_SCALING_KEYS = _names(
    "LFZO LCX LMUX LEX LKX LHX LVX LCY LMUY LEY LKY LHY LVY LTR LRES LXAL LYKA LVYKA LS "
    "LKYC LKZC LMUV LGAX LGAY LGAZ LSGKP")
#: Scaling factors that may be 0: it switches their term off.
_MAY_BE_ZERO = ("LMUV", "LHX", "LHY", "LVX", "LVY")
#: The transient coefficients a configuration may give a file without them (MF 5.2 [P06]).
TRANSIENT_KEYS = ("PTX1", "PTX2", "PTX3")
#: Coefficients 0 when absent: QBZ6 (MF 6.1 added it; older writers omit it) and the MF 5.2
#: longitudinal relaxation length PTX1-3 (MF 6.1 files may leave it to the carcass stiffness).
_OPTIONAL_ZERO_KEYS = _names("QBZ6 PTX1 PTX2 PTX3")

_MZ_KEYS = tuple(k for k in _COMMON_KEYS + _MF61_KEYS if k.startswith(("QBZ", "QCZ", "QDZ", "QEZ",
                                                                      "QHZ", "SSZ")))
_FIELDS = ("MF61", "HAS_MZ", *dict.fromkeys(_COMMON_KEYS + _MF52_KEYS + _MF61_KEYS + _SCALING_KEYS
                                           + _OPTIONAL_ZERO_KEYS))

#: Named tuple of floats holding every coefficient the formulas use (field ``MF61`` is 1.0 for
#: MF 6.1 and 0.0 for MF 5.2; ``HAS_MZ`` is 0.0 when every aligning-moment coefficient is 0,
#: so Mz is identically zero and is not evaluated). Attribute names are the .tir key names.
MFCoefficients = NamedTuple("MFCoefficients", [(name, float) for name in _FIELDS])

_FITTYP_VERSIONS = {6: 0.0, 21: 0.0, 61: 1.0}
_SI_UNITS = {"LENGTH": "meter", "FORCE": "newton", "ANGLE": "radians", "MASS": "kg",
             "TIME": "second"}
_EPS = 1e-9  # [P12] epsilon guarding divisions by stiffness-like quantities
#: Floor of the longitudinal relaxation length (m): the formula vanishes with the load, so an
#: unloading wheel's lag rate |V| / sigma would grow without bound. The lag is integrated
#: exactly in its linear part (the integrating factor of lsd_core.simulate), so the floor
#: does not bound the step; it keeps the lag's forcing (omega R - Vcx) / sigma finite. The
#: DevBot slick's length is 0.23 m at 3 kN, so only a wheel below about 0.7 kN meets it.
MIN_RELAXATION_LENGTH_M = 0.05


class TirFileError(ValueError):
    """A .tir file that cannot be used; the message names the file, line and key."""


class TyreForces(NamedTuple):
    """Tyre forces and aligning moment in the ISO-W axis system."""

    fx: np.ndarray  #: longitudinal force, N
    fy: np.ndarray  #: lateral force, N
    mz: np.ndarray  #: aligning moment, N m


# --------------------------------------------------------------------------------------------
# .tir reader
# --------------------------------------------------------------------------------------------

_SECTION = re.compile(r"^\[([A-Za-z0-9_]+)\]$")
_ASSIGN = re.compile(r"^([A-Za-z][A-Za-z0-9_]*)\s*=\s*(.*)$")


def read_tir(path: str | Path) -> tuple[dict[str, float | str], dict[str, int]]:
    """Read a TNO .tir property file into ``{KEY: value}`` and ``{KEY: line number}``.

    Handles ``[SECTION]`` headers, ``$`` comments (whole-line and trailing), ``!`` comment
    lines, single-quoted strings and CRLF line ends. Tabular sections (e.g. ``[SHAPE]`` rows in
    braces) are skipped. A key repeated with a different value outside ``[UNITS]`` is an error
    (``MASS`` appears in both ``[UNITS]`` and ``[INERTIA]``; units are kept apart).
    """
    path = Path(path)
    values: dict[str, float | str] = {}
    lines: dict[str, int] = {}
    section = ""
    with path.open("r", encoding="latin-1", newline=None) as handle:
        for number, raw in enumerate(handle, start=1):
            text = raw.strip()
            if not text or text[0] in "$!":
                continue
            match = _SECTION.match(text)
            if match:
                section = match.group(1).upper()
                continue
            match = _ASSIGN.match(text)
            if match is None:
                if text[0] == "{" or section == "SHAPE" or _is_number_row(text):
                    continue
                raise TirFileError(f"{path}:{number}: cannot parse line {text!r}")
            key, value = match.group(1).upper(), _strip_value(match.group(2))
            if section == "UNITS":
                key = f"UNITS.{key}"
            parsed: float | str
            if value.startswith("'"):
                parsed = value.strip("'")
            else:
                try:
                    parsed = float(value)
                except ValueError:
                    raise TirFileError(
                        f"{path}:{number}: {key}: non-numeric value {value!r}") from None
            if key in values and values[key] != parsed:
                raise TirFileError(
                    f"{path}:{number}: {key}: {parsed!r} contradicts {values[key]!r} "
                    f"on line {lines[key]}")
            values.setdefault(key, parsed)
            lines.setdefault(key, number)
    return values, lines


def _strip_value(text: str) -> str:
    """Value part of ``KEY = value  $ comment``, quotes kept for strings."""
    text = text.strip()
    if text.startswith("'"):
        end = text.find("'", 1)
        return text[: end + 1] if end > 0 else text
    for mark in "$!":
        text = text.split(mark, 1)[0]
    return text.strip()


def _is_number_row(text: str) -> bool:
    try:
        [float(item) for item in text.split()]
    except ValueError:
        return False
    return True


def coefficients_from_tir(path: str | Path) -> MFCoefficients:
    """Build :data:`MFCoefficients` from a .tir file, checking FITTYP, units and every key."""
    values, lines = read_tir(path)
    fittyp = values.get("FITTYP")
    if fittyp is None:
        raise TirFileError(f"{path}: missing key FITTYP in [MODEL]")
    if fittyp not in _FITTYP_VERSIONS:
        raise TirFileError(
            f"{path}:{lines['FITTYP']}: FITTYP={fittyp:g}: unsupported; supported are "
            "6 and 21 (MF 5.2) and 61 (MF 6.1)")
    for name, unit in _SI_UNITS.items():
        given = values.get(f"UNITS.{name}", unit)
        if str(given).lower() != unit:
            raise TirFileError(
                f"{path}:{lines[f'UNITS.{name}']}: {name}={given!r}: only SI units "
                f"({unit!r}) are supported")
    mf61 = _FITTYP_VERSIONS[int(fittyp)]
    required = _COMMON_KEYS + (_MF61_KEYS if mf61 else _MF52_KEYS)
    coeffs: dict[str, float] = {name: 0.0 for name in _FIELDS}
    coeffs.update({name: 1.0 for name in _SCALING_KEYS})
    coeffs["LMUV"] = 0.0
    coeffs["MF61"] = mf61
    for name in required + _SCALING_KEYS + _OPTIONAL_ZERO_KEYS:
        if name not in values:
            if name in required and name not in _OPTIONAL_ZERO_KEYS:
                raise TirFileError(f"{path}: missing key {name}")
            continue
        value = values[name]
        if not isinstance(value, float):
            raise TirFileError(f"{path}:{lines[name]}: {name}: non-numeric value {value!r}")
        coeffs[name] = value
    for name in ("FNOMIN", "UNLOADED_RADIUS", "LONGVL", "VXLOW", "PCX1", "PCY1", "QCZ1",
                 "LFZO"):
        if not coeffs[name] > 0.0 and not (name == "QCZ1" and coeffs["QBZ1"] == 0.0):
            raise TirFileError(f"{path}:{lines.get(name, '?')}: {name}={coeffs[name]:g}: "
                               "must be > 0")
    coeffs["HAS_MZ"] = 1.0 if any(coeffs[k] != 0.0 for k in _MZ_KEYS) else 0.0
    if mf61 and not coeffs["NOMPRES"] > 0.0:
        raise TirFileError(f"{path}: NOMPRES={coeffs['NOMPRES']:g}: must be > 0")
    return MFCoefficients(**coeffs)


# --------------------------------------------------------------------------------------------
# Magic Formula equations (scalar kernels, compiled; vectorised wrappers further below)
# --------------------------------------------------------------------------------------------


@jit
def _sgn(x: float) -> float:
    """Sign with sgn(0) = +1, as the MF's sgn() terms need a definite value at zero slip."""
    return 1.0 if x >= 0.0 else -1.0


@jit
def _sdiv(num: float, den: float) -> float:
    """num / (den + eps * sgn(den)), the [P12] guard against a zero denominator."""
    return num / (den + _EPS * _sgn(den))


@jit
def _cos_atan(x: float) -> float:
    """cos(atan(x)) = 1 / sqrt(1 + x^2), without the two transcendental calls."""
    return 1.0 / math.sqrt(1.0 + x * x)


@jit
def _sin_2atan(u: float) -> float:
    """sin(2 atan(u)) = 2 u / (1 + u^2) (the MF 5.2 cornering-stiffness shape)."""
    return 2.0 * u / (1.0 + u * u)


@jit
def magic_formula(x: float, b: float, c: float, d: float, e: float) -> float:
    """The Magic Formula y = D sin(C atan(B x - E (B x - atan(B x)))) [P06 eq. 4.49]."""
    bx = b * x
    return d * math.sin(c * math.atan(bx - e * (bx - math.atan(bx))))


@jit
def _weighting(x: float, shift: float, b: float, c: float, e: float) -> float:
    """Combined-slip weighting G = cos(C atan(B xs - E(B xs - atan(B xs)))) / G0 [P06 4.E52].

    xs = x + shift; G0 is the same expression at x = 0, so G(0) = 1.
    """
    bs = b * (x + shift)
    b0 = b * shift
    return (math.cos(c * math.atan(bs - e * (bs - math.atan(bs))))
            / math.cos(c * math.atan(b0 - e * (b0 - math.atan(b0)))))


@jit_inline
def _camber(p, gamma: float) -> tuple[float, float, float]:
    """Camber as each formula group uses it: (gamma_x, gamma_y, gamma_z).

    MF 6.1: gamma_x = gamma and gamma_y = gamma_z = sin(gamma) [P12]; MF 5.2:
    gamma_{x,y,z} = gamma * LGA{X,Y,Z} [P06, PAC2002].
    """
    if p.MF61:
        gs = math.sin(gamma)
        return gamma, gs, gs
    return gamma * p.LGAX, gamma * p.LGAY, gamma * p.LGAZ


@jit_inline
def _friction_scaling(p, slip_speed_mps: float) -> tuple[float, float, float, float]:
    """(LMUX*, LMUY*, LMUX', LMUY'): speed-dependent and degressive friction scaling.

    MF 6.1 [P12 4.E7-4.E8]: lambda* = lambda / (1 + LMUV Vs / V0), lambda' = A lambda* /
    (1 + (A - 1) lambda*) with A = 10. MF 5.2 [PAC2002]: lambda* = lambda' = lambda.
    """
    if not p.MF61:
        return p.LMUX, p.LMUY, p.LMUX, p.LMUY
    speed_factor = 1.0 + p.LMUV * slip_speed_mps / p.LONGVL
    lmux = p.LMUX / speed_factor
    lmuy = p.LMUY / speed_factor
    a_mu = 10.0
    return (lmux, lmuy, a_mu * lmux / (1.0 + (a_mu - 1.0) * lmux),
            a_mu * lmuy / (1.0 + (a_mu - 1.0) * lmuy))


@jit_inline
def _pressure(p) -> float:
    """Normalised inflation pressure change dpi = (p - p0) / p0 (MF 6.1; 0 for MF 5.2)."""
    return (p.INFLPRES - p.NOMPRES) / p.NOMPRES if p.MF61 else 0.0


@jit_inline
def _longitudinal_pure(p, fz, dfz, dpi, kappa, gamma_x, lmux_s, lmux_p):
    """Pure-slip Fx0 and its parts [P06 4.E9-4.E18, P12 4.E9-4.E18].

    Returns (fx0, bx, cx, dx, shx, kx).
    """
    shx = (p.PHX1 + p.PHX2 * dfz) * p.LHX
    svx = fz * (p.PVX1 + p.PVX2 * dfz) * p.LVX * lmux_p
    kappa_x = kappa + shx
    cx = p.PCX1 * p.LCX
    mux = ((p.PDX1 + p.PDX2 * dfz) * (1.0 + p.PPX3 * dpi + p.PPX4 * dpi**2)
           * (1.0 - p.PDX3 * gamma_x**2) * lmux_s)
    dx = mux * fz
    ex = min((p.PEX1 + p.PEX2 * dfz + p.PEX3 * dfz**2) * (1.0 - p.PEX4 * _sgn(kappa_x))
             * p.LEX, 1.0)
    kx = (fz * (p.PKX1 + p.PKX2 * dfz) * math.exp(p.PKX3 * dfz)
          * (1.0 + p.PPX1 * dpi + p.PPX2 * dpi**2) * p.LKX)
    bx = _sdiv(kx, cx * dx)
    return magic_formula(kappa_x, bx, cx, dx, ex) + svx, bx, cx, dx, shx, kx


@jit_inline
def _lateral_curvature(p, dfz, gamma_y, sgn_alpha_y):
    """Ey on the side ``sgn_alpha_y`` of the curve, at most 1 [P06 4.E24; P12 4.E24 with PEY5]."""
    camber_e = 1.0 + p.PEY5 * gamma_y**2 if p.MF61 else 1.0
    return min((p.PEY1 + p.PEY2 * dfz) * (camber_e - (p.PEY3 + p.PEY4 * gamma_y) * sgn_alpha_y)
               * p.LEY, 1.0)


@jit_inline
def _lateral_pure(p, fz, dfz, dpi, alpha_s, gamma_y, lmuy_s, lmuy_p):
    """Pure-slip Fy0 and its parts [P06 4.E19-4.E30 (MF 5.2), P12 4.E19-4.E30 (MF 6.1)].

    Returns (fy0, by, cy, dy, muy, shy, svy, ky).
    """
    fz0 = p.FNOMIN * p.LFZO
    cy = p.PCY1 * p.LCY
    muy = ((p.PDY1 + p.PDY2 * dfz) * (1.0 + p.PPY3 * dpi + p.PPY4 * dpi**2)
           * (1.0 - p.PDY3 * gamma_y**2) * lmuy_s)
    dy = muy * fz
    if p.MF61:
        ky = (p.PKY1 * fz0 * (1.0 + p.PPY1 * dpi) * (1.0 - p.PKY3 * abs(gamma_y))
              * math.sin(p.PKY4 * math.atan(
                  (fz / fz0) / ((p.PKY2 + p.PKY5 * gamma_y**2) * (1.0 + p.PPY2 * dpi))))
              * p.LKY)
        svy_g = fz * (p.PVY3 + p.PVY4 * dfz) * gamma_y * p.LKYC * lmuy_p
        svy = fz * (p.PVY1 + p.PVY2 * dfz) * p.LVY * lmuy_p + svy_g
        ky_g0 = fz * (p.PKY6 + p.PKY7 * dfz) * (1.0 + p.PPY5 * dpi) * p.LKYC
        shy = (p.PHY1 + p.PHY2 * dfz) * p.LHY + _sdiv(ky_g0 * gamma_y - svy_g, ky)
    else:
        ky = (p.PKY1 * fz0 * _sin_2atan(fz / (p.PKY2 * fz0))
              * (1.0 - p.PKY3 * abs(gamma_y)) * p.LKY)
        svy = fz * (p.PVY1 + p.PVY2 * dfz + (p.PVY3 + p.PVY4 * dfz) * gamma_y) * p.LVY * lmuy_p
        shy = (p.PHY1 + p.PHY2 * dfz) * p.LHY + p.PHY3 * gamma_y
    alpha_y = alpha_s + shy
    ey = _lateral_curvature(p, dfz, gamma_y, _sgn(alpha_y))
    by = _sdiv(ky, cy * dy)
    return magic_formula(alpha_y, by, cy, dy, ey) + svy, by, cy, dy, muy, shy, svy, ky


class AligningInputs(NamedTuple):
    """What the aligning moment takes from the force calculation at one operating point."""

    fz: float
    dfz: float  # normalised load change
    dpi: float  # normalised pressure change
    alpha: float  # slip angle, rad
    alpha_s: float  # alpha* = tan(alpha) sgn(Vcx)
    kappa: float
    gamma_z: float
    fx: float  # combined-slip forces: Fx, Fy' = Fy - SVyk, Fy
    fy_prime: float
    fy: float
    by: float  # pure-slip lateral coefficients
    cy: float
    shy: float
    svy: float
    ky: float
    kx: float  # longitudinal slip stiffness
    lmuy_s: float
    sgn_vx: float


@jit_inline
def _aligning_moment(p, q: AligningInputs):
    """Combined-slip aligning moment Mz = -t Fy' + Mzr + s Fx [P06 4.E31-4.E49, 4.E71-4.E78].

    MF 6.1 camber terms (QBZ6, QDZ10, QDZ11, pressure PPZ1/PPZ2) follow [P12].
    """
    (fz, dfz, dpi, alpha, alpha_s, kappa, gamma_z, fx, fy_prime, fy, by, cy, shy, svy, ky, kx,
     lmuy_s, sgn_vx) = q
    r0 = p.UNLOADED_RADIUS
    fz0 = p.FNOMIN * p.LFZO
    cos_a = math.cos(alpha)
    alpha_t = alpha_s + p.QHZ1 + p.QHZ2 * dfz + (p.QHZ3 + p.QHZ4 * dfz) * gamma_z
    ky_safe = ky + _EPS * _sgn(ky)
    alpha_r = alpha_s + shy + svy / ky_safe
    if p.MF61:
        camber_b = 1.0 + p.QBZ5 * abs(gamma_z) + p.QBZ6 * gamma_z**2
        camber_d = 1.0 + p.QDZ3 * abs(gamma_z) + p.QDZ4 * gamma_z**2
        camber_r = ((p.QDZ8 + p.QDZ9 * dfz) * (1.0 + p.PPZ2 * dpi)
                    + (p.QDZ10 + p.QDZ11 * dfz) * abs(gamma_z)) * gamma_z
    else:
        camber_b = 1.0 + p.QBZ4 * gamma_z + p.QBZ5 * abs(gamma_z)
        camber_d = 1.0 + p.QDZ3 * gamma_z + p.QDZ4 * gamma_z**2
        camber_r = (p.QDZ8 + p.QDZ9 * dfz) * gamma_z
    bt = (p.QBZ1 + p.QBZ2 * dfz + p.QBZ3 * dfz**2) * camber_b * p.LKY / lmuy_s
    ct = p.QCZ1
    dt = (fz * (r0 / fz0) * (p.QDZ1 + p.QDZ2 * dfz) * (1.0 - p.PPZ1 * dpi) * p.LTR * sgn_vx
          * camber_d)
    et = min((p.QEZ1 + p.QEZ2 * dfz + p.QEZ3 * dfz**2)
             * (1.0 + (p.QEZ4 + p.QEZ5 * gamma_z) * (2.0 / math.pi)
                * math.atan(bt * ct * alpha_t)), 1.0)
    br = p.QBZ9 * p.LKY / lmuy_s + p.QBZ10 * by * cy
    dr = fz * r0 * ((p.QDZ6 + p.QDZ7 * dfz) * p.LRES + camber_r * p.LKZC) * lmuy_s * sgn_vx
    ratio = (kx / ky_safe) ** 2 * kappa**2
    alpha_t_eq = math.sqrt(alpha_t**2 + ratio) * _sgn(alpha_t)
    alpha_r_eq = math.sqrt(alpha_r**2 + ratio) * _sgn(alpha_r)
    bta = bt * alpha_t_eq
    t = dt * math.cos(ct * math.atan(bta - et * (bta - math.atan(bta)))) * cos_a
    mzr = dr * _cos_atan(br * alpha_r_eq) * cos_a
    s = r0 * (p.SSZ1 + p.SSZ2 * (fy / fz0) + (p.SSZ3 + p.SSZ4 * dfz) * gamma_z) * p.LS
    return -t * fy_prime + mzr + s * fx


@jit_inline
def mf_forces_scalar(p, fz_n: float, kappa: float, alpha_rad: float, gamma_rad: float,
                     vx_mps: float) -> tuple[float, float, float]:
    """Steady-state combined-slip (Fx, Fy, Mz) of the Magic Formula at one point, ISO-W axes.

    Pure slip [P06 4.E9-4.E30]; combined slip by the weighting functions Gxa, Gyk and the
    kappa-induced side force SVyk [P06 4.E50-4.E67, with the MF 6.1 RBX3 and RBY4 terms of
    P12]; aligning moment [P06 4.E31-4.E49, 4.E71-4.E78]. ``vx_mps`` sets sgn(Vcx) and the
    slip speed of the LMUV term. Fz <= 0 (wheel off the ground) gives zero.
    """
    if not fz_n > 0.0:
        return 0.0, 0.0, 0.0
    fz0 = p.FNOMIN * p.LFZO
    dfz = (fz_n - fz0) / fz0
    dpi = _pressure(p)
    gamma_x, gamma_y, gamma_z = _camber(p, gamma_rad)
    tan_alpha = math.tan(alpha_rad)
    sgn_vx = _sgn(vx_mps)
    alpha_s = tan_alpha * sgn_vx
    slip_speed = abs(vx_mps) * math.sqrt(kappa**2 + tan_alpha**2)
    lmux_s, lmuy_s, lmux_p, lmuy_p = _friction_scaling(p, slip_speed)
    fx0, _, _, _, _, kx = _longitudinal_pure(p, fz_n, dfz, dpi, kappa, gamma_x, lmux_s, lmux_p)
    fy0, by, cy, _, muy, shy, svy, ky = _lateral_pure(p, fz_n, dfz, dpi, alpha_s, gamma_y,
                                                      lmuy_s, lmuy_p)
    # combined slip [P06 4.E50-4.E67]
    bxa = (p.RBX1 + p.RBX3 * gamma_y**2) * _cos_atan(p.RBX2 * kappa) * p.LXAL
    fx = _weighting(alpha_s, p.RHX1, bxa, p.RCX1, min(p.REX1 + p.REX2 * dfz, 1.0)) * fx0
    byk = ((p.RBY1 + p.RBY4 * gamma_y**2) * _cos_atan(p.RBY2 * (alpha_s - p.RBY3))
           * p.LYKA)
    gyk = _weighting(kappa, p.RHY1 + p.RHY2 * dfz, byk, p.RCY1,
                     min(p.REY1 + p.REY2 * dfz, 1.0))
    dvyk = (muy * fz_n * (p.RVY1 + p.RVY2 * dfz + p.RVY3 * gamma_y)
            * _cos_atan(p.RVY4 * alpha_s))
    svyk = dvyk * math.sin(p.RVY5 * math.atan(p.RVY6 * kappa)) * p.LVYKA
    fy = gyk * fy0 + svyk
    if not p.HAS_MZ:
        return fx, fy, 0.0
    mz = _aligning_moment(p, AligningInputs(fz_n, dfz, dpi, alpha_rad, alpha_s, kappa, gamma_z,
                                            fx, fy - svyk, fy, by, cy, shy, svy, ky, kx,
                                            lmuy_s, sgn_vx))
    return fx, fy, mz


class SideForceCurve(NamedTuple):
    """A tyre's pure-slip side force at one load and zero camber as a function of t = tan(alpha)
    [P06 4.E19-4.E30]: Fy0 = D sin(C atan(B x - E (B x - atan(B x)))) + SVy, x = t + SHy, with
    E ``e_positive`` for x >= 0 and ``e_negative`` below (PEY3)."""

    b: float
    c: float
    d_n: float
    e_positive: float
    e_negative: float
    shift: float  # SHy
    offset_n: float  # SVy


@jit
def side_force_curve(p, fz_n: float) -> SideForceCurve:
    """The :class:`SideForceCurve` of the tyre at ``fz_n``, its friction scaling at zero slip
    speed: on it Fy0 is the Fy of :func:`mf_forces_scalar` at zero longitudinal slip and camber
    moving forward (exactly, where the friction does not fall with slip speed: MF 5.2, or
    LMUV = 0). Fz <= 0 (wheel off the ground): a curve of zero force."""
    if not fz_n > 0.0:
        return SideForceCurve(0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    fz0 = p.FNOMIN * p.LFZO
    dfz = (fz_n - fz0) / fz0
    _, lmuy_s, _, lmuy_p = _friction_scaling(p, 0.0)
    _, by, cy, dy, _, shy, svy, _ = _lateral_pure(p, fz_n, dfz, _pressure(p), 0.0, 0.0, lmuy_s,
                                                  lmuy_p)
    return SideForceCurve(by, cy, dy, _lateral_curvature(p, dfz, 0.0, 1.0),
                          _lateral_curvature(p, dfz, 0.0, -1.0), shy, svy)


@jit
def side_force_on_curve_n(curve: SideForceCurve, tan_alpha: float) -> tuple[float, float]:
    """Fy0 (N, ISO-W) on ``curve`` at tan(alpha) = ``tan_alpha`` and its slope dFy0 / dtan(alpha)
    (N): dFy0/dx = D C cos(C atan(phi)) B (1 - E + E / (1 + (B x)^2)) / (1 + phi^2), the Magic
    Formula's derivative [P06 4.49]."""
    x = tan_alpha + curve.shift
    e = curve.e_positive if x >= 0.0 else curve.e_negative
    bx = curve.b * x
    phi = bx - e * (bx - math.atan(bx))
    angle = curve.c * math.atan(phi)
    slope = (curve.d_n * curve.c * math.cos(angle) * curve.b * (1.0 - e + e / (1.0 + bx * bx))
             / (1.0 + phi * phi))
    return curve.d_n * math.sin(angle) + curve.offset_n, slope


@jit
def side_force_peak_tan(curve: SideForceCurve, side: float) -> float:
    """tan(alpha) at the peak of ``curve``'s side force on the side ``side`` (+1 or -1) of its
    argument x (:func:`_peak_argument` with that side's E); C <= 1 has no peak: tan(pi / 2)."""
    if not curve.c > 1.0:
        return side * math.tan(0.5 * math.pi)
    e = curve.e_positive if side > 0.0 else curve.e_negative
    return side * _peak_argument(curve.c, e) / abs(curve.b) - curve.shift


@jit_inline
def mounted_tyre_forces(p, fz_n: float, kappa: float, alpha_rad: float, gamma_rad: float,
                        vx_mps: float, mirrored: bool) -> tuple[float, float, float]:
    """:func:`mf_forces_scalar` for a tyre mounted on either side of the car.

    A .tir file describes the tyre on its TYRESIDE; on the other side the tyre is its mirror
    image: Fy(alpha, gamma) = -Fy_file(-alpha, -gamma), Mz likewise, Fx unchanged (the usual
    practice of MF tools), so fitted offsets (conicity, ply steer) mirror too and a car with
    the same file on both sides is symmetric.
    """
    if mirrored:
        fx, fy, mz = mf_forces_scalar(p, fz_n, kappa, -alpha_rad, -gamma_rad, vx_mps)
        return fx, -fy, -mz
    return mf_forces_scalar(p, fz_n, kappa, alpha_rad, gamma_rad, vx_mps)


@jit_inline
def road_tyre_forces(p, friction_scale: float, fz_n: float, kappa: float, alpha_rad: float,
                     gamma_rad: float, vx_mps: float,
                     mirrored: bool) -> tuple[float, float, float]:
    """:func:`mounted_tyre_forces` on a road of ``friction_scale`` times the file's friction.

    The similarity method (Pacejka, *Tyre and Vehicle Dynamics*, 3rd ed., 2012, Ch. 4): on a
    surface of friction ratio m = mu / mu_0 the characteristic keeps its slip stiffnesses and
    scales its peak, F(kappa, alpha) = m F_0(kappa / m, atan(tan(alpha) / m)) (Mz likewise), so
    the peak moves to m times the slip. m = 1 is the file's road, to the bit.
    """
    if friction_scale == 1.0:
        return mounted_tyre_forces(p, fz_n, kappa, alpha_rad, gamma_rad, vx_mps, mirrored)
    fx, fy, mz = mounted_tyre_forces(p, fz_n, kappa / friction_scale,
                                     math.atan(math.tan(alpha_rad) / friction_scale),
                                     gamma_rad, vx_mps, mirrored)
    return friction_scale * fx, friction_scale * fy, friction_scale * mz


@jit
def _peak_argument(c: float, e: float) -> float:
    """x where the Magic Formula peaks: C atan(phi) = pi/2, i.e. phi = tan(pi / (2 C))
    [P06 4.49], with phi(x) = (1 - E) x + E atan(x), solved by Newton's method (monotonic for
    E < 1: from x = phi it converges to round-off within 8 iterations; it stops when a step
    is below 1e-12 (1 + |x|), after 30 at most). Needs C > 1 (a peak exists)."""
    target = math.tan(math.pi / (2.0 * c))
    x = target
    for _ in range(30):
        step = ((1.0 - e) * x + e * math.atan(x) - target) / (1.0 - e + e / (1.0 + x * x))
        x -= step
        if abs(step) <= 1e-12 * (1.0 + abs(x)):
            break
    return x


@jit
def peak_slip_ratio_scalar(p, fz_n: float) -> float:
    """Slip ratio of the pure-slip Fx0 peak in drive (kappa > 0), zero camber
    (:func:`_peak_argument`; Cx > 1 is checked when the tyre is built)."""
    fz0 = p.FNOMIN * p.LFZO
    dfz = (fz_n - fz0) / fz0
    lmux_s, _, lmux_p, _ = _friction_scaling(p, 0.0)
    _, bx, cx, _, shx, _ = _longitudinal_pure(p, fz_n, dfz, _pressure(p), 1.0, 0.0, lmux_s,
                                              lmux_p)
    ex = min((p.PEX1 + p.PEX2 * dfz + p.PEX3 * dfz**2) * (1.0 - p.PEX4) * p.LEX, 1.0)
    return _peak_argument(cx, ex) / bx - shx


@jit
def peak_slip_angle_scalar(p, fz_n: float) -> float:
    """Slip angle (rad, > 0) of the pure-slip Fy0 peak for alpha > 0, zero camber, as
    tan(alpha) (:func:`side_force_peak_tan` on the positive side; the mirrored side differs by
    PEY3 only). Cy <= 1 has no peak: then pi / 2."""
    curve = side_force_curve(p, fz_n)
    if not curve.c > 1.0:
        return 0.5 * math.pi
    return side_force_peak_tan(curve, 1.0)


@jit
def peak_friction_scalar(p, fz_n: float) -> tuple[float, float]:
    """Pure-slip peak friction coefficients (mu_x, mu_y) = (Dx / Fz, |Dy| / Fz), zero camber."""
    fz0 = p.FNOMIN * p.LFZO
    dfz = (fz_n - fz0) / fz0
    dpi = _pressure(p)
    lmux_s, lmuy_s, lmux_p, lmuy_p = _friction_scaling(p, 0.0)
    dx = _longitudinal_pure(p, fz_n, dfz, dpi, 0.0, 0.0, lmux_s, lmux_p)[3]
    dy = _lateral_pure(p, fz_n, dfz, dpi, 0.0, 0.0, lmuy_s, lmuy_p)[3]
    return dx / fz_n, abs(dy) / fz_n


@jit
def longitudinal_relaxation_length_m(p, fz_n: float) -> float:
    """Longitudinal relaxation length sigma_kappa (m) of the MF 5.2 transient model at load fz.

    sigma_kappa = Fz (PTX1 + PTX2 dfz) exp(-PTX3 dfz) (R0 / Fz0') LSGKP (MF-Tyre 5.2 / PAC2002,
    as in the MSC Adams/Tire PAC2002 documentation), the length of the first-order slip model
    of :func:`relaxed_slip_rate`. The formula vanishes with the load; the length is floored
    at :data:`MIN_RELAXATION_LENGTH_M` so an unloading wheel's slip stays integrable.
    """
    fz0 = p.FNOMIN * p.LFZO
    dfz = (fz_n - fz0) / fz0
    return max(fz_n * (p.PTX1 + p.PTX2 * dfz) * math.exp(-p.PTX3 * dfz)
               * p.UNLOADED_RADIUS / fz0 * p.LSGKP, MIN_RELAXATION_LENGTH_M)


@jit
def slip_lag_rate_per_s(vcx_mps: float, vx_low_mps: float, sigma_m: float) -> float:
    """The lagging slip's decay rate |Vcx| / sigma (1/s) in :func:`relaxed_slip_rate`, |Vcx|
    floored at vx_low as in :func:`slip_quantities`: the inverse of the lag's time constant."""
    return max(abs(vcx_mps), vx_low_mps) / sigma_m


@jit
def relaxed_slip_rate(vcx_mps: float, omega_radps: float, radius_m: float, vx_low_mps: float,
                      kappa: float, sigma_m: float) -> float:
    """d(kappa')/dt of the lagging longitudinal slip (1/s): sigma dkappa'/dt + |Vcx| kappa' =
    omega R - Vcx, the relaxation-length model (Bernard and Clover, "Tire modeling for low-speed
    and high-speed calculations", SAE 950311, 1995; Pacejka, *Tire and Vehicle Dynamics*, the
    single-point transient model), |Vcx| floored at vx_low as in :func:`slip_quantities`, so its
    steady state is that kinematic slip ratio.

    The lag (time constant sigma / |Vcx|, the inverse of :func:`slip_lag_rate_per_s`) is the
    tyre's carcass compliance. Without it the spin mode of a wheel on its tyre, time constant
    J |Vcx| / (C_kappa R^2), is about 1 ms at 7 m/s: stiffer than a 2.5 ms step can follow,
    and RK4 then settles on false equilibria.
    """
    return ((omega_radps * radius_m - vcx_mps) / sigma_m
            - slip_lag_rate_per_s(vcx_mps, vx_low_mps, sigma_m) * kappa)


@jit
def friction_power_w(fx_n: float, fy_n: float, vsx_mps: float, vsy_mps: float) -> float:
    """Friction power of a tyre's contact (W): |Fx Vsx| + |Fy Vsy|, each force times the slip
    velocity along it (ISO-W, [P06 Sec. 2.2]: Vsx = Vcx - omega R, Vsy = Vcy). Its integral
    over a run, the frictional work, is the tyre-wear proxy: the wear of a slipping tyre is
    proportional to the frictional energy it dissipates (Schallamach and Turner, "The wear of
    slipping wheels", Wear 3, 1960). Zero for a free-rolling tyre (no slip velocity); a locked
    wheel sliding at V with Fx = mu Fz dissipates mu Fz V."""
    return abs(fx_n * vsx_mps) + abs(fy_n * vsy_mps)


@jit
def slip_quantities(vcx_mps: float, vcy_mps: float, omega_radps: float, radius_m: float,
                    vx_low_mps: float) -> tuple[float, float]:
    """Longitudinal slip ratio and slip angle (rad) of a wheel from its centre velocity.

    ISO-W [P06 Sec. 2.2]: kappa = (omega R - Vcx) / |Vcx|, tan(alpha) = Vcy / |Vcx|, with |Vcx|
    replaced by max(|Vcx|, vx_low) so both stay finite at and near standstill (the .tir file's
    VXLOW). Below vx_low the slip is a regularised value, not a physical one.
    """
    vx_abs = max(abs(vcx_mps), vx_low_mps)
    return (omega_radps * radius_m - vcx_mps) / vx_abs, math.atan(vcy_mps / vx_abs)


@jit
def _forces_flat(p, fz, kappa, alpha, gamma, vx, fx, fy, mz):
    for i in range(fz.size):
        fx[i], fy[i], mz[i] = mf_forces_scalar(p, fz[i], kappa[i], alpha[i], gamma[i], vx[i])


@jit
def _peaks_flat(p, fz, kappa_peak, mu_x, mu_y):
    for i in range(fz.size):
        kappa_peak[i] = peak_slip_ratio_scalar(p, fz[i])
        mu_x[i], mu_y[i] = peak_friction_scalar(p, fz[i])


def mf_forces(p: MFCoefficients, fz_n, kappa, alpha_rad, gamma_rad=0.0,
              vx_mps=None) -> TyreForces:
    """:func:`mf_forces_scalar` over broadcast numpy arrays; ``vx_mps`` defaults to LONGVL."""
    vx = p.LONGVL if vx_mps is None else vx_mps
    arrays = np.broadcast_arrays(*(np.asarray(a, dtype=float)
                                   for a in (fz_n, kappa, alpha_rad, gamma_rad, vx)))
    flat = [np.ascontiguousarray(a).ravel() for a in arrays]
    out = [np.empty(flat[0].size) for _ in range(3)]
    _forces_flat(p, *flat, *out)
    return TyreForces(*(o.reshape(arrays[0].shape) for o in out))


def _peaks(p: MFCoefficients, fz_n) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    fz = np.asarray(fz_n, dtype=float)
    flat = np.ascontiguousarray(fz).ravel()
    out = [np.empty(flat.size) for _ in range(3)]
    _peaks_flat(p, flat, *out)
    return tuple(o.reshape(fz.shape) for o in out)


# --------------------------------------------------------------------------------------------
# Public object
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class MagicFormula:
    """A Magic Formula tyre: the coefficients of one .tir file, with optional scaling overrides.

    ``forces`` and ``peak_slip_ratio`` are thin wrappers over :func:`mf_forces` and
    :func:`peak_slip_ratio_scalar`; the vehicle's hot loop calls those with ``coefficients``.
    """

    coefficients: MFCoefficients
    source: str = ""

    def __post_init__(self) -> None:
        cx = self.coefficients.PCX1 * self.coefficients.LCX
        if not cx > 1.0:
            raise ParameterError("tyre.scaling.LCX", self.coefficients.LCX,
                                 f"PCX1*LCX={cx:g}: must be > 1 (the Fx curve of "
                                 f"{self.source or 'the tyre'} needs a peak for the "
                                 "throttle's slip saturation)")

    @classmethod
    def from_tir(cls, path: str | Path, **scaling: float) -> MagicFormula:
        """Read ``path``; keyword arguments override scaling factors, e.g. ``LMUY=1.33``."""
        tyre = cls(coefficients_from_tir(path), str(path))
        return tyre.scaled(**scaling) if scaling else tyre

    def scaled(self, **scaling: float) -> MagicFormula:
        """A copy with the given scaling factors (``LMUX``, ``LMUY``, ...) replaced: each in
        (0, 10], or [0, 10] where 0 switches a term off: LMUV (the speed-dependent friction
        decay) and the shifts LHX, LHY, LVX, LVY (the fitted ply-steer and conicity
        offsets)."""
        return self._replaced("scaling", "scaling factor", _SCALING_KEYS, scaling,
                              lambda name: (0.0, 10.0, name not in _MAY_BE_ZERO))

    def with_transient(self, **coefficients: float) -> MagicFormula:
        """A copy with the longitudinal transient coefficients PTX1-PTX3 (MF 5.2, the
        relaxation length of :func:`longitudinal_relaxation_length_m`) replaced, for a file
        that does not give them (PTX1 = 0): PTX1 in (0, 10], PTX2 and PTX3 in [-10, 10]."""
        return self._replaced("transient", "transient coefficient", TRANSIENT_KEYS,
                              coefficients, lambda name: (0.0, 10.0, True) if name == "PTX1"
                              else (-10.0, 10.0, False))

    def _replaced(self, group: str, what: str, known: tuple[str, ...],
                  values: dict[str, float], bounds) -> MagicFormula:
        """A copy with ``values`` of the coefficients ``known`` replaced, each checked within
        ``bounds(name)`` = (low, high, low_open); a key of ``tyre.<group>`` outside ``known``
        is a ParameterError."""
        checked = {}
        for name, value in values.items():
            if name not in known:
                raise ParameterError(f"tyre.{group}.{name}", value,
                                     f"unknown {what}; known are " + ", ".join(known))
            low, high, low_open = bounds(name)
            checked[name] = check_number(f"tyre.{group}.{name}", value, low, high,
                                         low_open=low_open)
        return MagicFormula(self.coefficients._replace(**checked), self.source)

    @property
    def unloaded_radius_m(self) -> float:
        return self.coefficients.UNLOADED_RADIUS

    @property
    def vx_low_mps(self) -> float:
        return self.coefficients.VXLOW

    def forces(self, fz, kappa, alpha, gamma=0.0, vx=None) -> TyreForces:
        """Fx, Fy (N), Mz (N m), ISO-W, for load ``fz`` (N), slip ratio, slip and camber (rad)."""
        return mf_forces(self.coefficients, fz, kappa, alpha, gamma, vx)

    def peak_slip_ratio(self, fz) -> np.ndarray:
        """Slip ratio at which the pure-slip drive force peaks, at load ``fz`` (N)."""
        return _peaks(self.coefficients, fz)[0]

    def peak_friction(self, fz) -> tuple[np.ndarray, np.ndarray]:
        """Pure-slip peak friction coefficients (mu_x, mu_y) = (Dx/Fz, |Dy|/Fz) at load fz (N)."""
        return _peaks(self.coefficients, fz)[1:]
