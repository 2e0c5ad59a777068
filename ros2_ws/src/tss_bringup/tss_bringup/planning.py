"""Turn a scenario's ``plan`` / ``profile`` deployment into a profile file and a message.

Shared by ``./tss simulate`` and the mission runner so that both fly exactly the same
profile: a ``plan`` deployment is solved once, written as a profile CSV, and the
scenario is switched to ``kind: profile`` on that file.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from tss_dynamics import convert


class PlanFailed(RuntimeError):
    """The planner found no verified profile; the message is the planner's sentence."""


def profile_to_message(profile, objective: str, cost: float, error: float):
    """DeploymentProfile message of a sampled planner profile."""
    return convert.profile_message(0.0, objective, profile.t, profile.length, profile.velocity,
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
    from tss_planner.profile import write_profile_csv

    kind = scenario.deployment.kind
    if kind == "plan":
        from tss_planner.planner import plan

        result = plan(scenario)
        if not result.success:
            raise PlanFailed(f"planner: {result.message}")
        csv_path.parent.mkdir(parents=True, exist_ok=True)
        write_profile_csv(csv_path, result)
        deployment = dataclasses.replace(scenario.deployment, kind="profile", profile_file=str(csv_path.resolve()))
        scenario = dataclasses.replace(scenario, deployment=deployment)
        return scenario, profile_to_message(result.profile, result.objective, result.cost,
                                            result.final_state_error_m)
    if kind == "profile":  # read as the winch node reads it: one rule for the columns
        from tss_dynamics.deployment import ProfileLaw

        law = ProfileLaw.read_csv(scenario.resolve_path(scenario.deployment.profile_file))
        return scenario, convert.law_profile_message(law, scenario.initial.length_m)
    return scenario, None
