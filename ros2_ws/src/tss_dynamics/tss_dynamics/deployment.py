"""Deployment velocity laws v(t): what the winch is asked to pay out.

A *law* (:class:`DeploymentLaw`) is the pay-out velocity the mission asks for,
``v(t) = -x1_dot`` of physics.md §3 (positive deploys), with its derivative.  It is
built from ``scenario.deployment`` by :func:`make_law`:

``constant``
    ``v = deployment.velocity_m_s``.
``table``
    piecewise linear through the rows ``[t_s, v_m_s]``; the first velocity holds
    before the first row, the last one after the last row.
``profile``
    a planner profile CSV (format: :mod:`tss_common.profile`): velocity by cubic
    Hermite interpolation of the velocity and acceleration columns (so the velocity is
    C1 and the acceleration continuous and equal to the planned L'' at the rows); the
    last velocity holds after the last row (zero for a finished deployment).
``plan``
    is not resolved here: the core does not depend on the planner.  The caller solves
    the plan first (:func:`tss_bringup.planning.make_law`, or
    :func:`tss_bringup.planning.resolve_deployment` which writes a ``profile``) and
    :func:`make_law` raises :class:`DeploymentError` for it.

The winch turns a law into commands, one per control period, in
:mod:`tss_dynamics.winch`.
"""

from __future__ import annotations

import abc
import bisect
import math

import numpy as np

from tss_common.profile import COLUMN_OF, ProfileFormatError, read_profile_table


class DeploymentError(ValueError):
    """A deployment law cannot be built (bad profile file, failed plan, ...)."""


class DeploymentLaw(abc.ABC):
    """Pay-out velocity as a function of time (positive deploys)."""

    kind: str = "abstract"

    @abc.abstractmethod
    def velocity(self, t):
        """Pay-out velocity [m/s] at ``t`` [s] (float or array)."""

    @abc.abstractmethod
    def acceleration(self, t):
        """d velocity / dt [m/s^2] at ``t`` [s] (right derivative at a kink)."""

    @abc.abstractmethod
    def displacement(self, t):
        """Length paid out since t = 0, ``integral_0^t v dt`` [m] (negative ``t``: 0)."""

    @property
    @abc.abstractmethod
    def end_time(self) -> float:
        """Time after which the velocity is constant [s]."""


def _as_array(t):
    tt = np.asarray(t, dtype=float)
    return tt, tt.ndim == 0


def _out(values, scalar):
    return float(values) if scalar else values


class ConstantLaw(DeploymentLaw):
    """``v(t) = v0``.

    Parameters
    ----------
    velocity : float
        [m/s]
    """

    kind = "constant"

    def __init__(self, velocity: float):
        velocity = float(velocity)
        if not math.isfinite(velocity):
            raise DeploymentError(f"deployment velocity must be finite, got {velocity!r}")
        self.v0 = velocity

    def velocity(self, t):
        if isinstance(t, (int, float)):
            return self.v0
        tt, scalar = _as_array(t)
        return _out(np.full(tt.shape, self.v0), scalar)

    def acceleration(self, t):
        tt, scalar = _as_array(t)
        return _out(np.zeros(tt.shape), scalar)

    def displacement(self, t):
        tt, scalar = _as_array(t)
        return _out(self.v0 * np.maximum(tt, 0.0), scalar)

    @property
    def end_time(self) -> float:
        return 0.0


