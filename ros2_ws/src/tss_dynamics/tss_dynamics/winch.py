"""The winch command logic shared by the runner and the ROS nodes (winch and dynamics):
a deployment law (:mod:`tss_dynamics.deployment`) becomes one command per control period.

The winch turns a law into one command per control period ``[k P, (k + 1) P)``
(:class:`WinchController`): the velocity ``v(k P)`` and the feed-forward acceleration
``(v((k + 1) P) - v(k P)) / P`` (the secant, so that the commanded velocity is
continuous and meets the law at every period boundary).  Every command passes the
:class:`WinchLimiter`, which refuses non-finite values and values outside
``scenario.winch``; a refused command is never applied, the winch keeps the velocity it
had reached (zero acceleration) and the reason is reported.
"""

from __future__ import annotations

import logging
import math
from typing import NamedTuple

import numpy as np

from tss_dynamics.deployment import DeploymentLaw, make_law

LOG = logging.getLogger(__name__)


class WinchCommand(NamedTuple):
    """One command of the winch, valid over ``[t, t + duration)`` (immutable; a named
    tuple, which builds in a seventh of a frozen dataclass's time: a run makes 100 000).

    Attributes
    ----------
    t : float
        Start of the control period [s].
    duration : float
        Length of the period [s].
    velocity : float
        Applied pay-out velocity at ``t`` [m/s].
    acceleration : float
        Applied feed-forward acceleration [m/s^2]; the velocity is
        ``velocity + acceleration (t' - t)`` during the period.
    requested_velocity, requested_acceleration : float
        What was asked for [m/s], [m/s^2].
    accepted : bool
        False when the limiter refused the request and the hold command was applied.
    reason : str
        Why it was refused ('' when accepted).
    """

    t: float
    duration: float
    velocity: float
    acceleration: float
    requested_velocity: float
    requested_acceleration: float
    accepted: bool = True
    reason: str = ""

    def velocity_at(self, t: float) -> float:
        """Velocity of this command at time ``t`` [m/s]."""
        return self.velocity + self.acceleration * (t - self.t)

    @property
    def end_velocity(self) -> float:
        """Velocity at the end of the period [m/s]."""
        return self.velocity + self.acceleration * self.duration


