"""Open differential: no locking torque, so it splits the input torque equally ([PAPER] Sec. 2)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from lsd_core.differential import Differential


@dataclass(frozen=True)
class OpenDifferential(Differential):
    """T_lock = 0: equal torque to both wheels whatever their speeds."""

    kind: ClassVar[str] = "open"
    label: ClassVar[str] = "open: equal torque to both wheels"
    colour: ClassVar[str] = "#4d4d4d"  # its line in every figure

    def locking_torque_nm(self, t_d_nm, omega_d_radps):
        return np.zeros(np.broadcast(np.asarray(t_d_nm), np.asarray(omega_d_radps)).shape)
