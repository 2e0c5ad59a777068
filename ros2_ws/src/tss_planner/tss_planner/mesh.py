"""Mesh of the multi-interval pseudospectral transcription and its refinement.

A mesh divides the scaled horizon ``[0, tau_f]`` into intervals, each carrying its own
number of Legendre–Gauss points (an "hp" mesh).  The first mesh grows geometrically
from the start, where the short tether makes the libration fast (physics.md §7);
refinement raises the degree of an interval (p) or splits it (h) where the verified
local error is large.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Mesh:
    """Interval boundaries as fractions of the horizon and LG points per interval.

    Attributes
    ----------
    breaks : tuple of float
        ``0 = b_0 < b_1 < ... < b_K = 1`` [-].
    points : tuple of int
        Number of LG points of each of the K intervals.
    switches : tuple of int
        Indices (1 .. K-1) of the breaks that are decision variables of the NLP (the
        switch times of :mod:`tss_planner.switches`); ``breaks`` then holds their
        initial guess.  The fixed breaks between two free ones (or the ends) keep their
        relative position inside that "phase".
    """

    breaks: tuple
    points: tuple
    switches: tuple = ()

    def __post_init__(self):
        b = np.asarray(self.breaks, dtype=float)
        if b.ndim != 1 or b.size < 2 or b[0] != 0.0 or b[-1] != 1.0 or np.any(np.diff(b) <= 0):
            raise ValueError("mesh breaks must increase from 0 to 1")
        if len(self.points) != b.size - 1 or any(int(n) < 1 for n in self.points):
            raise ValueError("every mesh interval needs at least one Legendre-Gauss point")
        if any(not 0 < int(j) < b.size - 1 for j in self.switches) or \
                list(self.switches) != sorted(set(self.switches)):
            raise ValueError("free mesh breaks must be distinct interior break indices, increasing")

    def phases(self) -> list:
        """``(first, last)`` break indices of each phase (between free breaks and the ends)."""
        edges = [0, *[int(j) for j in self.switches], self.intervals]
        return list(zip(edges[:-1], edges[1:]))

    def relative_lengths(self) -> np.ndarray:
        """Each interval's length as a fraction of its phase, shape (K,) [-]."""
        b = np.asarray(self.breaks, dtype=float)
        out = np.empty(self.intervals)
        for first, last in self.phases():
            out[first:last] = np.diff(b[first:last + 1]) / (b[last] - b[first])
        return out

    def with_breaks(self, breaks) -> "Mesh":
        """The same mesh with new break positions (e.g. the solved switch times)."""
        return Mesh(tuple(float(v) for v in breaks), self.points, self.switches)

    @property
    def intervals(self) -> int:
        """Number of intervals K."""
        return len(self.points)

    @property
    def total_points(self) -> int:
        """Total number of LG (collocation) points."""
        return int(sum(self.points))

    def fractions(self) -> np.ndarray:
        """Interval lengths as fractions of the horizon, shape (K,) [-]."""
        return np.diff(np.asarray(self.breaks, dtype=float))

    def refined(self, points: dict) -> "Mesh":
        """A mesh with some intervals replaced by equal sub-intervals.

        Parameters
        ----------
        points : dict
            ``{k: [n_1, ..., n_B]}``: interval ``k`` becomes B equal sub-intervals
            with these LG point counts (B = 1 just changes its degree).

        Returns
        -------
        Mesh
        """
        breaks = [0.0]
        counts = []
        index = {0: 0}  # old break index -> new break index (free breaks stay free)
        for k, n in enumerate(self.points):
            a, b = self.breaks[k], self.breaks[k + 1]
            new = [int(v) for v in points.get(k, [n])]
            if not new or min(new) < 1:
                raise ValueError("every refined interval needs at least one LG point")
            for j in range(1, len(new) + 1):
                breaks.append(a + (b - a) * j / len(new))
            counts += new
            index[k + 1] = len(counts)
        breaks[-1] = 1.0
        return Mesh(tuple(breaks), tuple(counts), tuple(index[j] for j in self.switches))


def ph_refinement(mesh: Mesh, errors: np.ndarray, target: float, n_min: int,
                  n_max: int) -> Mesh:
    """One pass of the ph mesh refinement of Patterson, Hager & Rao (2014).

    Every interval whose error ``e`` exceeds ``target`` gets
    ``P = max(3, ceil(log(e / target) / log(N)))`` more points (spectral convergence
    assumed); if ``N + P`` exceeds ``n_max`` it is split instead into
    ``B = max(2, ceil((N + P) / n_min))`` equal sub-intervals of ``n_min`` points.

    Parameters
    ----------
    mesh : Mesh
    errors : array_like, shape (K,)
        Error estimate of each interval [m] (non-finite counts as too large).
    target : float
        Acceptable error per interval [m].
    n_min, n_max : int
        Fewest and most LG points of an interval.

    Returns
    -------
    Mesh
        ``mesh`` itself if no interval exceeds the target.
    """
    e = np.asarray(errors, dtype=float)
    if e.size != mesh.intervals:
        raise ValueError("need one error per mesh interval")
    if not target > 0.0:
        raise ValueError("the refinement target must be positive")
    n_min = max(2, int(n_min))
    n_max = max(n_min, int(n_max))
    change = {}
    for k, n in enumerate(mesh.points):
        ek = e[k] if np.isfinite(e[k]) else 1e6 * target
        if ek <= target:
            continue
        grow = max(3, int(np.ceil(np.log(ek / target) / np.log(max(n, 2)))))
        if n + grow <= n_max:
            change[k] = [n + grow]
        else:
            parts = max(2, int(np.ceil((n + grow) / n_min)))
            change[k] = [n_min] * parts
    return mesh.refined(change) if change else mesh


def geometric_mesh(intervals: int, points: int, ratio: float) -> Mesh:
    """Mesh whose interval lengths grow by ``ratio`` from one interval to the next.

    Lengths are proportional to ``ratio ** k`` (k = 0 .. K-1); ``ratio = 1`` gives
    equal intervals.

    Parameters
    ----------
    intervals : int
        Number of intervals K >= 1.
    points : int
        LG points per interval N >= 1.
    ratio : float
        Growth ratio >= 1 [-].

    Returns
    -------
    Mesh
    """
    if int(intervals) != intervals or intervals < 1:
        raise ValueError(f"a mesh needs at least one interval, got {intervals!r}")
    if not np.isfinite(ratio) or ratio < 1.0:
        raise ValueError(f"the clustering ratio must be a number >= 1, got {ratio!r}")
    lengths = float(ratio) ** np.arange(int(intervals))
    b = np.concatenate(([0.0], np.cumsum(lengths) / lengths.sum()))
    b[-1] = 1.0
    return Mesh(tuple(float(v) for v in b), tuple([int(points)] * int(intervals)))
