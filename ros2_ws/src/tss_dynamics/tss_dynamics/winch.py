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
from dataclasses import dataclass

import numpy as np

from tss_dynamics.deployment import DeploymentLaw, make_law

LOG = logging.getLogger(__name__)


@dataclass(frozen=True)
class WinchCommand:
    """One command of the winch, valid over ``[t, t + duration)``.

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

    def submit_horizon(self, t_last: float, velocities, accelerations, duration: float) -> bool:
        """Accept a whole horizon at once if :meth:`check` accepts every command
        ``(velocities[i], accelerations[i])`` of its periods of ``duration`` [s] (the same
        comparisons in the same float64 arithmetic, so the same verdicts, in a few passes
        over the sequences); its last command then becomes :attr:`last`, as :meth:`submit`
        of each in turn would leave it.  False, with nothing changed, otherwise: the caller
        then submits period by period (refusals are reported there).

        Parameters
        ----------
        t_last : float
            Start of the horizon's last period [s].
        velocities, accelerations : sequence of float
            Requested velocities [m/s] and feed-forward accelerations [m/s^2].
        duration : float
            Period length [s].
        """
        w = self.winch
        v, a, d = list(velocities), list(accelerations), float(duration)
        if not v or len(a) != len(v) or not (all(map(math.isfinite, v)) and all(map(math.isfinite, a))):
            return False      # (min and max are undefined with a NaN)
        end = [x + y * d for x, y in zip(v, a)]
        if not (max(map(abs, a)) <= w.acceleration_max_m_s2
                and w.velocity_min_m_s <= min(v) and max(v) <= w.velocity_max_m_s
                and w.velocity_min_m_s <= min(end) and max(end) <= w.velocity_max_m_s):
            return False
        self.last = WinchCommand(float(t_last), d, float(v[-1]), float(a[-1]), float(v[-1]), float(a[-1]))
        return True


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

    def horizon(self, k0: int, k1: int, end_time: float | None = None) -> list[WinchCommand]:
        """The applied commands of periods ``k0 .. k1 - 1``: what :meth:`command` of each
        in turn returns (the same floats, refusals and :attr:`WinchLimiter.last`), with
        the law evaluated at the horizon's ``k1 - k0 + 1`` period boundaries in one call
        and the full-length periods checked in one :meth:`WinchLimiter.submit_horizon`.
        A horizon with a refusal, and any period shortened by ``end_time``, goes through
        :meth:`command` period by period (which reports the refusals)."""
        if k1 <= k0:
            return []
        p = self.period
        t = (np.arange(k0, k1 + 1, dtype=float) * p).tolist()
        v = np.asarray(self.law.velocity(np.asarray(t)), dtype=float)
        vel = v[:-1].tolist()
        acc = ((v[1:] - v[:-1]) / p).tolist()
        full = k1 - k0
        if end_time is not None:
            full = next((i for i in range(k1 - k0) if end_time - t[i] < p), k1 - k0)
        out = []
        if full and self.limiter.submit_horizon(t[full - 1], vel[:full], acc[:full], p):
            out = [WinchCommand(tk, p, vk, ak, vk, ak) for tk, vk, ak in zip(t[:full], vel, acc)]
        else:
            full = 0
        return out + [self.command(k, end_time) for k in range(k0 + full, k1)]
