"""Turn a scenario's ``plan`` / ``profile`` deployment into a profile file and a message.

Shared by ``./tss simulate`` and the mission runner so that both fly exactly the same
profile: a ``plan`` deployment is solved once, written as a profile CSV, and the
scenario is switched to ``kind: profile`` on that file.

The plan -> law resolution lives here, not in ``tss_dynamics``: this package depends on
both the dynamics core and the planner, while the core depends on neither.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from tss_common import ros
from tss_common.profile import write_profile_csv
from tss_dynamics import convert, deployment


class PlanFailed(RuntimeError):
    """The planner found no verified profile; the message is the planner's sentence."""


def plan_law(scenario) -> deployment.ProfileLaw:
    """Solve ``scenario.planner`` and return the planned law (``deployment.kind: plan``).

    Raises
    ------
    tss_dynamics.deployment.DeploymentError
        When the plan failed (with the planner's message).
    """
    from tss_planner.planner import plan

    return deployment.ProfileLaw.from_plan(plan(scenario))


def replanner(scenario):
    """The feedback controller's re-planner for :func:`tss_dynamics.runner.run`: a plan
    from the requested state ``(t, L, L', theta, theta')`` at mission time t to the
    nominal ``scenario.planner`` end state at its end time ``duration_s``, through
    :func:`tss_planner.planner.plan_request` (what the planner service solves for a
    request with ``from_state``).  Returns ``(ProfileLaw, reason)`` or ``(None, the
    planner's message)``."""
    from tss_planner.planner import plan_request

    def answer(request):
        t, length, velocity, theta, theta_dot = request
        result = plan_request(scenario, initial_length=length,
                              duration=scenario.planner.duration_s - t,
                              initial_velocity=velocity, initial_angle=theta,
                              initial_angle_rate=theta_dot, start_time=t)
        if not result.success:
            return None, f"the planner refused: {result.message}"
        return (deployment.ProfileLaw.from_plan(result),
                f"re-planned from t = {t:.6g} s: cost {result.cost:.6g}, final-state error "
                f"{result.final_state_error_m:.3g} m")

    return answer


def make_law(scenario) -> deployment.DeploymentLaw:
    """:func:`tss_dynamics.deployment.make_law`, with ``kind: plan`` solved by the planner."""
    if scenario.deployment.kind == "plan":
        return plan_law(scenario)
    return deployment.make_law(scenario)


def profile_to_message(profile, objective: str, cost: float, error: float):
    """DeploymentProfile message of a sampled planner profile."""
    return ros.profile_message(0.0, objective, profile.t, profile.length, profile.velocity,
                               profile.acceleration, profile.tension, profile.theta,
                               profile.theta_dot, cost, error)


def resolve_deployment(scenario, csv_path: Path):
    """Return ``(scenario, plan_message)`` with any plan solved and written to ``csv_path``.

    Parameters
    ----------
    scenario : Scenario
    csv_path : Path
        Where a freshly solved plan is written (profile CSV, plus a PNG plot beside it).

    Returns
    -------
    (Scenario, DeploymentProfile or None)
        The scenario to fly (``kind: profile`` when a plan was involved) and the
        profile message for ``/tss/plan``.
    """
    kind = scenario.deployment.kind
    if kind == "plan":
        from tss_planner.planner import plan

        result = plan(scenario)
        if not result.success:
            raise PlanFailed(f"planner: {result.message}")
        csv_path.parent.mkdir(parents=True, exist_ok=True)
        write_profile_csv(csv_path, result)
        flown = dataclasses.replace(scenario.deployment, kind="profile", profile_file=str(csv_path.resolve()))
        scenario = dataclasses.replace(scenario, deployment=flown)
        return scenario, profile_to_message(result.profile, result.objective, result.cost,
                                            result.final_state_error_m)
    if kind == "profile":  # read as the winch node reads it: one rule for the columns
        law = deployment.ProfileLaw.read_csv(scenario.resolve_path(scenario.deployment.profile_file))
        return scenario, convert.law_profile_message(law, scenario.initial.length_m)
    return scenario, None


_PLAN_FIELDS = {"length": "length", "velocity": "velocity", "tension": "tension",
                "theta": "in_plane_angle", "theta_dot": "in_plane_rate"}


def flown_plan(messages) -> dict | None:
    """The plan a run flew, from its ``/tss/plan`` messages in order of publication.

    ``DeploymentProfile.time`` is mission time (a re-plan's starts at its request's
    ``start_time``), so each later message replaces the earlier plan from its first
    sample time on: the result is the first plan up to the first re-plan, then that
    re-plan, and so on.

    Parameters
    ----------
    messages : iterable of DeploymentProfile
        Messages without samples are skipped.

    Returns
    -------
    dict or None
        ``stamp_s`` (of the first plan) [s], ``objective`` (of the last), ``plans`` (how
        many were stitched), ``starts`` (each plan's first sample time [s]) and the
        arrays ``time`` [s], ``length`` [m], ``velocity`` [m/s], ``tension`` [N],
        ``theta`` [rad], ``theta_dot`` [rad/s]; a field some message leaves empty (a
        constant or table law has no tension or angles) is empty.  None without a plan.
    """
    out = None
    for msg in messages:
        t = np.asarray(msg.time, dtype=float)
        if t.size == 0:
            continue
        cols = {k: np.asarray(getattr(msg, f), dtype=float) for k, f in _PLAN_FIELDS.items()}
        if out is None:
            out = {"stamp_s": msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec,
                   "plans": 0, "starts": [], "time": np.empty(0),
                   **{k: np.empty(0) for k in cols}}
        keep = out["time"] < t[0] - 1e-9
        out["time"] = np.concatenate([out["time"][keep], t])
        for k, v in cols.items():
            old = out[k]
            ok = v.size == t.size and old.size == keep.size
            out[k] = np.concatenate([old[keep], v]) if ok else np.empty(0)
        out["objective"] = str(msg.objective)
        out["plans"] += 1
        out["starts"].append(float(t[0]))
    return out
