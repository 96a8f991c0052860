"""The time-series channels of a run: one spec for the log row, the stored schema and units.

Each :class:`Channel` names a column (SI unit in its name), its unit and its type; the
compiled loop writes a row in this order through the ``C_*`` offsets below, and storage takes
the column types and the units metadata from the same spec.
"""

from __future__ import annotations

from typing import NamedTuple

WHEELS = ("fl", "fr", "rl", "rr")


class Channel(NamedTuple):
    """One logged quantity."""

    name: str
    unit: str  # SI unit ("1" for a ratio, "" for flags and counts)
    dtype: str = "float64"  # as stored: float64, bool or int8


def _per_wheel(pattern: str, unit: str) -> tuple[Channel, ...]:
    return tuple(Channel(pattern.format(w), unit) for w in WHEELS)


CHANNELS: tuple[Channel, ...] = (
    Channel("time_s", "s"), Channel("x_m", "m"), Channel("y_m", "m"),
    Channel("heading_rad", "rad"), Channel("distance_m", "m"), Channel("speed_mps", "m/s"),
    Channel("target_speed_mps", "m/s"), Channel("longitudinal_acceleration_mps2", "m/s^2"),
    Channel("lateral_acceleration_mps2", "m/s^2"), Channel("yaw_rate_radps", "rad/s"),
    Channel("sideslip_rad", "rad"), Channel("roll_rad", "rad"),
    Channel("road_wheel_angle_rad", "rad"), Channel("throttle", "1"),
    Channel("throttle_cut", "1"), Channel("brake_pedal", "1"), Channel("brake_work_j", "J"),
    Channel("gear", "", "int8"), Channel("engine_speed_radps", "rad/s"),
    Channel("path_error_m", "m"),
    *_per_wheel("wheel_speed_{}_radps", "rad/s"), *_per_wheel("slip_ratio_{}", "1"),
    *_per_wheel("slip_angle_{}_rad", "rad"), *_per_wheel("fx_{}_n", "N"),
    *_per_wheel("fy_{}_n", "N"), *_per_wheel("fz_{}_n", "N"),
    Channel("diff_input_torque_nm", "N m"), Channel("diff_locking_torque_nm", "N m"),
    Channel("diff_bias_torque_nm", "N m"), Channel("diff_locked", "", "bool"),
    Channel("diff_yaw_moment_nm", "N m"), Channel("total_yaw_moment_nm", "N m"),
    *_per_wheel("fx_peak_{}_n", "N"), *_per_wheel("fy_peak_{}_n", "N"),
    *_per_wheel("tyre_work_{}_j", "J"),
    Channel("engine_work_j", "J"), Channel("driveline_loss_j", "J"), Channel("drag_work_j", "J"),
    Channel("rolling_work_j", "J"),
)
NAMES = tuple(c.name for c in CHANNELS)
N_CHANNELS = len(CHANNELS)
UNITS = {c.name: c.unit for c in CHANNELS}
_INDEX = {name: k for k, name in enumerate(NAMES)}

# Offsets of the compiled log row; a per-wheel offset is that of its FL channel (FL FR RL RR).
(C_TIME, C_X, C_Y, C_HEADING, C_DISTANCE, C_SPEED, C_TARGET, C_AX, C_AY, C_YAW_RATE,
 C_SIDESLIP, C_ROLL, C_STEER, C_THROTTLE, C_THROTTLE_CUT, C_BRAKE, C_BRAKE_WORK, C_GEAR,
 C_ENGINE, C_PATH_ERROR, C_TD, C_TLOCK, C_TBIAS, C_LOCKED, C_MDIFF, C_MTOTAL) = (
    _INDEX[n] for n in (
    "time_s", "x_m", "y_m", "heading_rad", "distance_m", "speed_mps", "target_speed_mps",
    "longitudinal_acceleration_mps2", "lateral_acceleration_mps2", "yaw_rate_radps",
    "sideslip_rad", "roll_rad", "road_wheel_angle_rad", "throttle", "throttle_cut",
    "brake_pedal", "brake_work_j", "gear",
    "engine_speed_radps", "path_error_m", "diff_input_torque_nm", "diff_locking_torque_nm",
    "diff_bias_torque_nm", "diff_locked", "diff_yaw_moment_nm", "total_yaw_moment_nm"))
(C_WHEEL_SPEED, C_KAPPA, C_ALPHA, C_FX, C_FY, C_FZ, C_FX_PEAK, C_FY_PEAK,
 C_TYRE_WORK) = (_INDEX[n] for n in (
    "wheel_speed_fl_radps", "slip_ratio_fl", "slip_angle_fl_rad", "fx_fl_n", "fy_fl_n",
    "fz_fl_n", "fx_peak_fl_n", "fy_peak_fl_n", "tyre_work_fl_j"))
#: The energy account's four channels, in the order of their states (engine_work_j first).
C_ENERGY = _INDEX["engine_work_j"]
