"""Deployment laws and the winch limiter/controller.

References: hand-computed linear interpolation, an analytic smooth profile sampled into
a CSV (its exact velocity, acceleration and integral), ``scipy.integrate.quad`` for the
paid-out length, and the winch limits of the scenario.
"""

import math
import sys
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.integrate import quad

from tss_common.scenario import load_scenario
from tss_dynamics.deployment import ConstantLaw, DeploymentError, ProfileLaw, TableLaw, make_law
from tss_dynamics.winch import WinchController, WinchLimiter


def test_constant_law():
    law = ConstantLaw(0.2)
    assert law.velocity(12.0) == 0.2 and law.acceleration(12.0) == 0.0
    np.testing.assert_allclose(law.velocity(np.array([0.0, 5.0])), [0.2, 0.2])
    assert law.displacement(100.0) == pytest.approx(20.0)
    with pytest.raises(DeploymentError, match="finite"):
        ConstantLaw(float("inf"))


def test_table_interpolation_and_held_ends():
    law = TableLaw([[10.0, 0.0], [20.0, 1.0], [40.0, 0.5]])
    assert law.velocity(5.0) == 0.0          # before the first row: first value
    assert law.velocity(15.0) == pytest.approx(0.5)
    assert law.velocity(30.0) == pytest.approx(0.75)
    assert law.velocity(100.0) == pytest.approx(0.5)  # after the last row: held
    assert law.acceleration(15.0) == pytest.approx(0.1)
    assert law.acceleration(20.0) == pytest.approx(-0.025)  # right derivative at a kink
    assert law.acceleration(50.0) == 0.0 and law.acceleration(0.0) == 0.0
    for t in (3.0, 15.0, 27.0, 40.0, 55.0):
        exact, _ = quad(lambda s: law.velocity(s), 0.0, t, points=[10, 20, 40], limit=200)
        assert law.displacement(t) == pytest.approx(exact, rel=1e-10, abs=1e-12)
    with pytest.raises(DeploymentError, match="increase"):
        TableLaw([[0.0, 1.0], [0.0, 2.0]])


def smooth_profile(t, duration=600.0, length=90.0):
    """L = L0 + length * (s - sin(2 pi s)/(2 pi)), s = t/duration: v = length/duration (1 - cos)."""
    s = np.clip(t / duration, 0.0, 1.0)
    v = length / duration * (1.0 - np.cos(2 * np.pi * s))
    a = length / duration ** 2 * 2 * np.pi * np.sin(2 * np.pi * s)
    disp = length * (s - np.sin(2 * np.pi * s) / (2 * np.pi))
    return disp, v, a


def write_csv(path, times, duration=600.0, extra_meta=""):
    disp, v, a = smooth_profile(times, duration)
    lines = ["# objective: improved", "# cost: 0.125", extra_meta,
             "t_s,length_m,velocity_m_s,acceleration_m_s2,tension_n,theta_rad,theta_dot_rad_s"]
    for t, d, vv, aa in zip(times, disp, v, a):
        lines.append(f"{t:.12g},{10.0 + d:.12g},{vv:.12g},{aa:.12g},0.05,0.1,0.0")
    path.write_text("\n".join(x for x in lines if x) + "\n")
    return path


