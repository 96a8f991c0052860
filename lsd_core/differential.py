"""The differential as the car sees it: the model interface, its locking table, the lock-up rule.

The models (open, locked, plate/Salisbury, viscous coupling, VCP) live one per module in
:mod:`lsd_core.differentials`, which is their registry. Each model maps the differential input
torque T_d (N m; drive > 0, coast < 0) and the driven wheel speed difference omega_d (rad/s)
to a locking-torque capacity T_lock >= 0 (N m), as in [PAPER] Eqs. 1-6. The simulation uses
them as look-up tables (:class:`LockingTable`), as the paper does ("perfect actuators", no
clutch engagement dynamics); the compiled loop reads a model as a :class:`DiffModel` record.

[PAPER] "The Influence of Torque and Speed Sensitive Differential Characteristics in a Front
        Wheel Drive Vehicle During On-Limit Manoeuvres", Eqs. 1-6.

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
from dataclasses import dataclass
from functools import lru_cache
from typing import ClassVar, NamedTuple

import numpy as np

from lsd_core.compiled import jit, jit_inline

STUCK, LEFT_FASTER, RIGHT_FASTER = 0, 1, -1


class DiffModel(NamedTuple):
    """A differential as the compiled loop reads it: its locking table on a uniform grid
    (T_d from ``t_d_start_nm`` in steps of ``t_d_step_nm``; omega_d from 0 in steps of
    ``omega_d_step_radps``) or, for a spool, ``spool`` (the pair is always stuck).

    A ``controlled`` differential's clutch torque is commanded by its controller
    (:func:`clutch_torque_command_nm`: the table as its map, plus ``lateral_gain_nmpmps2``
    |a_y|, within ``torque_limit_nm``) through a first-order actuator of
    ``actuator_time_constant_s``; the passive ones have 0, inf and 0 there."""

    spool: bool
    t_d_start_nm: float
    t_d_step_nm: float
    omega_d_step_radps: float
    t_lock_nm: np.ndarray
    controlled: bool
    lateral_gain_nmpmps2: float
    torque_limit_nm: float
    actuator_time_constant_s: float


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

    def model(self) -> DiffModel:
        """The kernel record of this table."""
        return DiffModel(self.spool, float(self.t_d_nm[0]),
                         float(self.t_d_nm[1] - self.t_d_nm[0]),
                         float(self.omega_d_radps[1]), self.t_lock_nm, False, 0.0, math.inf,
                         0.0)

    def lookup(self, t_d_nm: float, omega_d_radps: float) -> float:
        """T_lock at one point (inf for the spool), through :func:`lookup_locking_torque_nm`."""
        if self.spool:
            return math.inf
        return lookup_locking_torque_nm(self.model(), t_d_nm, omega_d_radps)


@jit
def lookup_locking_torque_nm(diff: DiffModel, t_d_nm: float, omega_d_radps: float) -> float:
    """Bilinear interpolation in a uniform table whose omega_d axis starts at 0 (hot loop)."""
    t = diff.t_lock_nm
    nt, nw = t.shape
    u = (t_d_nm - diff.t_d_start_nm) / diff.t_d_step_nm
    v = abs(omega_d_radps) / diff.omega_d_step_radps
    i = min(max(math.floor(u), 0), nt - 2)
    j = min(max(math.floor(v), 0), nw - 2)
    fu, fv = u - i, v - j
    return ((1.0 - fu) * ((1.0 - fv) * t[i, j] + fv * t[i, j + 1])
            + fu * ((1.0 - fv) * t[i + 1, j] + fv * t[i + 1, j + 1]))


@dataclass(frozen=True)
class Differential:
    """The interface of a differential model (one subclass per module of
    :mod:`lsd_core.differentials`).

    A model names itself (``kind``, the ``conf/diff`` option), lists its parameter groups
    (``parts``: attribute name -> parameter dataclass, filled from the flat config), and gives
    its locking-torque capacity; the table and the kernel record follow from that.
    ``spool`` marks a model whose pair never slips. ``label`` says what it is in a line and
    ``colour`` is its line in the report's figures (a matplotlib colour).
    """

    kind: ClassVar[str]
    label: ClassVar[str]
    colour: ClassVar[str]
    parts: ClassVar[dict[str, type]] = {}
    spool: ClassVar[bool] = False

    def locking_torque_nm(self, t_d_nm, omega_d_radps):
        """T_lock (N m) >= 0 at input torque ``t_d_nm`` and speed difference (rad/s).

        By default the sum of the parts' capacities in their order (parts acting in parallel,
        as [PAPER] Eqs. 5-6 add the plate's and the coupling's); a model without parts
        overrides it.
        """
        total = None
        for name in self.parts:
            torque = getattr(self, name).locking_torque_nm(t_d_nm, omega_d_radps)
            total = torque if total is None else total + torque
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

    def model(self) -> DiffModel:
        """The kernel record the simulation reads."""
        return self.table().model()


@lru_cache(maxsize=16)  # 4.8 MB each
def _tabulate(diff: Differential, t_d_max_nm: float, omega_d_max_radps: float, n_t_d: int,
              n_omega_d: int) -> LockingTable:
    t_d = np.linspace(-t_d_max_nm, t_d_max_nm, n_t_d)
    omega = np.linspace(0.0, omega_d_max_radps, n_omega_d)
    if diff.spool:
        values = np.zeros((n_t_d, n_omega_d))
    else:
        values = np.ascontiguousarray(diff.locking_torque_nm(t_d[:, None], omega[None, :]))
    for array in (t_d, omega, values):
        array.setflags(write=False)
    return LockingTable(t_d, omega, values, spool=diff.spool)


@jit
def clutch_torque_command_nm(diff: DiffModel, t_d_nm: float, omega_d_radps: float,
                             lateral_acceleration_mps2: float) -> float:
    """A controlled differential's clutch torque command (N m): its map (the locking table)
    at the measured input torque and speed difference plus ``lateral_gain_nmpmps2`` |a_y|,
    limited to ``torque_limit_nm``."""
    return min(lookup_locking_torque_nm(diff, t_d_nm, omega_d_radps)
               + diff.lateral_gain_nmpmps2 * abs(lateral_acceleration_mps2),
               diff.torque_limit_nm)


@jit
def clutch_actuator_torque_nm(torque_nm: float, command_nm: float, time_constant_s: float,
                              dt_s: float) -> float:
    """The clutch torque after a step of a first-order actuator, tau dT/dt = T_cmd - T, with
    the command held over the step: its exact response, T + (T_cmd - T) (1 - exp(-dt / tau)),
    the zero-order-hold discretisation of a first-order lag (Franklin, Powell and Workman,
    *Digital Control of Dynamic Systems*, 3rd ed., 1998, Sec. 4.3) (stable and exact for any
    step; tau = 0 is the paper's perfect actuator, T = T_cmd)."""
    if time_constant_s == 0.0:
        return command_nm
    return torque_nm - (command_nm - torque_nm) * math.expm1(-dt_s / time_constant_s)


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


@jit_inline
def axle_torques(diff: DiffModel, t_case_nm: float, t_road_left_nm: float,
                 t_road_right_nm: float, omega_d_radps: float, j_wheel_kgm2: float,
                 j_input_kgm2: float, mode: int,
                 clutch_torque_nm: float) -> tuple[float, float, float, float, float]:
    """(T_d, T_lock, T_b, left and right wheel accelerations) of the driven axle in ``mode``.

    ``t_case_nm`` is the engine torque at the case, ``omega_d_radps`` = omega_left -
    omega_right; T_lock is inf for a spool, ``clutch_torque_nm`` for a controlled differential
    (its map where that is NaN: the steady starts) and the table's otherwise.
    """
    t_d, mean_acc = differential_input_torque_nm(t_case_nm, t_road_left_nm, t_road_right_nm,
                                                 j_wheel_kgm2, j_input_kgm2)
    if diff.spool:
        t_lock = math.inf
    elif diff.controlled and not math.isnan(clutch_torque_nm):
        t_lock = clutch_torque_nm
    else:
        t_lock = lookup_locking_torque_nm(diff, t_d, omega_d_radps)
    t_bias = bias_torque_nm(t_road_left_nm, t_road_right_nm, t_lock, mode)
    acc_left, acc_right = wheel_accelerations_radps2(t_d, mean_acc, t_road_left_nm,
                                                     t_road_right_nm, t_bias, j_wheel_kgm2,
                                                     mode)
    return t_d, t_lock, t_bias, acc_left, acc_right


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
