"""What a mission runner checks before it starts any node and after the run.

Before: the scenario loads and validates (the same loader as ``simulate`` and
``plan``), its deployment law can be built (a profile CSV is read by the same parser
the winch uses), and the bag goes to a new place (never into an existing file or a
non-empty directory).  After: the run succeeded only if every node ended cleanly, no
winch command was refused by the winch or rejected by the dynamics, the dynamics
reached the end time, the bag holds every message published, and the tether reached
the length the profile plans for the end time (not checked for a winch with a velocity
error or delay, ``dispersion.winch``, nor for ``winch.mode: feedback``, whose end state
is judged by what the run is for: docs/closed-loop.md).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from tss_bringup.bagio import read_messages
from tss_common import topics
from tss_common.scenario import load_scenario
from tss_dynamics.deployment import DeploymentError, make_law
from tss_dynamics.models import MISSION_MODELS


class MissionError(RuntimeError):
    """A mission cannot start; the message is one sentence for the user."""


LENGTH_TOLERANCE_M = 0.05
"""Absolute part of the tolerance on the final deployed length [m]."""
LENGTH_TOLERANCE_REL = 1e-3
"""Relative part (of the planned length) of that tolerance."""


def check_new_path(path: Path, what: str) -> None:
    """Refuse an existing file or a non-empty directory at ``path``."""
    if path.is_symlink() or path.exists() and not path.is_dir():
        raise MissionError(f"{what} {path} exists and is not a directory; nothing was started "
                           f"(choose a new --bag)")
    if path.is_dir() and any(path.iterdir()):
        raise MissionError(f"{what} {path} exists and is not empty; nothing was started "
                           f"(choose a new --bag)")


def preflight(scenario_name: str, bag: Path, stats: Path, model: str = ""):
    """Everything that can be checked before a node starts; returns the scenario.

    Raises
    ------
    tss_common.settings.SettingsError
        A bad scenario (one line).
    MissionError
        A deployment that cannot be flown, or a bag path already in use.
    """
    scenario = load_scenario(scenario_name)
    if model and model not in MISSION_MODELS:
        raise MissionError(f"model {model!r} cannot fly a mission: use one of {', '.join(MISSION_MODELS)}")
    if scenario.deployment.kind != "plan":
        try:
            make_law(scenario)
        except DeploymentError as exc:
            raise MissionError(f"scenario {scenario.name}: {exc}") from None
    check_new_path(bag, "bag")
    check_new_path(stats, "statistics directory")
    return scenario


def planned_final_length(scenario, bag: Path, plans: list | None = None) -> float | None:
    """Deployed length [m] the deployment plans for the scenario's end time: from the
    law itself (constant, table, profile), or from the plan recorded on ``/tss/plan``
    (``plans``: those messages in bag order when the caller has read them already)."""
    if scenario.deployment.kind != "plan":
        law = make_law(scenario)
        return float(scenario.initial.length_m + law.displacement(scenario.end_time_s))
    if plans is None:
        plans = [m.msg for m in read_messages(bag, [topics.PLAN])]
    if not plans or not len(plans[-1].length):
        return None
    p = plans[-1]
    return float(np.interp(scenario.end_time_s, np.asarray(p.time), np.asarray(p.length)))


def judge(scenario, summary: dict, node_failure: str) -> str:
    """The reason the run failed, or ``''``: the first problem found, in the order of the
    module docstring."""
    nodes = summary["nodes"]
    dyn, winch, rec = nodes.get("dynamics", {}), nodes.get("winch", {}), nodes.get("recorder", {})
    if node_failure:
        return node_failure
    for name, stats in (("recorder", rec), ("winch", winch), ("dynamics", dyn)):
        if stats.get("failure"):
            return f"{name}: {stats['failure']}"
    if winch.get("refused"):
        return (f"the winch refused {winch['refused']} command(s) of the profile and held instead "
                f"(first at {winch.get('first_refusal', '?')})")
    if dyn.get("rejected_commands"):
        return f"the dynamics rejected {dyn['rejected_commands']} winch command(s)"
    if dyn and dyn.get("t_end", 0.0) < scenario.end_time_s - 1e-6:
        return f"the dynamics stopped at t = {dyn.get('t_end', 0.0):.3f} s before the end time"
    published = {**dyn.get("published", {}), **winch.get("published", {})}
    for topic, n in published.items():
        got = summary["messages"].get(topic, 0)
        if got < n:
            return f"the bag holds {got} of the {n} messages published on {topic}"
    planned = summary.get("planned_final_length_m")
    final = summary["final_length_m"]
    if scenario.dispersion.winch.active or scenario.winch.mode == "feedback":
        planned = None   # a dispersed winch or a correcting one is not expected to end on the plan
    if planned is not None and math.isfinite(planned):
        tol = LENGTH_TOLERANCE_M + LENGTH_TOLERANCE_REL * abs(planned)
        if abs(final - planned) > tol:
            return (f"the tether ended at {final:.3f} m, not at the planned {planned:.3f} m "
                    f"(tolerance {tol:.3f} m)")
    return ""
