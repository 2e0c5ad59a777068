"""One BLAS thread for IPOPT's linear algebra, so that a plan does not depend on the
machine's core count.

IPOPT's MUMPS calls the OpenBLAS that the CasADi wheel bundles
(``libcasadi-tp-openblas``).  With more than one thread OpenBLAS splits its products
differently, and the plan moves at round-off (the cost of ``paper-5.2.1-optimal`` is
1.1695613993218392 with two threads, ...403 with one).  A slack flight of that plan is
chaotic, so a round-off change of the plan changes the rebound it flies
(docs/slack-models.md).  ``threadpoolctl`` does not know CasADi's library by name, and
OpenBLAS reads ``OPENBLAS_NUM_THREADS`` only when it is loaded, so
:func:`pin_openblas_threads` sets the count through OpenBLAS's own
``openblas_set_num_threads`` in every OpenBLAS this process has loaded: CasADi's, and
NumPy's and SciPy's, whose products sample the plan (with two threads the stock Noble
NumPy moved a sampled value in its 12th digit).  The pin holds for the rest of the
process; the planner's programs are small (a few hundred variables) and nothing else in
the project spends time in BLAS, so one thread costs no measurable time.
"""

from __future__ import annotations

import ctypes
import os

MAPS = "/proc/self/maps"
"""Linux's list of the mapped files of this process (where the loaded libraries are read)."""

SYMBOL_PREFIXES = ("", "scipy_")
SYMBOL_SUFFIXES = ("", "64_")
"""Name variants of ``openblas_set_num_threads`` / ``openblas_get_num_threads``: plain
(CasADi's, SciPy < 1.13), ``64_`` (NumPy < 2's ILP64 build) and ``scipy_`` (the
``scipy-openblas`` wheels of NumPy 2 and SciPy >= 1.13)."""


def loaded_openblas(maps: str = MAPS) -> list[str]:
    """Paths of the loaded shared libraries whose file name contains ``openblas``
    (none where ``maps`` cannot be read, e.g. off Linux)."""
    try:
        with open(maps, encoding="utf-8", errors="replace") as fh:
            lines = fh.read().splitlines()
    except OSError:
        return []
    paths = []
    for line in lines:
        fields = line.split(maxsplit=5)        # address perms offset dev inode [path]
        path = fields[5].strip() if len(fields) == 6 else ""
        name = os.path.basename(path)
        if "openblas" in name and ".so" in name and path not in paths:
            paths.append(path)
    return paths


def pin_openblas_threads(threads: int = 1) -> dict[str, int]:
    """Set every loaded OpenBLAS to ``threads`` threads [-].

    Returns
    -------
    dict
        Library path -> its thread count after the call (libraries without
        ``openblas_set_num_threads`` are left out).
    """
    if threads < 1:
        raise ValueError(f"threads must be at least 1, got {threads}")
    done = {}
    for path in loaded_openblas():
        try:
            lib = ctypes.CDLL(path, mode=getattr(os, "RTLD_NOLOAD", 0) | ctypes.RTLD_GLOBAL)
        except OSError:
            continue
        pair = openblas_thread_functions(lib)
        if pair is None:
            continue
        setter, getter = pair
        setter.argtypes, setter.restype = [ctypes.c_int], None
        getter.argtypes, getter.restype = [], ctypes.c_int
        if getter() != threads:
            setter(int(threads))
        done[path] = int(getter())
    return done


def openblas_thread_functions(lib):
    """``(set, get)`` thread-count functions of an OpenBLAS library under the first name
    variant it exports (:data:`SYMBOL_PREFIXES`, :data:`SYMBOL_SUFFIXES`), or None."""
    for prefix in SYMBOL_PREFIXES:
        for suffix in SYMBOL_SUFFIXES:
            try:
                return (getattr(lib, f"{prefix}openblas_set_num_threads{suffix}"),
                        getattr(lib, f"{prefix}openblas_get_num_threads{suffix}"))
            except AttributeError:
                continue
    return None
