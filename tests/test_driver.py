"""Driver: preview steering signs and steady-state geometry, PI throttle, gear choice."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from helpers import inputs

from lsd_core.driver import (
    DriverGains,
    preview_steer_rad,
    select_gear,
    starting_gear,
    throttle_update,
)
from lsd_core.params import ParameterError
from lsd_core.path import RIGHT, circle_path, corner_path
from lsd_core.units import RADPS_PER_RPM

STRAIGHT = corner_path(500.0, 50.0, math.pi / 2, 60.0, RIGHT)


def steer(path, x, y, heading, speed=20.0, times=(0.5,), gains=(0.1,), heading_gain=0.0,
          integral=0.0):
    gains = DriverGains(
        preview_times_s=np.array(times), preview_gains_radpm=np.array(gains),
        heading_gain=heading_gain, preview_error_limit_m=100.0, minimum_preview_speed_mps=5.0,
        steer_limit_rad=math.radians(25.0), path_error_integral_gain_radpms=0.1,
        path_error_integral_time_s=1.0, speed_kp_per_mps=0.0, speed_ki_per_m=0.0,
        slip_saturation_gain=1.0, upshift_radps=900.0, downshift_radps=400.0)
    return preview_steer_rad(path, gains, x, y, heading, speed, x, path.project(x, y, x)[2],
                             integral)


def test_preview_steers_back_towards_the_path():
    assert steer(STRAIGHT, 10.0, 1.0, 0.0) == pytest.approx(-0.1)  # left of path: steer right
    assert steer(STRAIGHT, 10.0, -1.0, 0.0) == pytest.approx(0.1)
    # heading left of the path: the preview point 10 m ahead is 10 sin(0.05) to the left
    assert steer(STRAIGHT, 10.0, 0.0, 0.05) == pytest.approx(-0.1 * 10.0 * math.sin(0.05))
    assert steer(STRAIGHT, 10.0, 0.0, 0.05, times=(1e-9,), heading_gain=2.0) == pytest.approx(
        -0.1, rel=1e-6)
    # the integral of the car's error adds -K_I * integral
    assert steer(STRAIGHT, 10.0, 0.0, 0.0, integral=0.5) == pytest.approx(-0.05)
    # saturated at the steering limit
    assert steer(STRAIGHT, 10.0, 50.0, 0.0) == pytest.approx(-math.radians(25.0))


def test_preview_on_a_circle_gives_its_chord_geometry():
    """On a circle of radius R the point d ahead on the tangent is sqrt(R^2 + d^2) - R outside."""
    path = circle_path(30.0, RIGHT, 2.0)
    d = 20.0 * 0.5
    outside = math.sqrt(30.0**2 + d**2) - 30.0  # to the left of a right-hand circle
    assert steer(path, 0.0, 0.0, 0.0) == pytest.approx(-0.1 * outside, rel=1e-9)


def test_pi_throttle_and_slip_saturation():
    throttle, integral = throttle_update(1.0, 0.5, 0.01, 0.3, 0.3, 0.8, 4.0)
    assert throttle == pytest.approx(0.3 * 1.0 + 0.3 * 0.5)
    assert integral == pytest.approx(0.51)
    # past the peak slip: scaled by 1 - 4 (1.1 - 1) = 0.6, and the integral holds
    throttle, integral = throttle_update(1.0, 0.5, 0.01, 0.3, 0.3, 1.1, 4.0)
    assert throttle == pytest.approx(0.45 * 0.6) and integral == 0.5
    assert throttle_update(1.0, 0.5, 0.01, 0.3, 0.3, 2.0, 4.0)[0] == 0.0
    # output limits: no wind-up beyond full or closed throttle
    assert throttle_update(10.0, 5.0, 0.01, 0.3, 0.3, 0.0, 4.0) == (1.0, 5.0)
    assert throttle_update(-10.0, -5.0, 0.01, 0.3, 0.3, 0.0, 4.0) == (0.0, -5.0)
    # a demand beyond full throttle is clamped to 1 first, then cut by the saturation:
    # raw 0.3 * 10 + 0.3 * 5 = 4.5 -> 1 -> 1 * (1 - 4 (1.1 - 1)) = 0.6
    throttle, integral = throttle_update(10.0, 5.0, 0.01, 0.3, 0.3, 1.1, 4.0)
    assert throttle == pytest.approx(0.6) and integral == 5.0


def test_gear_choice():
    ratios = np.array([10.9, 8.4, 6.9])
    up, down = 8300.0 * RADPS_PER_RPM, 4000.0 * RADPS_PER_RPM
    assert select_gear(0, 80.0, ratios, up, down) == 1  # 10.9 * 80 rad/s = 8327 rpm
    assert select_gear(1, 80.0, ratios, up, down) == 1
    assert select_gear(2, 50.0, ratios, up, down) == 1  # 6.9 * 50 rad/s = 3294 rpm
    assert select_gear(2, 80.0, ratios, up, down) == 2
    assert starting_gear(50.0, ratios, 8300.0) == 0
    assert starting_gear(90.0, ratios, 8300.0) == 1
    with pytest.raises(ValueError, match="above what top gear reaches"):
        starting_gear(200.0, ratios, 8300.0)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"steer_limit_deg": 95.0}, r"driver.steer_limit_deg=95.0: must be between 0 and 90"),
    ({"preview_gains_radpm": (0.1,)}, r"driver.preview_gains_radpm=\[0.1\]: must have one"),
    ({"preview_times_s": (0.1, -0.2), "preview_gains_radpm": (0.1, 0.1)},
     r"driver.preview_times_s=\[0.1, -0.2\]: must be between 0 and 10 s"),
    ({"downshift_rpm": 9000.0}, r"driver.downshift_rpm=9000.0: must be below upshift_rpm"),
    ({"speed_kp_per_mps": -1.0}, r"driver.speed_kp_per_mps=-1.0: must be between 0 and 100"),
])
def test_driver_parameter_errors(kwargs, message):
    with pytest.raises(ParameterError, match=message):
        replace(inputs().driver, **kwargs)