class _PiecewiseLaw(DeploymentLaw):
    """Common part of the table and profile laws: sorted knots, held ends."""

    def __init__(self, times, velocities, source: str):
        t = np.asarray(times, dtype=float)
        v = np.asarray(velocities, dtype=float)
        if t.ndim != 1 or t.size < 1 or v.shape != t.shape:
            raise DeploymentError(f"{source}: needs matching 1-D times and velocities")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
            raise DeploymentError(f"{source}: times and velocities must be finite")
        if np.any(np.diff(t) <= 0.0):
            raise DeploymentError(f"{source}: times must increase strictly")
        self.times, self.velocities, self.source = t, v, source
        self._cum = None

    @property
    def end_time(self) -> float:
        return float(self.times[-1])

    def _segments(self, tt):
        """Segment index (clipped to the interior) and local coordinate of each time."""
        t = self.times
        i = np.clip(np.searchsorted(t, tt, side="right") - 1, 0, max(t.size - 2, 0))
        h = t[i + 1] - t[i] if t.size > 1 else np.ones_like(tt)
        return i, h

    def _segment_integrals(self):
        """Integral of v over each knot interval [m]."""
        raise NotImplementedError

    def _partial(self, i, s, h):
        """Integral of v from knot i to ``t_i + s h`` [m]."""
        raise NotImplementedError

    def _antiderivative(self, tt):
        """``F(t) = integral_{t_0}^{t} v``, with the held end values outside the knots."""
        if self._cum is None:
            self._cum = np.concatenate([[0.0], np.cumsum(self._segment_integrals())])
        t0, t1 = self.times[0], self.times[-1]
        out = np.empty(tt.shape)
        lo, hi = tt <= t0, tt >= t1
        mid = ~(lo | hi)
        out[lo] = self.velocities[0] * (tt[lo] - t0)
        out[hi] = self._cum[-1] + self.velocities[-1] * (tt[hi] - t1)
        if np.any(mid):
            i, h = self._segments(tt[mid])
            out[mid] = self._cum[i] + self._partial(i, (tt[mid] - self.times[i]) / h, h)
        return out

    def displacement(self, t):
        tt, scalar = _as_array(t)
        tt = np.maximum(np.atleast_1d(tt), 0.0)
        out = self._antiderivative(tt) - self._antiderivative(np.zeros(1))[0]
        return float(out[0]) if scalar else out


class TableLaw(_PiecewiseLaw):
    """Piecewise-linear velocity through ``(t_i, v_i)``; end values held outside.

    Parameters
    ----------
    rows : sequence of [t_s, v_m_s]
        Times [s] strictly increasing, velocities [m/s].
    """

    kind = "table"

    def __init__(self, rows):
        rows = np.asarray(rows, dtype=float)
        if rows.ndim != 2 or rows.shape[1] != 2 or rows.shape[0] < 1:
            raise DeploymentError("deployment.table: needs rows [t_s, v_m_s]")
        super().__init__(rows[:, 0], rows[:, 1], "deployment.table")

    def velocity(self, t):
        if isinstance(t, (int, float)):
            return float(np.interp(float(t), self.times, self.velocities))
        tt, scalar = _as_array(t)
        return _out(np.interp(tt, self.times, self.velocities), scalar)

    def acceleration(self, t):
        tt, scalar = _as_array(t)
        tt = np.atleast_1d(tt)
        if self.times.size < 2:
            return 0.0 if scalar else np.zeros(tt.shape)
        slope = np.diff(self.velocities) / np.diff(self.times)
        i, _ = self._segments(tt)
        a = slope[i]
        a[(tt < self.times[0]) | (tt >= self.times[-1])] = 0.0
        return float(a[0]) if scalar else a

    def _segment_integrals(self):
        return 0.5 * np.diff(self.times) * (self.velocities[:-1] + self.velocities[1:])

    def _partial(self, i, s, h):
        v0, v1 = self.velocities[i], self.velocities[i + 1]
        return h * (v0 * s + 0.5 * (v1 - v0) * s * s)


