"""Numba set-up of the ANCF kernels: ``njit`` with an on-disk cache keyed by their sources.

Numba's cache invalidates a compiled function only when *its own* source file changes.
The ANCF kernels call each other across modules (``integrator`` -> ``tether`` ->
``element`` -> ``orbit``), so after an edit of ``element.py`` a cached ``tether``
function would silently keep the old element code.  Importing :data:`njit` from here
first points ``numba.config.CACHE_DIR`` at a sub-directory named after a hash of all
kernel sources, so any change to any of them starts a fresh cache.  The base directory
is ``$NUMBA_CACHE_DIR`` or, if unset, ``~/.cache/tss_dynamics/numba``.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba
from numba import njit  # noqa: F401  (re-exported for the kernel modules)

KERNEL_MODULES = ("jit.py", "orbit.py", "element.py", "tether.py", "satellite.py",
                  "banded.py", "integrator.py")
"""Source files whose Numba functions call each other (the cache key)."""


def source_hash() -> str:
    """SHA-256 (first 16 hex digits) of the kernel sources and the Numba version."""
    here = Path(__file__).resolve().parent
    digest = hashlib.sha256(numba.__version__.encode())
    for name in KERNEL_MODULES:
        path = here / name
        if path.is_file():
            digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def _configure_cache() -> None:
    base = os.environ.get("NUMBA_CACHE_DIR") or str(Path.home() / ".cache" / "tss_dynamics" / "numba")
    numba.config.CACHE_DIR = str(Path(base) / f"tss-{source_hash()}")


_configure_cache()
