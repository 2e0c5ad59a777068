"""Offline mission runner: the ROS graph's lockstep sequence without ROS.

:func:`run` steps a :class:`~tss_dynamics.interface.TetherModel` one winch control
period ``[k P, (k + 1) P)`` at a time with the command of that period
(:class:`~tss_dynamics.winch.WinchController`: law, feed-forward acceleration,
limiter), exactly as the winch-controller and dynamics nodes do in lockstep.  State
snapshots go to a callback at ``scenario.output.rate_hz`` of simulation time (t = 0
included, and the final time); an output time inside a control period splits that
period's advance there (same command, velocity continued), which never happens when the
output interval is a multiple of ``P`` (the shipped scenarios).

The run's figures (peak tension, slack events) are sampled at every control-period
boundary, not only at the output rate, from the model's cheap
:meth:`~tss_dynamics.interface.TetherModel.probe`, or, for a model that keeps them at
the end of every advance itself (:meth:`tss_dynamics.ancf.AncfModel.watch`), from its
figures; full snapshots are taken only at the output times.  A
:class:`~tss_dynamics.interface.SolverFailure` ends the run cleanly: the summary
carries the message and everything up to the last good state has been emitted.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field

from tss_dynamics.deployment import make_law
from tss_dynamics.feedback import make_controller
from tss_dynamics.horizon import (command_horizon_s, horizon_index, horizon_periods_of, period_count,
                                  periods_per_horizon)
from tss_dynamics.interface import SolverFailure, probe_of
from tss_dynamics.models import make_model

LOG = logging.getLogger(__name__)

_TIME_TOL = 1e-9
"""Times closer than this fraction of the control period are the same instant."""
PROGRESS_INTERVAL_S = 0.5
"""Least wall time between two progress reports [s]."""
_clock = time.monotonic
"""Wall clock of the progress throttle (replaceable in tests)."""


@dataclass
class RunSummary:
    """Outcome of :func:`run`.

    Attributes
    ----------
    scenario, model : str
        Names.
    success : bool
        False when a :class:`SolverFailure` ended the run early.
    message : str
        The failure message ('' on success).
    start_time, end_time : float
        Simulation time at the start and the requested end [s].
    final_time : float
        Simulation time reached [s].
    final_length : float
        Deployed length at ``final_time`` [m].
    final_distance : float
        Distance between the satellites at ``final_time`` [m].
    peak_tension : float
        Largest axial force sampled at the control-period boundaries [N].
    peak_tension_time : float
        When it occurred [s].
    slack_events : int
        Number of taut -> slack transitions (``slack_elements`` going from 0 to > 0).
    steps : int
        Control periods advanced (= commands applied).
    snapshots : int
        Snapshots emitted.
    rejected_commands : int
        Commands refused by the limiter (never applied).
    wall_time_s : float
        Wall-clock duration of the run [s].
    model_wall_s : float
        Wall-clock time spent in the model's ``advance`` [s]: ``wall_time_s`` over it is
        what the run's outputs and commands add to the model, measured in the same run.
    """

    scenario: str
    model: str
    success: bool = True
    message: str = ""
    start_time: float = 0.0
    end_time: float = 0.0
    final_time: float = 0.0
    final_length: float = math.nan
    final_distance: float = math.nan
    peak_tension: float = -math.inf
    peak_tension_time: float = math.nan
    slack_events: int = 0
    steps: int = 0
    snapshots: int = 0
    rejected_commands: int = 0
    wall_time_s: float = 0.0
    model_wall_s: float = 0.0
    rejections: list = field(default_factory=list)
    """The refused :class:`~tss_dynamics.winch.WinchCommand` objects (first 100)."""
    controller_events: list = field(default_factory=list)
    """``(t, mode, reason)`` of the feedback controller's switches (``winch.mode: feedback``)."""

    @property
    def wall_time(self) -> float:
        """Alias of :attr:`wall_time_s` [s]."""
        return self.wall_time_s

    @property
    def failure(self) -> str:
        """The failure message, '' on success (alias of :attr:`message`)."""
        return "" if self.success else self.message


class _Throttle:
    def __init__(self, callback, interval):
        self.callback, self.interval = callback, interval
        self.last = _clock()

    def due(self) -> bool:
        """Whether a report now would be shown (so its text is worth formatting)."""
        return self.callback is not None and _clock() - self.last >= self.interval

    def __call__(self, fraction, text, force=False):
        if self.callback is None:
            return
        now = _clock()
        if force or now - self.last >= self.interval:
            self.last = now
            self.callback(fraction, text)


