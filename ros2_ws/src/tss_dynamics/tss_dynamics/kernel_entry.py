"""Entry points of the ANCF-ALE kernels for Python callers: plain tuples in, named ones inside.

Numba's dispatcher types every argument of a call from Python before it can pick the
compiled code.  Arrays, scalars and plain (nested) tuples of them are typed in C in a
few microseconds; a named tuple falls back to typing in Python, field by field, which
cost 20-190 us per call of :func:`tss_dynamics.integrator.hht_steps` or
:func:`tss_dynamics.assembly.assemble_system` on their nested structures, about a third
of the run time of a taut benchmark.  So Python passes the structures of
:mod:`tss_dynamics.kernel_inputs` as plain tuples (:func:`plain`, built once per
model or mesh), and the thin kernels here rebuild the named tuples inside Numba (free:
the same values, no copies) before calling the named-part kernels.

The rebuilders (:func:`as_system` ...) take their field order from the named tuples
of :mod:`tss_dynamics.kernel_inputs` (``NamedTuple(*fields)``); what they write by
hand is only which fields are nested structures, and a rebuilder that disagrees with
a named tuple does not compile (``test_kernel_entry`` round-trips each of them).
"""

from __future__ import annotations

from tss_dynamics.assembly import assemble_system
from tss_dynamics.integrator import hht_steps
from tss_dynamics.jit import njit
from tss_dynamics.kernel_inputs import (ChainWorkspace, ConstantTables, Controls, ElementOut,
                                        ElementScratch, Factorisation, Field, KernelLayout,
                                        State, System, SystemOut, TetherParams, Vectors, Weights)


def plain(value):
    """``value`` with every (nested) named tuple turned into a plain tuple of the same
    fields, in the same order; arrays and scalars are kept (shared, not copied)."""
    if isinstance(value, tuple):
        return tuple(plain(item) for item in value)
    return value


@njit(cache=True)
def as_system(t):
    """:class:`~tss_dynamics.kernel_inputs.System` from ``plain(System(...))``."""
    return System(KernelLayout(*t[0]), t[1], TetherParams(*t[2]), Field(*t[3]), *t[4:])


@njit(cache=True)
def as_workspace(t):
    """:class:`~tss_dynamics.kernel_inputs.ChainWorkspace` from its plain tuple."""
    return ChainWorkspace(ElementScratch(*t[0]), ElementOut(*t[1]), ConstantTables(*t[2]),
                          *t[3:])


@njit(cache=True)
def hht_steps_entry(sys, st, t0, h, nsteps, ctl, fac, stats):
    """:func:`tss_dynamics.integrator.hht_steps` on plain tuples (same arguments)."""
    return hht_steps(as_system(sys), State(*st), t0, h, nsteps, Controls(*ctl),
                     Factorisation(*fac), stats)


@njit(cache=True)
def assemble_system_entry(sys, vec, lengths, v, vd, wts, want_jac, out, ws):
    """:func:`tss_dynamics.assembly.assemble_system` on plain tuples (same arguments)."""
    assemble_system(as_system(sys), Vectors(*vec), lengths, v, vd, Weights(*wts), want_jac,
                    SystemOut(*out), as_workspace(ws))
