"""The winch-command horizon protocol: which periods a command message covers, and when
``/clock`` is published (see ``tss_msgs/msg/WinchCommand.msg``).

A horizon is ``H`` consecutive control periods ``[m H, (m + 1) H)`` sent in one
message, ``H`` = :func:`periods_per_horizon` of ``winch.horizon_s`` (1 s of commands by
default: ten periods of 0.1 s, or one of 1 s); the winch controller streams them ahead
of the clock and the dynamics node integrates until its commands run out.  These pure
functions are shared by the winch and dynamics nodes and the offline simulator, so that
the graph and ``./tss simulate`` write the same messages.  No ROS import.
"""

from __future__ import annotations

import math


def periods_per_horizon(horizon_s: float, period: float) -> int:
    """Control periods per horizon: ``horizon_s / period`` rounded, at least one [-].

    Parameters
    ----------
    horizon_s : float
        Simulation time one command message covers [s] (``winch.horizon_s``).
    period : float
        Control period [s].
    """
    return max(1, int(round(horizon_s / period)))


def horizon_index(k: int, periods: int) -> int:
    """Index ``m`` of the horizon holding control period ``k`` (``periods`` = H per horizon)."""
    return k // periods


def horizon_periods_of(m: int, periods: int, n_periods: int) -> range:
    """Control periods of horizon ``m``: ``[m H, min((m + 1) H, n_periods))``."""
    return range(m * periods, min((m + 1) * periods, n_periods))


def period_count(end_time: float, period: float) -> int:
    """Control periods up to ``end_time`` [s] with period ``period`` [s] (the last may be short)."""
    return int(math.ceil(end_time / period - 1e-9))


def unpack(k0: int, velocity: float, acceleration: float, velocities, accelerations) -> list:
    """``[(k, velocity, acceleration), ...]`` of a command message whose stamp is in period ``k0``.

    A single command (``velocities`` empty) covers period ``k0`` only.

    Raises
    ------
    ValueError
        ``velocities`` and ``accelerations`` of different lengths.
    """
    if len(velocities) == 0:
        return [(k0, velocity, acceleration)]
    if len(accelerations) != len(velocities):
        raise ValueError(f"a horizon of {len(velocities)} velocities has {len(accelerations)} accelerations")
    return [(k0 + i, float(v), float(a)) for i, (v, a) in enumerate(zip(velocities, accelerations))]


def clock_due(k: int, periods: int, publish_every: int, n_periods: int) -> bool:
    """Whether ``/clock`` is published at the boundary ``t = k P``: at every horizon start
    (the winch streams from it), at every state publication (every ``publish_every``
    periods) and at the end."""
    return k % periods == 0 or k % publish_every == 0 or k >= n_periods


def command_horizon_s(winch) -> float:
    """Simulation time one command message covers [s]: ``winch.horizon_s``, and in
    ``winch.mode: feedback`` at most one feedback period (``1 / winch.feedback.rate_hz``),
    so that every horizon's commands are computed from the latest measured state.

    Parameters
    ----------
    winch : WinchSettings
        The scenario's ``winch`` section.
    """
    if winch.mode == "feedback":
        return min(winch.horizon_s, 1.0 / winch.feedback.rate_hz)
    return winch.horizon_s
