"""The one compilation setting of the hot loop: numba's ``njit``, cached, IEEE arithmetic.

``cache=True`` keeps compiled code between processes; ``fastmath`` stays off and
``error_model="numpy"`` gives inf/nan rather than exceptions, so compiled code returns the
same bits as its Python source run under ``NUMBA_DISABLE_JIT=1``.

numba checks a cached function against its own source file only, not against the functions
it calls in other files, so an edit to ``tyre.py`` would leave a stale ``vehicle.py`` cache.
The cache therefore lives in a directory named by the digest of every lsd_core source file:
any edit to any of them starts a fresh cache (``__pycache__/numba-<digest>`` of this package,
or ``NUMBA_CACHE_DIR`` when set).
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba
from numba import njit

_HERE = Path(__file__).resolve().parent


def source_digest() -> str:
    """sha256 over the paths and contents of every lsd_core source file (subpackages too)."""
    digest = hashlib.sha256()
    for path in sorted(_HERE.rglob("*.py")):
        name = path.relative_to(_HERE).as_posix().encode()
        digest.update(name + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


if not os.environ.get("NUMBA_CACHE_DIR"):
    numba.config.CACHE_DIR = str(_HERE / "__pycache__" / f"numba-{source_digest()[:16]}")

jit = njit(cache=True, error_model="numpy")
#: For small helpers that take the large coefficient tuple: inlined by numba into the caller,
#: so the tuple is not copied at each call.
jit_inline = njit(cache=True, error_model="numpy", inline="always")


@jit
def _ready() -> bool:
    return True


def cache_dir() -> Path:
    """numba's cache directory for this source (:func:`source_digest`)."""
    return Path(numba.config.CACHE_DIR)


def compiled_or_cached(function) -> bool:
    """Whether ``function`` (a :data:`jit` function) is compiled in this process or held in
    numba's cache for this source: its next first call in a process loads it (about a
    second) instead of compiling it."""
    if function.signatures:
        return True
    module = function.py_func.__module__.rpartition(".")[2]
    return any(cache_dir().rglob(f"{module}.{function.py_func.__qualname__}-*.nbi"))


def load_compiler() -> None:
    """Load numba's compiler registries now, not at the process's first compiled call (which
    does: about 0.6 s, scipy.linalg with them), e.g. before forking workers that would each
    load them."""
    _ready()
