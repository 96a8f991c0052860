"""The registry of differential models: ``kind`` (the ``conf/diff`` option) -> class.

Adding a model: its module here (a :class:`lsd_core.differential.Differential` subclass), its
``conf/diff/<kind>.yaml`` and one line below (docs/architecture.md).
"""

from __future__ import annotations

from lsd_core.differential import Differential
from lsd_core.differentials.active import ActiveDifferential, ActiveParams
from lsd_core.differentials.locked import LockedDifferential
from lsd_core.differentials.open import OpenDifferential
from lsd_core.differentials.plate import PlateDifferential, PlateParams
from lsd_core.differentials.torsen import TorsenDifferential, TorsenParams
from lsd_core.differentials.vcp import VcpDifferential
from lsd_core.differentials.viscous import ViscousDifferential, ViscousParams

DIFFERENTIALS: dict[str, type[Differential]] = {
    cls.kind: cls for cls in (OpenDifferential, LockedDifferential, PlateDifferential,
                              ViscousDifferential, VcpDifferential, TorsenDifferential,
                              ActiveDifferential)}
KINDS = tuple(DIFFERENTIALS)

__all__ = ["DIFFERENTIALS", "KINDS", "ActiveDifferential", "ActiveParams",
           "LockedDifferential", "OpenDifferential", "PlateDifferential", "PlateParams",
           "TorsenDifferential", "TorsenParams", "VcpDifferential", "ViscousDifferential",
           "ViscousParams"]