class WinchLimiter:
    """Refuses unsafe winch commands and holds the previous state instead.

    Parameters
    ----------
    winch : WinchSettings
        ``velocity_min_m_s`` .. ``velocity_max_m_s`` bound the velocity at both ends of
        a period, ``acceleration_max_m_s2`` bounds ``|acceleration|``.
    velocity : float
        Winch velocity before the first command [m/s] (held if the first is refused);
        one outside the limits (or not finite) is replaced by the limit-respecting
        velocity nearest to rest, so that no hold ever breaks a limit.
    """

    def __init__(self, winch, velocity: float = 0.0):
        if winch.velocity_min_m_s > winch.velocity_max_m_s:
            raise ValueError(f"winch.velocity_min_m_s = {winch.velocity_min_m_s} exceeds "
                             f"winch.velocity_max_m_s = {winch.velocity_max_m_s}")
        self.winch = winch
        self._velocity = float(velocity)
        if self.check(self._velocity, 0.0):
            self._velocity = min(max(0.0, winch.velocity_min_m_s), winch.velocity_max_m_s)
        self.last: WinchCommand | None = None
        """The last applied command."""
        self.rejected = 0
        """Number of refused commands."""

    def check(self, velocity: float, acceleration: float, duration: float = 0.0) -> str:
        """Why a command is unacceptable, or ``''`` if it is acceptable.

        Parameters
        ----------
        velocity : float
            Velocity at the start of the period [m/s].
        acceleration : float
            Feed-forward acceleration [m/s^2].
        duration : float
            Period length [s]; the velocity at its end is checked too.

        Returns
        -------
        str
        """
        w = self.winch
        if not (isinstance(velocity, (int, float, np.floating)) and math.isfinite(velocity)):
            return f"velocity {velocity!r} is not a finite number"
        if not (isinstance(acceleration, (int, float, np.floating)) and math.isfinite(acceleration)):
            return f"acceleration {acceleration!r} is not a finite number"
        if abs(acceleration) > w.acceleration_max_m_s2:
            return (f"acceleration {acceleration:.6g} m/s^2 exceeds winch.acceleration_max_m_s2 "
                    f"= {w.acceleration_max_m_s2:g} m/s^2")
        for label, v in (("velocity", velocity), ("end-of-period velocity",
                                                  velocity + acceleration * duration)):
            if v > w.velocity_max_m_s:
                return (f"{label} {v:.6g} m/s exceeds winch.velocity_max_m_s = "
                        f"{w.velocity_max_m_s:g} m/s")
            if v < w.velocity_min_m_s:
                return (f"{label} {v:.6g} m/s is below winch.velocity_min_m_s = "
                        f"{w.velocity_min_m_s:g} m/s")
        return ""

    def hold_velocity(self, t: float) -> float:
        """Velocity the winch holds at ``t`` after a refusal [m/s]: the velocity the last
        applied command had reached (its end-of-period velocity), else the initial one."""
        if self.last is None:
            return self._velocity
        return self.last.velocity_at(min(t, self.last.t + self.last.duration))

    def submit(self, t: float, velocity, acceleration, duration: float) -> WinchCommand:
        """Check a command and return what is applied over ``[t, t + duration)``.

        Parameters
        ----------
        t : float
            Start of the period [s].
        velocity, acceleration : float
            Requested command [m/s], [m/s^2].
        duration : float
            Period length [s].

        Returns
        -------
        WinchCommand
            The request itself when acceptable, else ``(hold_velocity(t), 0)`` with
            ``accepted = False`` and the reason.
        """
        reason = self.check(velocity, acceleration, duration)
        if reason:
            self.rejected += 1
            cmd = WinchCommand(float(t), float(duration), self.hold_velocity(t), 0.0,
                               velocity, acceleration, False, reason)
            LOG.warning("winch command at t = %.6g s refused (%s); holding %.6g m/s",
                        t, reason, cmd.velocity)
        else:
            cmd = WinchCommand(float(t), float(duration), float(velocity), float(acceleration),
                               float(velocity), float(acceleration))
        self.last = cmd
        return cmd

    def accepts(self, velocities, accelerations, duration: float = 0.0) -> np.ndarray:
        """:meth:`check`'s verdicts on arrays of commands, True where acceptable: the same
        comparisons in the same float64 arithmetic (``v + a duration`` at the end).

        Parameters
        ----------
        velocities, accelerations : array_like of float
            Requested velocities [m/s] and feed-forward accelerations [m/s^2].
        duration : float
            Period length [s].
        """
        w = self.winch
        v, a = np.asarray(velocities, dtype=float), np.asarray(accelerations, dtype=float)
        with np.errstate(invalid="ignore", over="ignore"):
            end = v + a * float(duration)
            return (np.isfinite(v) & np.isfinite(a) & (np.abs(a) <= w.acceleration_max_m_s2)
                    & (v >= w.velocity_min_m_s) & (v <= w.velocity_max_m_s)
                    & (end >= w.velocity_min_m_s) & (end <= w.velocity_max_m_s))

    def submit_horizon(self, t_last: float, velocities, accelerations, duration: float) -> bool:
        """Accept a whole horizon at once if :meth:`accepts` accepts every command
        ``(velocities[i], accelerations[i])`` of its periods of ``duration`` [s]; its last
        command then becomes :attr:`last`, as :meth:`submit` of each in turn would leave
        it.  False, with nothing changed, otherwise: the caller then submits period by
        period (refusals are reported there).

        Parameters
        ----------
        t_last : float
            Start of the horizon's last period [s].
        velocities, accelerations : sequence of float
            Requested velocities [m/s] and feed-forward accelerations [m/s^2].
        duration : float
            Period length [s].
        """
        v, a, d = list(velocities), list(accelerations), float(duration)
        if not v or len(a) != len(v) or not self.accepts(v, a, d).all():
            return False
        self.last = WinchCommand(float(t_last), d, float(v[-1]), float(a[-1]), float(v[-1]), float(a[-1]))
        return True


LAW_BLOCK = 2048
"""Control periods whose commands :meth:`WinchController.horizon` evaluates and checks at once."""


