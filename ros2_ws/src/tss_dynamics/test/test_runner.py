"""Offline runner: output rate, commands, progress, slack counting, clean failure.

References: the output-rate arithmetic, the deployment law's exact paid-out length
(trapezoid-exact for a table whose kinks fall on period boundaries), scripted fake
models whose tension history and failure time are known, and an unsplit run of the
same scenario for the split-at-output-time path.
"""

import math

import numpy as np
import pytest

from tss_common.scenario import load_scenario
from tss_dynamics import runner
from tss_dynamics.analytic import point_mass_snapshot
from tss_dynamics.ancf import AncfModel
from tss_dynamics.deployment import TableLaw, make_law
from tss_dynamics.interface import SolverFailure, TetherModel
from tss_dynamics.models import make_model, model_class


class FakeModel(TetherModel):
    """Point masses at fixed positions with a scripted tension history T(t)."""

    name = "fake"

    def __init__(self, scenario, tension=lambda t: 1.0, fail_at=math.inf):
        self.scenario, self.tension, self.fail_at = scenario, tension, fail_at
        self._t, self.length, self.velocity = 0.0, scenario.initial.length_m, 0.0
        self.calls = []

    @property
    def t(self):
        return self._t

    def advance(self, t_end, velocity, acceleration=0.0):
        if t_end > self.fail_at + 1e-12:
            raise SolverFailure(f"Newton failed at t = {self.fail_at} s (scripted)")
        dt = t_end - self._t
        self.calls.append((self._t, t_end, velocity, acceleration))
        self.length += velocity * dt + 0.5 * acceleration * dt * dt
        self.velocity = velocity + acceleration * dt
        self._t = t_end

    def snapshot(self):
        r = np.array([0.0, 0.0, self.length])
        return point_mass_snapshot(t=self._t, model=self.name, scenario=self.scenario,
                                   deployed_length=self.length, deployment_velocity=self.velocity,
                                   r=r, v=np.zeros(3), c=np.zeros(3), vc=np.zeros(3),
                                   tension=self.tension(self._t))


def smoke(**over):
    return load_scenario("smoke", over or None)


def test_snapshots_at_the_output_rate_and_the_final_time():
    sc = smoke(model="dumbbell")
    snaps, commands = [], []
    summary = runner.run(sc, on_snapshot=snaps.append,
                         on_command=lambda t, v, a: commands.append((t, v, a)), end_time=20.25)
    times = np.array([s.t for s in snaps])
    expected = np.r_[np.arange(0.0, 20.01, 0.5), 20.25]  # 2 Hz, t = 0 and the final time
    np.testing.assert_allclose(times, expected, atol=1e-9)
    assert summary.success and summary.snapshots == len(snaps) == 42
    assert summary.steps == len(commands) == 203  # 202 full periods + 0.05 s
    law = TableLaw(sc.deployment.table)
    for t, v, a in commands:
        assert v == pytest.approx(law.velocity(t), abs=1e-12)
        assert a == pytest.approx(-0.72 / 250.0, rel=1e-9)
    assert summary.final_time == pytest.approx(20.25)
    assert summary.final_length == pytest.approx(10.0 + law.displacement(20.25), rel=1e-12)


def test_full_smoke_run_with_the_dumbbell_stays_taut_and_reaches_100_m():
    summary = runner.run(smoke(model="dumbbell"))
    assert summary.success and summary.final_time == pytest.approx(300.0)
    assert summary.final_length == pytest.approx(100.0, abs=1e-9)  # 10 m + 0.5 * 0.72 * 250
    assert summary.slack_events == 0
    assert 0.05 < summary.peak_tension < 0.2  # braking 40 kg at 2.9e-3 m/s^2 is 0.115 N


def test_output_times_inside_a_period_split_the_advance():
    sc = smoke(model="dumbbell", output={"rate_hz": 3.0})
    snaps = []
    split = runner.run(sc, on_snapshot=snaps.append, end_time=5.0)
    times = np.array([s.t for s in snaps])
    np.testing.assert_allclose(times, np.arange(16) / 3.0, atol=1e-9)  # 5.0 s is the 16th
    whole_snaps = []
    whole = runner.run(smoke(model="dumbbell"), on_snapshot=whole_snaps.append, end_time=5.0)
    # the same command trajectory: the same final state to integration accuracy
    assert split.steps == whole.steps == 50
    assert split.final_length == pytest.approx(whole.final_length, rel=1e-12)
    a, b = snaps[-1], whole_snaps[-1]
    assert a.in_plane_angle == pytest.approx(b.in_plane_angle, abs=1e-10)
    np.testing.assert_allclose(a.subsatellite.position, b.subsatellite.position, atol=1e-9)