def test_profile_csv_read_and_hermite_interpolation(tmp_path):
    times = np.arange(0.0, 601.0, 10.0)  # coarse on purpose: 10 s between rows
    law = ProfileLaw.read_csv(write_csv(tmp_path / "p.csv", times))
    assert law.metadata == {"objective": "improved", "cost": "0.125"}
    assert set(law.columns) >= {"t_s", "length_m", "tension_n"}
    tm = np.linspace(0.0, 600.0, 1777)
    _, v, a = smooth_profile(tm)
    # cubic Hermite: error ~ h^4 v''''/384 = 1e4 * 1.5e-10 / 384 ~ 4e-9 m/s
    assert np.abs(law.velocity(tm) - v).max() < 1e-7
    assert np.abs(law.acceleration(tm) - a).max() < 1e-7
    np.testing.assert_allclose(law.velocity(times), smooth_profile(times)[1], atol=1e-11)
    # the scalar path (used by the winch every period) equals the array path
    for t in (-5.0, 0.0, 3.3, 10.0, 333.3, 599.99, 600.0, 700.0):
        assert law.velocity(t) == pytest.approx(law.velocity(np.array([t]))[0], abs=1e-15)
        assert law.acceleration(t) == pytest.approx(law.acceleration(np.array([t]))[0], abs=1e-15)
    # the paid-out length is the integral of the interpolated velocity ...
    exact, _ = quad(lambda s: law.velocity(s), 0.0, 437.0, points=list(times[1:44]), limit=200)
    assert law.displacement(437.0) == pytest.approx(exact, rel=1e-10)
    # ... and agrees with the exact length to the Hermite quadrature error
    # sum h^5 max|v''''| / 720 = 600 s * 1e4 s^4 * 1.8e-9 m/s^5 / 720 ~ 1.5e-5 m
    disp, _, _ = smooth_profile(tm)
    assert np.abs(law.displacement(tm) - disp).max() < 1.5e-5
    # after the last row the last velocity (0: a finished deployment) holds
    assert law.velocity(900.0) == pytest.approx(0.0, abs=1e-11) and law.acceleration(900.0) == 0.0
    assert law.end_time == 600.0


def test_profile_after_last_row_holds_a_non_zero_velocity(tmp_path):
    times = np.arange(0.0, 301.0, 10.0)  # stops mid-deployment at v = 2 * 90 / 600
    law = ProfileLaw.read_csv(write_csv(tmp_path / "half.csv", times))
    assert law.velocity(1000.0) == pytest.approx(0.3)
    assert law.displacement(400.0) == pytest.approx(45.0 + 0.3 * 100.0, rel=1e-6)


@pytest.mark.parametrize("body,match", [
    ("t_s,velocity_m_s\n0,1\n", "acceleration_m_s2"),
    ("t_s,velocity_m_s,acceleration_m_s2\n0,1,0\n1,x,0\n", ":3: not a number"),
    ("t_s,velocity_m_s,acceleration_m_s2\n0,1,0\n0,1,0\n", "increase"),
    ("t_s,velocity_m_s,acceleration_m_s2\n0,1\n", "2 values for 3 columns"),
    ("# only: comments\n", "no header"),
    ("t_s,velocity_m_s,acceleration_m_s2\n", "no rows"),
])
def test_bad_profile_csv(tmp_path, body, match):
    path = tmp_path / "bad.csv"
    path.write_text(body)
    with pytest.raises(DeploymentError, match=match):
        ProfileLaw.read_csv(path)
    with pytest.raises(DeploymentError, match="cannot read"):
        ProfileLaw.read_csv(tmp_path / "missing.csv")


def test_make_law_profile_path_is_relative_to_the_scenario(tmp_path):
    write_csv(tmp_path / "prof.csv", np.arange(0.0, 601.0, 5.0))
    (tmp_path / "mine.yaml").write_text(
        "base: smoke\ndeployment:\n  kind: profile\n  profile_file: prof.csv\n")
    law = make_law(load_scenario(str(tmp_path / "mine.yaml")))
    assert isinstance(law, ProfileLaw)
    assert law.velocity(300.0) == pytest.approx(2 * 90.0 / 600.0, rel=1e-9)
    assert isinstance(make_law(load_scenario("smoke")), TableLaw)
    assert isinstance(make_law(load_scenario("paper-5.1.1")), ConstantLaw)