class ProfileLaw(_PiecewiseLaw):
    """Cubic Hermite velocity through planned ``(t_i, v_i, a_i)``; last velocity held.

    On ``[t_i, t_i+1]`` with ``h = t_i+1 - t_i`` and ``s = (t - t_i) / h``:

        v = h00(s) v_i + h h10(s) a_i + h01(s) v_i+1 + h h11(s) a_i+1

    (``h00 = 2s^3 - 3s^2 + 1``, ``h10 = s^3 - 2s^2 + s``, ``h01 = 3s^2 - 2s^3``,
    ``h11 = s^3 - s^2``); the acceleration is its time derivative and equals ``a_i`` at
    the rows.  Before the first row the first velocity holds, after the last row the
    last one, both with zero acceleration.

    Parameters
    ----------
    times, velocities, accelerations : array_like, shape (n,)
        [s], [m/s], [m/s^2]
    metadata : dict, optional
        ``key: value`` pairs of the file header.
    columns : dict, optional
        All columns by their file names (:data:`tss_common.profile.PROFILE_COLUMNS`:
        ``length_m``, ``tension_n``, ``theta_rad``, ...), whether read from a file or a plan.
    source : str
        Where the profile came from, for messages.
    """

    kind = "profile"

    def __init__(self, times, velocities, accelerations, metadata=None, columns=None,
                 source="profile"):
        super().__init__(times, velocities, source)
        a = np.asarray(accelerations, dtype=float)
        if a.shape != self.times.shape or not np.all(np.isfinite(a)):
            raise DeploymentError(f"{source}: accelerations must be finite and match the times")
        self.accelerations = a
        self._times_list = self.times.tolist()
        self._v_list, self._a_list = self.velocities.tolist(), a.tolist()
        self.metadata = dict(metadata or {})
        self.columns = dict(columns or {})

    @classmethod
    def read_csv(cls, path) -> "ProfileLaw":
        """Read a planner profile CSV (format: :mod:`tss_common.profile`; ``t_s``,
        ``velocity_m_s`` and ``acceleration_m_s2`` are required).

        Parameters
        ----------
        path : str or Path

        Returns
        -------
        ProfileLaw

        Raises
        ------
        DeploymentError
            As :func:`tss_common.profile.read_profile_table`, or times that do not increase.
        """
        try:
            metadata, columns = read_profile_table(path, ("t_s", "velocity_m_s", "acceleration_m_s2"))
        except ProfileFormatError as exc:
            raise DeploymentError(str(exc)) from None
        return cls(columns["t_s"], columns["velocity_m_s"], columns["acceleration_m_s2"],
                   metadata=metadata, columns=columns, source=str(path))

    @classmethod
    def from_plan(cls, result) -> "ProfileLaw":
        """Law of a successful :class:`tss_planner.planner.PlanResult`.

        Parameters
        ----------
        result : PlanResult
            ``result.profile`` exposes arrays ``t`` [s], ``velocity`` [m/s],
            ``acceleration`` [m/s^2] (attributes or mapping keys) and optionally
            ``length``, ``tension``, ``theta``, ``theta_dot``; the profile's
            ``metadata`` and ``result.metadata()`` (when present) become
            :attr:`metadata`.

        Raises
        ------
        DeploymentError
            When the plan failed (with the planner's message).
        """
        if not getattr(result, "success", False):
            raise DeploymentError(f"the deployment plan failed: {getattr(result, 'message', '?')}")
        prof = result.profile

        def col(name):
            if isinstance(prof, dict):
                return prof.get(name)
            return getattr(prof, name, None)

        columns = {COLUMN_OF[k]: np.asarray(col(k), dtype=float) for k in COLUMN_OF if col(k) is not None}
        for need in ("t", "velocity", "acceleration"):
            if COLUMN_OF[need] not in columns:
                raise DeploymentError(f"the plan's profile lacks {need!r}")
        metadata = dict(getattr(prof, "metadata", None) or {})
        extra = getattr(result, "metadata", None)
        if callable(extra):
            metadata.update(extra())
        metadata.setdefault("message", getattr(result, "message", ""))
        return cls(columns["t_s"], columns["velocity_m_s"], columns["acceleration_m_s2"],
                   metadata=metadata, columns=columns, source="plan")

    def _hermite(self, tt):
        i, h = self._segments(tt)
        if self.times.size < 2:
            return (np.full(tt.shape, self.velocities[0]), np.zeros(tt.shape))
        s = np.clip((tt - self.times[i]) / h, 0.0, 1.0)
        v0, v1 = self.velocities[i], self.velocities[i + 1]
        a0, a1 = self.accelerations[i], self.accelerations[i + 1]
        s2, s3 = s * s, s * s * s
        v = ((2 * s3 - 3 * s2 + 1) * v0 + h * (s3 - 2 * s2 + s) * a0
             + (3 * s2 - 2 * s3) * v1 + h * (s3 - s2) * a1)
        a = ((6 * s2 - 6 * s) * v0 / h + (3 * s2 - 4 * s + 1) * a0
             + (6 * s - 6 * s2) * v1 / h + (3 * s2 - 2 * s) * a1)
        outside_lo = tt < self.times[0]
        outside_hi = tt >= self.times[-1]
        v[outside_lo] = self.velocities[0]
        v[outside_hi] = self.velocities[-1]
        a[outside_lo | outside_hi] = 0.0
        return v, a

    def _hermite_scalar(self, t: float):
        """Scalar :meth:`_hermite` (the winch asks twice per control period)."""
        times = self.times
        if t < times[0] or times.size < 2:
            return float(self.velocities[0]), 0.0
        if t >= times[-1]:
            return float(self.velocities[-1]), 0.0
        i = bisect.bisect_right(self._times_list, t) - 1
        h = self._times_list[i + 1] - self._times_list[i]
        s = (t - self._times_list[i]) / h
        v0, v1 = self._v_list[i], self._v_list[i + 1]
        a0, a1 = self._a_list[i], self._a_list[i + 1]
        s2, s3 = s * s, s * s * s
        v = ((2 * s3 - 3 * s2 + 1) * v0 + h * (s3 - 2 * s2 + s) * a0
             + (3 * s2 - 2 * s3) * v1 + h * (s3 - s2) * a1)
        a = ((6 * s2 - 6 * s) * v0 / h + (3 * s2 - 4 * s + 1) * a0
             + (6 * s - 6 * s2) * v1 / h + (3 * s2 - 2 * s) * a1)
        return v, a

    def velocity(self, t):
        if isinstance(t, (int, float)):
            return self._hermite_scalar(float(t))[0]
        tt, scalar = _as_array(t)
        v, _ = self._hermite(np.atleast_1d(tt))
        return float(v[0]) if scalar else v

    def acceleration(self, t):
        if isinstance(t, (int, float)):
            return self._hermite_scalar(float(t))[1]
        tt, scalar = _as_array(t)
        _, a = self._hermite(np.atleast_1d(tt))
        return float(a[0]) if scalar else a

    def _segment_integrals(self):
        h = np.diff(self.times)
        v, a = self.velocities, self.accelerations
        return h * (0.5 * (v[:-1] + v[1:]) + h * (a[:-1] - a[1:]) / 12.0)

    def _partial(self, i, s, h):
        v0, v1 = self.velocities[i], self.velocities[i + 1]
        a0, a1 = self.accelerations[i], self.accelerations[i + 1]
        s2, s3, s4 = s * s, s ** 3, s ** 4
        return h * (v0 * (s - s3 + 0.5 * s4) + h * a0 * (0.5 * s2 - 2.0 * s3 / 3.0 + 0.25 * s4)
                    + v1 * (s3 - 0.5 * s4) + h * a1 * (0.25 * s4 - s3 / 3.0))


