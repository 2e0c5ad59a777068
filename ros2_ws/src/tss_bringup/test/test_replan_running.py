"""A re-plan from the state of a running simulation (issue 17; tss_dynamics.runner,
dumbbell model) continues the commanded velocity without a jump.  Here, not in the
planner's tests, because it flies the plan with the dynamics, which the planner does
not depend on."""

import numpy as np
import pytest

from tss_common.scenario import load_scenario
from tss_dynamics import runner
from tss_dynamics.deployment import ProfileLaw
from tss_dynamics.models import make_model
from tss_planner.planner import plan, plan_request


@pytest.fixture(scope="module")
def running_mission():
    """The default scenario (improved plan) flown offline by the dumbbell for 1000 s."""
    sc = load_scenario("default", {"model": "dumbbell"})
    law = ProfileLaw.from_plan(plan(sc))     # the plan law, as tss_bringup.planning makes it
    model = make_model(sc, initial_velocity=float(law.velocity(0.0)),
                       initial_acceleration=float(law.acceleration(0.0)))
    summary = runner.run(sc, model=model, law=law, end_time=1000.0)
    assert summary.success, summary.message
    return sc, law, model


def test_a_replan_from_a_running_mission_continues_the_commanded_velocity(running_mission):
    sc, law, model = running_mission
    s = model.state
    t0 = model.t
    assert t0 == pytest.approx(1000.0)
    r = plan_request(sc, initial_length=s["length"], final_length=600.0,
                     duration=3000.0 - t0, initial_velocity=s["length_rate"],
                     initial_angle=s["theta"], initial_angle_rate=s["theta_rate"],
                     start_time=t0)
    assert r.success, r.message
    prof = r.profile
    assert prof.t[0] == pytest.approx(t0) and prof.t[-1] == pytest.approx(3000.0)
    # no jump: the re-plan's first command is the velocity the winch was commanding
    assert prof.velocity[0] == pytest.approx(law.velocity(t0), abs=1e-6)
    assert prof.length[-1] == pytest.approx(600.0, abs=0.1)
    # principle of optimality: from (nearly) the planned state, the optimal remainder is
    # the original plan's tail; the winch's 0.1 s command steps leave a small difference
    tail = law.velocity(prof.t)
    assert np.max(np.abs(prof.velocity - tail)) < 0.02 * np.max(np.abs(tail))