def test_progress_is_throttled(monkeypatch):
    clock = {"t": 0.0}

    def fake_monotonic():
        clock["t"] += 0.01  # every reading: 10 ms of wall time
        return clock["t"]

    monkeypatch.setattr(runner, "_clock", fake_monotonic)
    calls = []
    runner.run(smoke(model="analytic"), progress=lambda f, text: calls.append((f, text, clock["t"])),
               end_time=30.0)
    assert calls[-1][0] == pytest.approx(1.0) and "done" in calls[-1][1]
    walls = np.array([c[2] for c in calls[:-1]])
    assert len(calls) >= 3
    assert np.all(np.diff(walls) >= runner.PROGRESS_INTERVAL_S - 1e-9)  # <= 2 per second
    fractions = [c[0] for c in calls]
    assert fractions == sorted(fractions) and all(0.0 < f <= 1.0 for f in fractions)


def test_solver_failure_ends_the_run_cleanly():
    sc = smoke()
    model = FakeModel(sc, fail_at=4.55)
    snaps = []
    summary = runner.run(sc, model=model, on_snapshot=snaps.append)
    assert not summary.success and "Newton failed at t = 4.55 s" in summary.message
    assert summary.failure == summary.message
    # everything up to the last good state was emitted: 0, 0.5, ..., 4.5 s
    np.testing.assert_allclose([s.t for s in snaps], np.arange(10) * 0.5, atol=1e-9)
    assert summary.final_time == pytest.approx(4.5)
    assert summary.steps == 45


def test_slack_events_and_peak_tension_are_counted_every_period():
    sc = smoke()

    def tension(t):  # taut, slack on [1, 2) and [3.05, 3.15), taut again; peak 2 N at 4.2 s
        if 1.0 <= t < 2.0 or 3.05 <= t < 3.15:
            return 0.0
        return 2.0 if abs(t - 4.2) < 1e-9 else 1.0

    summary = runner.run(sc, model=FakeModel(sc, tension=tension), end_time=6.0)
    assert summary.slack_events == 2  # the second slack spell lies between outputs
    assert summary.peak_tension == 2.0 and summary.peak_tension_time == pytest.approx(4.2)


def test_refused_commands_are_reported_and_never_applied():
    sc = smoke(deployment={"kind": "table", "table": [[0.0, 0.5], [2.0, 0.5], [2.05, 20.0]]},
               winch={"velocity_max_m_s": 5.0})
    model = FakeModel(sc)
    refused = []
    summary = runner.run(sc, model=model, on_reject=refused.append, end_time=3.0)
    assert summary.success and summary.rejected_commands == len(refused) == 10
    assert "exceeds winch" in refused[0].reason and refused[0].t == pytest.approx(2.0)
    applied = [c for c in model.calls if c[0] >= 2.0 - 1e-9]
    assert all(v == pytest.approx(0.5) and a == 0.0 for _, _, v, a in applied)
    assert summary.final_length == pytest.approx(10.0 + 0.5 * 3.0)


def test_make_model_by_name():
    sc = load_scenario("paper-5.1.1-dumbbell-L0-1")
    assert make_model(sc).name == "dumbbell"
    model = make_model(sc, "analytic", initial_velocity=0.2, not_an_option=1)
    assert model.name == "analytic"
    with pytest.raises(ValueError, match="unknown model"):
        make_model(sc, "beads")
    assert model_class("dumbbell").name == "dumbbell"


def test_bad_end_time():
    with pytest.raises(ValueError, match="end time"):
        runner.run(smoke(model="analytic"), end_time=-1.0)


class _Probed(AncfModel):
    """The ANCF-ALE model without its watch: the runner probes it every period."""

    watch = None


def test_watched_figures_equal_the_probed_ones():
    """An ANCF-ALE run's peak tension, its time, slack onsets and final state from the
    model's own watch equal those of the per-period probes, on a run that goes slack."""
    sc = load_scenario("slack-ramp-from-rest", {"end_time_s": 60.0})
    law = make_law(sc)
    runs = [runner.run(sc, model=cls(sc, initial_velocity=law.velocity(0.0)), law=law)
            for cls in (AncfModel, _Probed)]
    keys = ("peak_tension", "peak_tension_time", "slack_events", "final_time", "final_length",
            "final_distance", "steps", "snapshots")
    assert [getattr(runs[0], k) for k in keys] == [getattr(runs[1], k) for k in keys]
    assert runs[0].success and runs[0].slack_events >= 1
