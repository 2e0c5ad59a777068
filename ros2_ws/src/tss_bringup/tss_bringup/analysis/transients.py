"""Transient measures of sampled runs (pure NumPy): settling, first exceedance,
rebound shortfalls, slack time before an instant, attitude angle, the
spring-mass estimate of the first bounce, and the score of a run against the
paper's station-keeping numbers.  Shared by the reproduction
(:mod:`tss_bringup.analysis.reproduce`), the calibration study and the tests.
"""

from __future__ import annotations

import math

import numpy as np

SMALLER = 0.99
""""Smaller" means below this fraction of the other value [-] (a 1 % margin, so that
equal values up to round-off do not count)."""
SETTLE_FRACTION = 0.10
"""Settling: the ANCF-ALE tension stays within ±10 % of the dumbbell's."""
NO_TENSION_N = 1e-3
"""An element force below this carries no tension worth the name [N]: 0.25 % of the
0.4 N bound, above the smoothing band's 0.3 mN."""
PUSH_N = -0.01
"""A rigid (dumbbell) tether force below this pushes [N]."""


def settle_time(t, x, reference, t_start: float, fraction: float = SETTLE_FRACTION,
                horizon_s: float = 1000.0) -> float:
    """Time after ``t_start`` until ``x`` stays within ``fraction`` of ``reference``.

    The last sample in ``[t_start, t_start + horizon_s]`` with
    ``|x - reference| > fraction * |reference|`` gives the settling time
    ``t_last - t_start``; 0 when there is none [s] (to one sample interval).

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times [s].
    x, reference : array_like, shape (n,)
        The signal and its reference, e.g. ANCF-ALE and dumbbell tension [N].
    t_start : float
        Start of the transient [s].
    fraction : float
        Relative band [-], > 0.
    horizon_s : float
        Length of the searched window [s], > 0.
    """
    if not (fraction > 0.0 and horizon_s > 0.0):
        raise ValueError("the settling band and horizon must be positive")
    t, x, ref = (np.asarray(a, dtype=float) for a in (t, x, reference))
    sel = (t >= t_start) & (t <= t_start + horizon_s) & np.isfinite(ref)
    out = sel & (np.abs(x - ref) > fraction * np.abs(ref))
    idx = np.flatnonzero(out)
    return float(t[idx[-1]] - t_start) if idx.size else 0.0


def first_exceedance(t, x, limit: float, t_from: float) -> float | None:
    """First time ``t >= t_from`` with ``|x| > limit``; ``None`` if never [s]."""
    t, x = np.asarray(t, dtype=float), np.asarray(x, dtype=float)
    idx = np.flatnonzero((t >= t_from) & np.isfinite(x) & (np.abs(x) > limit))
    return float(t[idx[0]]) if idx.size else None


def attitude_angle_deg(quaternion) -> np.ndarray:
    """Rotation angle of each attitude from the orbital frame, ``2 acos |q_w|`` [deg]."""
    q = np.asarray(quaternion, dtype=float).reshape(-1, 4)
    return np.degrees(2.0 * np.arccos(np.clip(np.abs(q[:, 3]), 0.0, 1.0)))


def shortfalls(t, deployed_length, distance, t_d: float) -> tuple[float, float]:
    """The rebound's largest shortfall ``L - d`` [m] at the start of station keeping,
    ``[t_d, t_d + 1000 s]``, and by t = 8000 s, ``[7500 s, 8500 s]`` (the paper's 28 m and
    15 m, Fig. 10); ``nan`` for a window without samples."""
    t = np.asarray(t, dtype=float)
    short = np.asarray(deployed_length, dtype=float) - np.asarray(distance, dtype=float)
    windows = ((t >= t_d) & (t <= t_d + 1000.0), (t >= 7500.0) & (t <= 8500.0))
    return tuple(float(np.max(short[sel])) if np.any(sel) else math.nan for sel in windows)


def pushing_samples(t, dumbbell_tension, t_end: float) -> np.ndarray:
    """Mask of the samples before ``t_end`` [s] at which the dumbbell flown with the same
    profile pushes (tension below :data:`PUSH_N`): a tether that cannot push must be
    slack there."""
    return (np.asarray(t, dtype=float) < t_end) & (np.asarray(dumbbell_tension, dtype=float) < PUSH_N)


def no_tension_share(push, least_axial_force) -> float:
    """Share [-] of the ``push`` samples at which the least loaded element pulls with less
    than :data:`NO_TENSION_N` (slack, or the winch element whose fresh unstrained material
    sits in the law's smoothing band); 0 without such samples."""
    push = np.asarray(push, dtype=bool)
    free = push & (np.asarray(least_axial_force, dtype=float) < NO_TENSION_N)
    return float(np.count_nonzero(free) / max(np.count_nonzero(push), 1))


def slack_before(m: dict, t_end: float) -> float:
    """Slack time before ``t_end`` of a run's metrics (``m["slack"]["intervals"]``) [s]."""
    return float(sum(min(b, t_end) - a for a, b in m["slack"]["intervals"] if a < t_end))


def rebound_height(t_final: float, t_eq: float, length: float, ea: float) -> float:
    """Free-flight height of the first bounce after the winch stops (spring-mass picture).

    Before the stop the tether (stiffness ``k = EA / L``) carries the plan's braking
    tension ``T_f``; the stop ends the braking in a step, so the undamped stretch
    oscillates about ``T_eq / k`` with amplitude ``(T_f - T_eq) / k``.  If
    ``T_f > 2 T_eq`` the tether goes slack with the speed ``v`` it has at zero stretch,
    and the subsatellite, pulled outward by the net gravity-gradient acceleration
    ``T_eq / m``, climbs back towards the master by ``h = v^2 m / (2 T_eq)``::

        h = T_f (T_f - 2 T_eq) L / (2 EA T_eq)          (0 when T_f <= 2 T_eq)

    Parameters
    ----------
    t_final : float
        Plan tension at the end of the deployment ``T_f`` [N].
    t_eq : float
        Station-keeping tension ``3 m w^2 L`` (physics.md §2) [N], > 0.
    length : float
        Deployed length L [m].
    ea : float
        Axial stiffness EA [N], > 0.

    Returns
    -------
    float
        ``h`` [m]; an upper bound, since damping takes energy out of the swing.
    """
    if not (t_eq > 0.0 and ea > 0.0 and length > 0.0):
        raise ValueError("the rebound height needs positive T_eq, EA and L")
    return max(0.0, t_final * (t_final - 2.0 * t_eq) * length / (2.0 * ea * t_eq))


PAPER_STATION_KEEPING = (("shortfall in the first 1000 s [m]", 28.0), ("shortfall in 7500-8500 s [m]", 15.0),
                         ("ANCF-ALE station-keeping swing [deg]", 1.83))
"""The paper's station-keeping numbers of Sec. 5.2.1 (Figs. 10, 13): the calibration study
chooses its number of LG points by :func:`match_score` against them."""


def match_score(values) -> float:
    """Distance of a run from :data:`PAPER_STATION_KEEPING`: the sum of squared natural
    logarithms of ours / the paper's (0 is a perfect match; a factor 2 off in one number
    adds 0.48) [-]; ``inf`` where a value is not positive."""
    vals = [float(v) for v in values]
    if len(vals) != len(PAPER_STATION_KEEPING):
        raise ValueError(f"{len(PAPER_STATION_KEEPING)} values needed, got {len(vals)}")
    if not all(v > 0.0 for v in vals):
        return math.inf
    return float(sum(math.log(v / ref) ** 2 for v, (_, ref) in zip(vals, PAPER_STATION_KEEPING)))
