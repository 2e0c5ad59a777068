"""Switch-resolving mesh refinement (hp-adaptive, in the manner of GPOPS-II).

The ``optimal`` objective does not contain the tension, so its optimum is
bang–singular: arcs with ``T = Tmax``, ``T = Tmin``, on the monotone bound ``L' = 0``,
and interior (singular) arcs, with the control jumping or kinking at the switches.
One polynomial across a switch converges slowly (and, bounded conservatively, sits
above the optimum).  This module

1. classifies a solved plan sample by sample into arcs (:func:`detect_arcs`): upper
   bound, lower bound, pay-out bound, interior; the first arcs come from a probe
   bounded at the LG points only, classified at those points (:func:`point_labels`);
2. builds a mesh whose phase boundaries are those switch times, as NLP variables
   (:class:`tss_planner.mesh.Mesh` ``switches``), so the solver places each switch
   exactly and every interval carries one smooth arc (:func:`arc_mesh`);
3. estimates the collocation residual between the collocation points of every interval
   (:func:`residual_errors`) for the ph refinement inside the phases.
"""

from __future__ import annotations

import numpy as np

from tss_planner.collocation import differentiation_matrix, interpolation_matrix, support_points
from tss_planner.mesh import Mesh
from tss_planner.problem import scaled_dynamics

SAMPLES = 3001
"""Samples of the plan used to classify arcs [-]."""
BOUND_TOL = 2e-3
"""A tension within this fraction of ``Tmax - Tmin`` of a bound is on that bound [-]."""
VELOCITY_TOL = 1e-3
"""A scaled pay-out velocity ``|d Lambda / d tau|`` below this is on the monotone bound [-]."""
MIN_ARC = 0.005
"""Arcs shorter than this fraction of the horizon are merged into a neighbour [-]."""
INTERVAL_LENGTH = 0.1
"""Longest interval inside a phase, as a fraction of the horizon [-]."""
POINTS = 8
"""LG points per interval of an arc mesh on interior and pay-out-bound arcs [-]."""
BANG_POINTS = 6
"""LG points per interval on an arc at a tension bound (constant control) [-]."""


def classify(solution, t: np.ndarray) -> np.ndarray:
    """Arc label of each time: ``+1`` upper tension bound, ``-1`` lower, ``2`` on the
    monotone pay-out bound (``L' = 0``), ``0`` interior.

    Parameters
    ----------
    solution : tss_planner.transcription.Solution
    t : ndarray
        Times [s].

    Returns
    -------
    ndarray of int
    """
    p = solution.problem
    u = solution.control(t)
    span = max(p.tension_max_n - p.tension_min_n, 1e-12)
    label = np.zeros(t.size, dtype=int)
    if p.monotone and p.direction != 0:
        v = solution.state(t)[:, 1] / p.velocity_scale_m_s
        label[np.abs(v) < VELOCITY_TOL] = 2
    label[u >= p.tension_max_n - BOUND_TOL * span] = 1
    label[u <= p.tension_min_n + BOUND_TOL * span] = -1
    return label


def point_labels(solution) -> tuple[np.ndarray, np.ndarray]:
    """Arc labels (as :func:`classify`) of a GPM solution at its LG points only.

    The plan of a probe solved with the tension bounded at the LG points alone
    (``control_bounds: lg``) reaches the bounds there while its polynomial rings in
    between: its values at the points show the arcs, its interpolant does not.

    Parameters
    ----------
    solution : tss_planner.gpm.GPMSolution

    Returns
    -------
    (ndarray, ndarray of int)
        The LG points as fractions of the horizon [-] and their labels.
    """
    p = solution.problem
    span = max(p.tension_max_n - p.tension_min_n, 1e-12)
    where, labels = [], []
    for pc in solution.pieces:
        s = support_points(pc.n)[1:]
        u = pc.U * p.tension_scale_n
        label = np.zeros(pc.n, dtype=int)
        if p.monotone and p.direction != 0:
            label[np.abs(pc.X[1, 1:]) < VELOCITY_TOL] = 2
        label[u >= p.tension_max_n - BOUND_TOL * span] = 1
        label[u <= p.tension_min_n + BOUND_TOL * span] = -1
        where.append((pc.tau_a + 0.5 * (pc.tau_b - pc.tau_a) * (s + 1.0)) / p.tau_final)
        labels.append(label)
    return np.concatenate(where), np.concatenate(labels)