def test_make_law_refuses_a_plan_without_importing_the_planner(monkeypatch):
    # The core does not depend on tss_planner (the plan is solved by tss_bringup.planning):
    # a plan deployment is one clear error, and the planner is never imported.
    monkeypatch.setitem(sys.modules, "tss_planner", None)
    monkeypatch.setitem(sys.modules, "tss_planner.planner", None)
    with pytest.raises(DeploymentError, match="deployment.kind 'plan' needs the planner"):
        make_law(load_scenario("default"))


def winch(**kw):
    base = dict(control_period_s=0.1, velocity_max_m_s=2.0, velocity_min_m_s=-1.0,
                acceleration_max_m_s2=0.5)
    base.update(kw)
    return SimpleNamespace(**base)


@pytest.mark.parametrize("v,a,match", [
    (float("nan"), 0.0, "velocity nan is not a finite number"),
    (0.1, float("inf"), "acceleration inf is not a finite number"),
    (2.5, 0.0, "exceeds winch.velocity_max_m_s"),
    (-1.5, 0.0, "below winch.velocity_min_m_s"),
    (0.1, 0.6, "exceeds winch.acceleration_max_m_s2"),
    (1.99, 0.4, "end-of-period velocity 2.03 m/s exceeds"),
])
def test_limiter_refuses_and_the_previous_command_holds(v, a, match):
    lim = WinchLimiter(winch(), velocity=0.3)
    first = lim.submit(0.0, 0.5, 0.2, 0.1)
    assert first.accepted and first.reason == "" and first.velocity == 0.5
    assert match in lim.check(v, a, 0.1)
    refused = lim.submit(0.1, v, a, 0.1)
    assert not refused.accepted and match in refused.reason
    # never applied: the winch keeps the velocity the previous command had reached
    assert refused.velocity == pytest.approx(0.5 + 0.2 * 0.1) and refused.acceleration == 0.0
    again = lim.submit(0.2, float("nan"), 0.0, 0.1)
    assert again.velocity == pytest.approx(0.52) and lim.rejected == 2
    assert lim.check(0.5, 0.2, 0.1) == ""


def test_horizon_check_gives_every_command_its_one_by_one_verdict():
    """submit_horizon accepts exactly when check accepts each command of the horizon, at
    the limits themselves, just past them and on non-finite values."""
    w = winch()
    lim = WinchLimiter(w, velocity=0.3)
    edge = [2.0, -1.0, 2.0 + 1e-15, -1.0 - 1e-15, 0.0, 1.95, float("nan"), float("inf"), 0.3]
    accel = [0.5, -0.5, 0.5 + 1e-15, 0.0, 0.49, float("-inf"), 0.0]
    rng = np.random.default_rng(7)
    for _ in range(2000):
        n = int(rng.integers(1, 6))
        v = np.array(rng.choice(edge, n) if rng.random() < 0.5 else rng.uniform(-1.2, 2.2, n))
        a = np.array(rng.choice(accel, n) if rng.random() < 0.5 else rng.uniform(-0.6, 0.6, n))
        one_by_one = all(lim.check(float(x), float(y), 0.1) == "" for x, y in zip(v, a))
        assert lim.submit_horizon(0.0, v, a, 0.1) == one_by_one, (v, a)


def test_the_array_check_gives_each_command_the_verdict_of_check():
    lim = WinchLimiter(winch(), velocity=0.3)
    edge = [2.0, -1.0, 2.0 + 1e-15, -1.0 - 1e-15, 0.0, 1.95, 1.96, float("nan"), float("inf"), -0.97]
    accel = [0.5, -0.5, 0.5 + 1e-15, 0.0, 0.49, -0.3, 0.3, float("-inf"), float("nan")]
    v, a = (np.array(x).ravel() for x in np.meshgrid(edge, accel))
    for d in (0.1, 0.05, 0.0):
        assert lim.accepts(v, a, d).tolist() == [lim.check(float(x), float(y), d) == "" for x, y in zip(v, a)]


