"""The one compilation setting of the hot loop: numba's ``njit``, cached, IEEE arithmetic.

``cache=True`` keeps compiled code in ``__pycache__`` between processes; ``fastmath`` stays off
and ``error_model="numpy"`` gives inf/nan rather than exceptions, so a compiled function
returns the same bits as its Python source run under ``NUMBA_DISABLE_JIT=1``.
"""

from __future__ import annotations

from numba import njit

jit = njit(cache=True, error_model="numpy")
