"""Physical constants and the unit conversions used at the configuration edge (one place each)."""

import math

#: Standard gravity, m/s^2 (ISO 80000-3; CGPM 1901).
GRAVITY_MPS2 = 9.80665
#: rad/s per rpm, and its inverse.
RADPS_PER_RPM = 2.0 * math.pi / 60.0
RPM_PER_RADPS = 60.0 / (2.0 * math.pi)
#: m^2/s per mm^2/s (centistokes): kinematic viscosity.
M2PS_PER_MM2PS = 1e-6
