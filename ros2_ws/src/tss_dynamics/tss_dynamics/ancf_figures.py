"""Reported figures of the ANCF-ALE state (physics.md §9, "What is reported"): the
element axial forces (each element's mean over its Gauss points), the slack count, and
the run figures that :meth:`tss_dynamics.ancf.AncfModel.watch` keeps at every advance's
end.  Compiled kernels: they run once per control period."""

from __future__ import annotations

import math

import numpy as np
from tss_dynamics.jit import njit


@njit(cache=True)
def _mean_force(ngp, k):
    """Mean of element ``k``'s Gauss-point axial forces [N]."""
    acc = 0.0
    for j in range(ngp.shape[1]):
        acc += ngp[k, j]
    return acc / ngp.shape[1]


@njit(cache=True)
def element_forces(ngp, axial):
    """Element axial forces, the mean of each element's Gauss-point forces, into ``axial``
    [N]; returns the largest of them [N] and the number ``<= 0`` (slack, as
    :func:`~tss_dynamics.interface.slack_count`)."""
    peak = -np.inf
    slack = 0
    for k in range(ngp.shape[0]):
        axial[k] = _mean_force(ngp, k)
        peak = max(peak, axial[k])
        slack += axial[k] <= 0.0
    return peak, slack


@njit(cache=True)
def peak_and_slack(ngp):
    """:func:`element_forces`' largest element force [N] and slack count without the
    forces themselves (the same arithmetic, no array: the runner's per-period probe)."""
    peak = -np.inf
    slack = 0
    for k in range(ngp.shape[0]):
        axial = _mean_force(ngp, k)
        peak = max(peak, axial)
        slack += axial <= 0.0
    return peak, slack


WATCH_FIELDS = ("peak_tension", "peak_tension_time", "slack", "slack_events", "t",
                "deployed_length", "distance")
"""The entries of :meth:`~tss_dynamics.ancf.AncfModel.watch`'s array."""


@njit(cache=True)
def watch_state(ngp, q, lengths, master, sub, t, w):
    """Update a run's figures ``w`` (:data:`WATCH_FIELDS`) with the state at ``t`` [s]:
    the largest element force seen [N] and when [s] (the first of equal ones), whether
    an element is slack now (1, 0; -1 before the first state), the taut -> slack
    transitions, and the time [s], deployed length [m] and satellite distance [m] of
    this state; from the Gauss-point forces ``ngp`` [N] as :func:`peak_and_slack`."""
    peak, slack = peak_and_slack(ngp)
    if peak > w[0]:
        w[0] = peak
        w[1] = t
    now = 1.0 if slack > 0 else 0.0
    if w[2] == 0.0 and now == 1.0:
        w[3] += 1.0
    w[2] = now
    w[4] = t
    total = 0.0
    for k in range(lengths.shape[0]):
        total += lengths[k]
    w[5] = total
    d2 = 0.0
    for i in range(3):
        x = q[sub + i] - q[master + i]
        d2 += x * x
    w[6] = math.sqrt(d2)
