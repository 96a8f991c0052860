"""Locked differential (spool): both wheels always turn at one speed ([PAPER] Sec. 2)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from lsd_core.differential import Differential


@dataclass(frozen=True)
class LockedDifferential(Differential):
    """T_lock = inf: the pair never slips (the lock-up rule keeps it stuck)."""

    kind: ClassVar[str] = "locked"
    label: ClassVar[str] = "locked (spool): both wheels at one speed"
    colour: ClassVar[str] = "#d62728"  # its line in every figure
    spool: ClassVar[bool] = True

    def locking_torque_nm(self, t_d_nm, omega_d_radps):
        return np.full(np.broadcast(np.asarray(t_d_nm), np.asarray(omega_d_radps)).shape,
                       np.inf)