def detect_arcs(solution, at_points: bool = False) -> list:
    """Arcs of a solved plan as ``(label, start, end)`` fractions of the horizon.

    Runs of one :func:`classify` label shorter than :data:`MIN_ARC` are absorbed by
    the longer neighbour, so chattering on a singular arc is one arc.

    Parameters
    ----------
    solution : tss_planner.transcription.Solution
    at_points : bool
        Classify the LG points (:func:`point_labels`; each sample takes the label of
        the nearest point) instead of the interpolated plan.

    Returns
    -------
    list of (int, float, float)
    """
    tf = solution.problem.duration_s
    z = np.linspace(0.0, 1.0, SAMPLES)
    if at_points:
        where, labels = point_labels(solution)
        nearest = np.searchsorted(0.5 * (where[1:] + where[:-1]), z)
        label = labels[np.clip(nearest, 0, labels.size - 1)]
    else:
        label = classify(solution, z * tf)
    runs = []
    start = 0
    for i in range(1, z.size + 1):
        if i == z.size or label[i] != label[start]:
            runs.append([int(label[start]), start, i])
            start = i
    changed = True
    while changed and len(runs) > 1:
        changed = False
        lengths = [r[2] - r[1] for r in runs]
        j = int(np.argmin(lengths))
        if lengths[j] < MIN_ARC * (z.size - 1):
            if j == 0:
                k = 1
            elif j == len(runs) - 1:
                k = j - 1
            else:
                k = j - 1 if lengths[j - 1] >= lengths[j + 1] else j + 1
            lo, hi = min(j, k), max(j, k)
            keep = runs[k][0]
            runs[lo:hi + 1] = [[keep, runs[lo][1], runs[hi][2]]]
            changed = True
        merged = []  # neighbours with the same label become one run
        for r in runs:
            if merged and merged[-1][0] == r[0]:
                merged[-1][2] = r[2]
            else:
                merged.append(r)
        runs = merged
    n = z.size - 1
    return [(lab, a / n, min(b, n) / n) for lab, a, b in runs]


def arc_mesh(arcs: list, base: Mesh, points: int = POINTS, bang_points: int = BANG_POINTS,
             interval: float = INTERVAL_LENGTH) -> Mesh:
    """Mesh with a free break at every switch between ``arcs``.

    Inside each phase the breaks of ``base`` (the first mesh, clustered at the start
    where the short tether librates fast) are kept unless they lie closer to a switch
    than 30 % of their own interval; then any interval longer than ``interval`` is
    split evenly.  Intervals get ``points`` LG points, ``bang_points`` on an arc at a
    tension bound, the first at least as many as in ``base``.

    Parameters
    ----------
    arcs : list of (label, start, end)
        From :func:`detect_arcs`.
    base : Mesh
    points, bang_points : int
        LG points per interval.
    interval : float
        Longest interval as a fraction of the horizon.

    Returns
    -------
    Mesh
    """
    edges = [0.0] + [a[2] for a in arcs[:-1]] + [1.0]
    old = np.asarray(base.breaks, dtype=float)
    local = np.maximum(np.diff(old)[:-1], np.diff(old)[1:])  # around each inner break
    breaks, switches, counts = [0.0], [], []
    for j in range(len(edges) - 1):
        a, b = edges[j], edges[j + 1]
        inner = old[1:-1]
        keep = (inner > a) & (inner < b) & (np.minimum(inner - a, b - inner) > 0.3 * local)
        knots = np.concatenate(([a], inner[keep], [b]))
        n = bang_points if abs(arcs[j][0]) == 1 else points
        for lo, hi in zip(knots[:-1], knots[1:]):
            parts = max(1, int(np.ceil((hi - lo) / interval - 1e-9)))
            breaks += [float(v) for v in np.linspace(lo, hi, parts + 1)[1:]]
            counts += [int(n)] * parts
        if j < len(edges) - 2:
            switches.append(len(breaks) - 1)
    breaks[-1] = 1.0
    counts[0] = max(counts[0], int(base.points[0]))  # the fast libration of the short tether
    return Mesh(tuple(breaks), tuple(counts), tuple(switches))


def residual_errors(solution) -> np.ndarray:
    """Collocation residual between the collocation points of each interval [m].

    At the midpoints between consecutive support points the state polynomial's
    derivative is compared with the dynamics evaluated on the polynomial state and
    control: ``r = dX/dtau - f(X, u)``; the estimate is ``max |r| h`` over the
    midpoints, turned into metres with the weights of
    :func:`tss_planner.verify.state_distance_m` (``Lf`` times the scaled norm).

    Parameters
    ----------
    solution : tss_planner.gpm.GPMSolution

    Returns
    -------
    ndarray, shape (K,)
    """
    p = solution.problem
    out = np.empty(len(solution.pieces))
    for k, pc in enumerate(solution.pieces):
        sp = support_points(pc.n)
        s = np.concatenate((0.5 * (sp[:-1] + sp[1:]), [0.5 * (sp[-1] + 1.0)]))
        E = interpolation_matrix(sp, s)
        D = differentiation_matrix(sp, s)
        h = pc.tau_b - pc.tau_a
        X = E @ pc.X.T
        dX = (D @ pc.X.T) * 2.0 / h
        u = solution.scaled_control(k, pc.tau_a + 0.5 * h * (s + 1.0))
        f = np.array(scaled_dynamics([X[:, i] for i in range(4)], u, np.sin, np.cos)).T
        r = np.abs(dX - f) * h
        out[k] = p.final_length_m * float(np.max(np.linalg.norm(r, axis=1)))
    return out
