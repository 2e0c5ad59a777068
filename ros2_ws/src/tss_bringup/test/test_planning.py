"""The plan -> law resolution of tss_bringup.planning (moved out of the dynamics core)."""

import sys
import types
from types import SimpleNamespace

import numpy as np
import pytest

from tss_bringup import planning
from tss_common.scenario import load_scenario
from tss_dynamics.deployment import ConstantLaw, DeploymentError, ProfileLaw, TableLaw


def fake_planner(monkeypatch, result):
    module = types.ModuleType("tss_planner.planner")
    calls = []

    def plan(scenario):
        calls.append(scenario.name)
        return result

    module.plan = plan
    monkeypatch.setitem(sys.modules, "tss_planner.planner", module)
    return calls


def test_make_law_calls_the_planner_and_reports_failure(monkeypatch):
    # v = 90/600 (1 - cos(2 pi t / 600)) m/s: 0.3 m/s at t = 300 s.
    t = np.arange(0.0, 601.0, 10.0)
    v = 90.0 / 600.0 * (1.0 - np.cos(2 * np.pi * t / 600.0))
    a = 90.0 / 600.0 ** 2 * 2 * np.pi * np.sin(2 * np.pi * t / 600.0)
    good = SimpleNamespace(success=True, message="ok",
                           profile=SimpleNamespace(t=t, velocity=v, acceleration=a, length=t))
    calls = fake_planner(monkeypatch, good)
    law = planning.make_law(load_scenario("default"))
    assert calls == ["default"] and isinstance(law, ProfileLaw)
    assert law.velocity(300.0) == pytest.approx(0.3, rel=1e-9)
    fake_planner(monkeypatch, SimpleNamespace(success=False, message="IPOPT: infeasible",
                                              profile=None))
    with pytest.raises(DeploymentError, match="plan failed: IPOPT: infeasible"):
        planning.make_law(load_scenario("default"))


def test_make_law_leaves_other_kinds_to_the_core(monkeypatch):
    monkeypatch.setitem(sys.modules, "tss_planner.planner", None)  # never imported for these
    assert isinstance(planning.make_law(load_scenario("smoke")), TableLaw)
    assert isinstance(planning.make_law(load_scenario("paper-5.1.1")), ConstantLaw)