def test_an_accepted_horizon_leaves_the_limiter_as_its_commands_one_by_one():
    v, a = np.array([0.4, 0.45, 0.5]), np.array([0.2, 0.3, -0.1])
    bulk, single = WinchLimiter(winch(), velocity=0.3), WinchLimiter(winch(), velocity=0.3)
    assert bulk.submit_horizon(0.1 * 12, v, a, 0.1)
    for i in range(3):
        single.submit(0.1 * (10 + i), float(v[i]), float(a[i]), 0.1)
    assert bulk.last == single.last and bulk.rejected == single.rejected == 0
    assert bulk.hold_velocity(1.3) == single.hold_velocity(1.3)
    assert not bulk.submit_horizon(0.1 * 15, [0.5, 9.0], [0.0, 0.0], 0.1)   # refused: nothing changes
    assert bulk.last == single.last and bulk.rejected == 0


def _hermite_law() -> ProfileLaw:
    """A cubic-Hermite profile through 40 random knots over 0-300 s, some beyond the limits."""
    rng = np.random.default_rng(11)
    t = np.concatenate([[0.0], np.sort(rng.uniform(1.0, 299.0, 38)), [300.0]])
    return ProfileLaw(t, rng.uniform(-1.3, 2.3, t.size), rng.uniform(-0.4, 0.4, t.size))


@pytest.mark.parametrize("law, refusals", [
    (ConstantLaw(0.35), False), (TableLaw([[0.0, 0.72], [250.0, 0.0]]), False),
    (TableLaw([[0.0, 0.0], [10.0, 1.9], [12.0, 9.0], [30.0, -3.0]]), True), (_hermite_law(), True)],
    ids=["constant", "table", "table-refused", "hermite-refused"])
def test_a_horizon_of_commands_is_the_commands_one_by_one(law, refusals):
    """WinchController.horizon: the same commands, bit for bit (refusals and holds
    included), and the same limiter state as command() period by period, for horizons of
    1, 7 and 10 periods up to an end time that cuts the last period short."""
    end = 297.05
    n = math.ceil(end / 0.1 - 1e-9)
    for per in (1, 7, 10):
        bulk, single = WinchController(law, winch()), WinchController(law, winch())
        got = []
        for k0 in range(0, n, per):
            got += bulk.horizon(k0, min(k0 + per, n), end_time=end)
        want = [single.command(k, end_time=end) for k in range(n)]
        assert got == want
        assert bulk.limiter.last == single.limiter.last and bulk.limiter.rejected == single.limiter.rejected
    assert want[-1].duration == pytest.approx(0.05)
    assert (single.limiter.rejected > 0) == refusals


def test_refused_first_command_holds_the_initial_velocity():
    lim = WinchLimiter(winch(), velocity=0.3)
    cmd = lim.submit(0.0, 9.0, 0.0, 0.1)
    assert not cmd.accepted and cmd.velocity == 0.3 and cmd.requested_velocity == 9.0


def test_controller_commands_follow_the_law_continuously():
    law = TableLaw([[0.0, 0.72], [250.0, 0.0]])
    ctl = WinchController(law, winch())
    end = None
    for k in range(0, 2600, 7):
        cmd = ctl.command(k)
        assert cmd.accepted and cmd.t == pytest.approx(0.1 * k)
        assert cmd.velocity == pytest.approx(law.velocity(0.1 * k), abs=1e-12)
        # secant acceleration: meets the law at the end of the period
        assert cmd.end_velocity == pytest.approx(law.velocity(0.1 * (k + 1)), abs=1e-12)
        end = cmd
    assert end.velocity == 0.0 and end.acceleration == 0.0
    assert ctl.period_index(0.3) == 3 and ctl.period_index(0.3 - 1e-12) == 3
    last = ctl.command(3, end_time=0.35)
    assert last.duration == pytest.approx(0.05)
    assert math.isclose(ctl.requested(0)[1], -0.72 / 250.0)