class WinchController:
    """Commands of a deployment law, one per control period, through a :class:`WinchLimiter`.

    Parameters
    ----------
    law : DeploymentLaw
    winch : WinchSettings
        ``control_period_s`` and the limits.
    """

    def __init__(self, law: DeploymentLaw, winch):
        self.law = law
        self.period = float(winch.control_period_s)
        self.limiter = WinchLimiter(winch, velocity=float(law.velocity(0.0)))
        self._block = None   # the block of periods of _block_of: (law, first period, lists)

    @classmethod
    def from_scenario(cls, scenario) -> "WinchController":
        """Controller of ``scenario.deployment`` (not ``kind: plan``) and ``scenario.winch``."""
        return cls(make_law(scenario), scenario.winch)

    def period_index(self, t: float) -> int:
        """Index k of the control period containing ``t`` [s] (round-off tolerant)."""
        return int(math.floor(t / self.period + 1e-9))

    def requested(self, k: int) -> tuple[float, float]:
        """Velocity ``v(k P)`` and secant acceleration ``(v((k+1) P) - v(k P)) / P`` of period k."""
        t0, t1 = k * self.period, (k + 1) * self.period
        v0 = float(self.law.velocity(t0))
        v1 = float(self.law.velocity(t1))
        return v0, (v1 - v0) / self.period

    def command(self, k: int, end_time: float | None = None) -> WinchCommand:
        """The applied command of period ``k`` (shortened to end at ``end_time``)."""
        t0 = k * self.period
        duration = self.period if end_time is None else min(self.period, end_time - t0)
        v, a = self.requested(k)
        return self.limiter.submit(t0, v, a, duration)

    def _block_of(self, k0: int, k1: int) -> tuple:
        """``(first period, t, v, a, refused)`` of a block of at least :data:`LAW_BLOCK`
        periods holding ``k0 .. k1 - 1``: per period its start ``k P`` [s], the law's
        velocity there [m/s], the secant acceleration [m/s^2] (lists), and the number
        of full-length periods :meth:`WinchLimiter.accepts` refuses before it (one more
        entry).  Evaluated in one law call per block (numpy on a horizon of ten points
        costs more than ten scalar calls); a new :attr:`law` starts afresh."""
        blk = self._block
        if blk is None or blk[0] is not self.law or not (blk[1] <= k0 and k1 <= blk[1] + len(blk[2])):
            start = (k0 // LAW_BLOCK) * LAW_BLOCK
            t = np.arange(start, max(k1, start + LAW_BLOCK) + 1, dtype=float) * self.period
            v = np.asarray(self.law.velocity(t), dtype=float)
            a = (v[1:] - v[:-1]) / self.period
            refused = np.concatenate([[0], np.cumsum(~self.limiter.accepts(v[:-1], a, self.period))])
            blk = self._block = (self.law, start, t[:-1].tolist(), v[:-1].tolist(), a.tolist(),
                                 refused.tolist())
        return blk[1:]

    def horizon(self, k0: int, k1: int, end_time: float | None = None) -> list[WinchCommand]:
        """The applied commands of periods ``k0 .. k1 - 1``: what :meth:`command` of each
        in turn returns (the same floats, refusals and :attr:`WinchLimiter.last`), with
        the law evaluated and the limits checked a block of periods at a time
        (:meth:`_block_of`).  A horizon with a refusal, and any period shortened by
        ``end_time``, goes through :meth:`command` period by period (which reports the
        refusals)."""
        if k1 <= k0:
            return []
        p = self.period
        start, t, v, a, refused = self._block_of(k0, k1)
        i0, i1 = k0 - start, k1 - start
        full = i1
        if end_time is not None and end_time - t[i1 - 1] < p:   # starts increase: the last first
            full = next(i for i in range(i0, i1) if end_time - t[i] < p)
        out = []
        if full > i0 and refused[full] == refused[i0]:
            out = [WinchCommand(t[i], p, v[i], a[i], v[i], a[i]) for i in range(i0, full)]
            self.limiter.last = out[-1]
        else:
            full = i0
        return out + [self.command(k, end_time) for k in range(start + full, k1)]