def make_law(scenario) -> DeploymentLaw:
    """The deployment law of ``scenario.deployment`` (module docstring).

    Parameters
    ----------
    scenario : Scenario

    Returns
    -------
    DeploymentLaw

    Raises
    ------
    DeploymentError
        When the profile cannot be read, or for ``kind: plan`` (module docstring).
    """
    dep = scenario.deployment
    if dep.kind == "constant":
        return ConstantLaw(dep.velocity_m_s)
    if dep.kind == "table":
        return TableLaw(dep.table)
    if dep.kind == "profile":
        return ProfileLaw.read_csv(scenario.resolve_path(dep.profile_file))
    if dep.kind == "plan":
        raise DeploymentError("deployment.kind 'plan' needs the planner, which the dynamics core "
                              "does not import: solve it first (tss_bringup.planning.make_law, "
                              "./tss simulate or ./tss mission; the winch node: source:=planner)")
    raise DeploymentError(f"deployment.kind {dep.kind!r} is unknown")


def initial_pay_out_velocity(scenario) -> float:
    """The pay-out velocity of the scenario's law at t = 0 [m/s]: what the tether's
    initial velocity field starts from (0 for ``kind: plan``, whose law the planner
    makes; a model given one is told its velocity instead)."""
    if scenario.deployment.kind == "plan":
        return 0.0
    return float(make_law(scenario).velocity(0.0))