def _horizon_commands(controller, k: int, periods: int, t_final: float, summary, on_reject) -> dict:
    """The commands of periods ``k ..`` to the end of k's horizon (``periods`` per horizon,
    :mod:`tss_dynamics.horizon`) or of the run, computed in order as the winch node
    streams them; refusals are counted and reported here."""
    n_periods = period_count(t_final, controller.period)
    end = horizon_periods_of(horizon_index(k, periods), periods, n_periods).stop
    out, stop = {}, max(end, k + 1)
    for kk, cmd in zip(range(k, stop), controller.horizon(k, stop, t_final)):
        if not cmd.accepted:
            summary.rejected_commands += 1
            if len(summary.rejections) < 100:
                summary.rejections.append(cmd)
            if on_reject is not None:
                on_reject(cmd)
        out[kk] = cmd
    return out


class _Outputs:
    """The run's output instants (every ``out_dt`` of simulation time, on the output
    grid) and the summary figures sampled at each, and at each period's end."""

    def __init__(self, model, summary, out_dt: float, tol: float, controller, on_snapshot,
                 replanner, on_replan=None):
        self.model, self.summary, self.out_dt, self.tol = model, summary, out_dt, tol
        self.controller, self.on_snapshot, self.replanner = controller, on_snapshot, replanner
        self.on_replan = on_replan
        self.observe = getattr(controller, "observe_snapshot", None)
        self.slack = None
        self.j = int(math.floor(model.t / out_dt + _TIME_TOL)) + 1  # next output index
        # a model that keeps the figures itself at every advance end (AncfModel.watch)
        # needs no probe per period; the others are probed
        self.watch = model.watch() if callable(getattr(model, "watch", None)) else None

    def sample(self, probe) -> None:
        """Peak tension, slack onsets and the final state from one probe."""
        s = self.summary
        if probe.tension > s.peak_tension:
            s.peak_tension, s.peak_tension_time = probe.tension, probe.t
        slack = probe.slack_elements > 0
        if self.slack is False and slack:
            s.slack_events += 1
        self.slack = slack
        s.final_time = probe.t
        s.final_length, s.final_distance = probe.deployed_length, probe.distance

    def emit(self) -> None:
        """A snapshot at the model's time: sampled, shown to a feedback controller (the
        state the graph's winch node gets on /tss/tether/state; a re-plan it asks for
        is answered before the next command), then handed on."""
        snap = self.model.snapshot()
        if self.watch is None:
            self.sample(probe_of(snap))
        else:
            s = self.summary
            s.final_time, s.final_length, s.final_distance = snap.t, snap.deployed_length, snap.distance
        self.summary.snapshots += 1
        if self.observe is not None:
            self.observe(snap)
            request = self.controller.replan_request
            if request is not None:
                answer = (self.replanner(request) if self.replanner is not None
                          else (None, "no planner in this run"))
                self.controller.replan_answer(*answer)
                if self.on_replan is not None and self.controller.events[-1][1] == "replanned":
                    self.on_replan(request[0], self.controller.law)
        if self.on_snapshot is not None:
            self.on_snapshot(snap)

    def advance(self, t: float, cmd) -> None:
        """The model to ``t`` under ``cmd``, its wall time counted in ``model_wall_s``."""
        t0 = time.perf_counter()
        self.model.advance(t, cmd.velocity_at(self.model.t), cmd.acceleration)
        self.summary.model_wall_s += time.perf_counter() - t0

    def fly_period(self, cmd, t1: float, is_last: bool) -> None:
        """Advance the model to ``t1`` under ``cmd``, stopping at each output instant
        inside the period; the period's end is emitted when it is an output instant or
        the run's end, and otherwise only sampled."""
        model, tol = self.model, self.tol
        while self.j * self.out_dt < t1 - tol:
            t_out = self.j * self.out_dt
            if t_out > model.t + tol:
                self.advance(t_out, cmd)
                self.emit()
            self.j += 1
        self.advance(t1, cmd)
        on_output = abs(self.j * self.out_dt - t1) <= tol
        if on_output:
            self.j += 1
        if on_output or is_last:
            self.emit()
        elif self.watch is None:
            self.sample(model.probe())

    def finish(self) -> None:
        """The watched figures into the summary (the state of the last advance's end
        where it is later than the last snapshot: after a failure)."""
        w, s = self.watch, self.summary
        if w is None:
            return
        s.peak_tension, s.peak_tension_time, s.slack_events = float(w[0]), float(w[1]), int(w[3])
        if w[4] > s.final_time:
            s.final_time, s.final_length, s.final_distance = float(w[4]), float(w[5]), float(w[6])


def _set_up(scenario, model, law, end_time):
    """The model, the winch controller and the end time of :func:`run` (its defaults for
    ``model``, ``law`` and ``end_time``); ValueError on an end time not after the model's."""
    t_final = float(scenario.end_time_s if end_time is None else end_time)
    law = make_law(scenario) if law is None else law
    controller = make_controller(law, scenario)
    if model is None:
        model = make_model(scenario, initial_velocity=float(law.velocity(0.0)),
                           initial_acceleration=float(law.acceleration(0.0)))
    if not (math.isfinite(t_final) and t_final > float(model.t)):
        raise ValueError(f"end time {t_final!r} s must be finite and after the model's time "
                         f"{float(model.t)} s")
    return model, controller, t_final


