"""Numba set-up of the ANCF kernels: ``njit`` with an on-disk cache keyed by their sources.

Numba's cache invalidates a compiled function only when *its own* source file changes.
The ANCF kernels call each other across modules (``integrator`` -> ``hht_step`` ->
``assembly`` -> ``tether`` -> ``element`` -> ``orbit``), so after an edit of ``element.py`` a cached ``tether``
function would silently keep the old element code.  :func:`njit` here caches every
kernel in a directory named after a hash of all kernel sources (and the Numba
version), so any change to any of them starts a fresh cache.  The base directory is
``$NUMBA_CACHE_DIR`` or, if unset, ``~/.cache/tss_dynamics/numba``.  Numba's global
``config.CACHE_DIR`` is set only while a kernel is decorated (Numba fixes a function's
cache path then), so other packages' caches are not moved.
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

import numba

KERNEL_MODULES = ("jit.py", "kernel_inputs.py", "orbit.py", "element_shape.py",
                  "element_elastic.py", "element_constant.py", "element.py", "tether.py",
                  "body_kernels.py", "banded.py", "assembly.py", "hht_step.py", "integrator.py",
                  "kernel_entry.py", "lumped_bending.py", "lumped_kernels.py",
                  "lumped_matrix.py", "lumped_trbdf2.py")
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


def cache_dir() -> str:
    """Directory of the compiled kernels of this source version."""
    base = os.environ.get("NUMBA_CACHE_DIR") or str(Path.home() / ".cache" / "tss_dynamics" / "numba")
    return str(Path(base) / f"tss-{source_hash()}")


_CACHE_DIR = cache_dir()
_STAMP = "warm.done"
"""File written in the cache directory once :mod:`tss_dynamics.warm` has filled it."""


def is_cached() -> bool:
    """Whether :mod:`tss_dynamics.warm` has compiled this source version's kernels."""
    return (Path(_CACHE_DIR) / _STAMP).is_file()


def mark_cached() -> None:
    Path(_CACHE_DIR).mkdir(parents=True, exist_ok=True)
    (Path(_CACHE_DIR) / _STAMP).write_text(source_hash() + "\n")


def _announce() -> None:
    """One line on stderr when this process will compile kernels (no warm cache yet)."""

    if not is_cached() and not os.environ.get("TSS_NUMBA_QUIET"):
        print(f"[numba] no compiled kernels for this source version in {_CACHE_DIR}: compiling on "
              f"first use (about a minute; `./tss setup` does it ahead)", file=sys.stderr, flush=True)


_announce()


def njit(*args, **kwargs):
    """``numba.njit`` whose ``cache=True`` uses :func:`cache_dir` (same arguments)."""
    def decorate(func):
        old = numba.config.CACHE_DIR
        numba.config.CACHE_DIR = _CACHE_DIR
        try:
            return numba.njit(**kwargs)(func)
        finally:
            numba.config.CACHE_DIR = old

    if len(args) == 1 and callable(args[0]) and not kwargs:
        return decorate(args[0])
    if args:
        raise TypeError("tss_dynamics.jit.njit takes keyword arguments only")
    return decorate
