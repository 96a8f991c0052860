"""VCP: a plate differential and a viscous coupling in parallel, [PAPER] Eqs. 5-6."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from lsd_core.differential import Differential
from lsd_core.differentials.plate import PlateParams
from lsd_core.differentials.viscous import ViscousParams


@dataclass(frozen=True)
class VcpDifferential(Differential):
    """T_lock = T_p + T_vc ([PAPER] Eqs. 5-6): the torque- and the speed-sensitive parts add."""

    plate: PlateParams
    viscous: ViscousParams

    kind: ClassVar[str] = "vcp"
    label: ClassVar[str] = "viscous combined plate: plate and viscous coupling together (Eqs. 5-6)"
    colour: ClassVar[str] = "#9467bd"  # its line in every figure
    parts: ClassVar[dict[str, type]] = {"plate": PlateParams, "viscous": ViscousParams}