def run(scenario, model=None, on_snapshot=None, on_command=None, progress=None, end_time=None,
        on_reject=None, law=None, on_horizon=None, replanner=None, on_replan=None) -> RunSummary:
    """Simulate ``scenario`` from the model's current time to ``end_time``.

    Parameters
    ----------
    scenario : Scenario
    model : TetherModel, optional
        Default: :func:`~tss_dynamics.models.make_model` of ``scenario.model``, given
        the law's velocity at t = 0 as ``initial_velocity``.
    on_snapshot : callable(Snapshot), optional
        Called at every output time.
    on_command : callable(t, velocity, acceleration), optional
        Called for every applied command before the model is advanced with it
        [s, m/s, m/s^2].
    progress : callable(fraction, text), optional
        Called at most every :data:`PROGRESS_INTERVAL_S` of wall time, and once at the end.
    end_time : float, optional
        Final simulation time [s]; default ``scenario.end_time_s``.
    on_reject : callable(WinchCommand), optional
        Called for every command the limiter refuses (also logged as a warning).
    on_horizon : callable(list of WinchCommand), optional
        Called with the commands of each horizon (``winch.horizon_s`` of periods,
        :mod:`tss_dynamics.horizon`) before the first of them is applied, as the winch
        node streams them.
    law : DeploymentLaw, optional
        Default :func:`~tss_dynamics.deployment.make_law` (which refuses
        ``deployment.kind: plan``: pass :func:`tss_bringup.planning.make_law`'s law).
        The controller is :func:`~tss_dynamics.feedback.make_controller`'s: with
        ``winch.mode: feedback`` it sees every emitted snapshot (the state the graph's
        winch node receives on ``/tss/tether/state``).
    replanner : callable(request) -> (law or None, str), optional
        Answers the feedback controller's re-plan request ``(t, L, L', theta, theta')``
        (``winch.feedback.replan_threshold_rad``) with a new plan from that state, or
        None and the reason (:func:`tss_bringup.planning.replanner`); asked right after
        the state that raised it, before the next command, as the winch node does.
        Without one a request is answered "no planner" (kept in the events).
    on_replan : callable(t, law), optional
        Called when the controller starts tracking a re-plan: the request time [s] and
        the new law (``./tss simulate`` records it on ``/tss/plan``).

    Returns
    -------
    RunSummary

    Raises
    ------
    ValueError
        On a bad end time; model construction and law errors propagate.
    """
    wall0 = time.perf_counter()
    model, controller, t_final = _set_up(scenario, model, law, end_time)
    t_start = float(model.t)
    period = controller.period
    tol = _TIME_TOL * period
    summary = RunSummary(scenario=scenario.name, model=model.name, start_time=t_start,
                         end_time=t_final)
    report = _Throttle(progress, PROGRESS_INTERVAL_S)
    outputs = _Outputs(model, summary, 1.0 / scenario.output.rate_hz, tol, controller,
                       on_snapshot, replanner, on_replan)
    horizon = periods_per_horizon(command_horizon_s(scenario.winch), period)
    ahead = {}
    outputs.emit()
    k = controller.period_index(t_start)
    try:
        while model.t < t_final - tol:
            t0 = max(k * period, model.t)
            t1 = min((k + 1) * period, t_final)
            if t1 - t0 <= tol:
                k += 1
                continue
            if k not in ahead:
                ahead = _horizon_commands(controller, k, horizon, t_final, summary, on_reject)
                if on_horizon is not None:
                    on_horizon(list(ahead.values()))
            cmd = ahead.pop(k)
            if on_command is not None:
                on_command(cmd.t, cmd.velocity, cmd.acceleration)
            outputs.fly_period(cmd, t1, is_last=t1 >= t_final - tol)
            summary.steps += 1
            if report.due():
                report((model.t - t_start) / (t_final - t_start),
                       f"t = {model.t:.1f} / {t_final:.1f} s, L = {summary.final_length:.3f} m")
            k += 1
    except SolverFailure as exc:
        summary.success = False
        summary.message = str(exc)
        LOG.error("run of %s ended at t = %.6g s: %s", scenario.name, model.t, exc)
    outputs.finish()
    summary.controller_events = list(getattr(controller, "events", []))
    summary.wall_time_s = time.perf_counter() - wall0
    report((summary.final_time - t_start) / (t_final - t_start),
           ("done" if summary.success else "failed") + f" at t = {summary.final_time:.1f} s",
           force=True)
    return summary
