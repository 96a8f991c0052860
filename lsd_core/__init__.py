"""lsd_core: the physics of the lsd-study tool (numpy and numba only, no file output)."""

from lsd_core.differential import Differential, LockingTable
from lsd_core.differentials import PlateParams, ViscousParams
from lsd_core.params import ParameterError
from lsd_core.tyre import MagicFormula, TirFileError, TyreForces

__all__ = ["Differential", "LockingTable", "MagicFormula", "ParameterError", "PlateParams",
           "TirFileError", "TyreForces", "ViscousParams"]
