"""3-D dumbbell model against independent references.

References: the CW closed form (tension-free, paper Sec. 5.1.1), station keeping
``T = 3 m w^2 L`` and the libration rates ``sqrt(3) w`` / ``2 w`` (physics.md §2), an
independent planar ``solve_ivp`` of physics.md §2 with tension input, an independent
Cartesian ``solve_ivp`` of ``r'' = a_hill - T/m e_r`` (physics.md §1), the Hill
equation of motion checked by finite differences for the prescribed-length tension,
and angular-momentum conservation in a field-free frame.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tss_common.physics import orbital_rate
from tss_common.scenario import load_scenario, scenario_from_dict
from tss_dynamics.analytic import cw_state, relative_from_angles
from tss_dynamics.dumbbell import DumbbellModel
from tss_dynamics.interface import SolverFailure

W = orbital_rate(500e3)
PERIOD = 2.0 * math.pi / W
M1, M2 = 500.0, 43.5
M = M1 * M2 / (M1 + M2)


def scenario(**initial):
    return scenario_from_dict({"base": "default", "model": "dumbbell", "initial": initial,
                               "deployment": {"kind": "constant", "velocity_m_s": 0.0}})


def hill(r, v):
    return np.array([2 * W * v[2], -W * W * r[1], -2 * W * v[0] + 3 * W * W * r[2]])


@pytest.mark.parametrize("name,window_end", [
    # L0 = 0.01 m: the distance returns to ~0.4 m at t ~ 5668 s (the paper's singular
    # point, t ~ 5685 s); compared on [0, 5600] s, away from it.
    ("paper-5.1.1-dumbbell-L0-0.01", 5600.0),
    # L0 = 1 m stays > 30 m away from L = 0: compared over the full orbit
    ("paper-5.1.1-dumbbell-L0-1", PERIOD),
])
def test_tension_free_dumbbell_follows_cw(name, window_end):
    """Paper Sec. 5.1.1: within 1 % of the largest distance of the CW solution."""
    sc = load_scenario(name)
    model = DumbbellModel(sc)
    assert model.mode == "tension" and model.tension == 0.0
    l0 = sc.initial.length_m
    times = np.arange(10.0, window_end, 10.0)
    r_model = []
    for t in times:
        model.advance(t, 0.2)
        r_model.append(model.relative_state()[0])
    r_model = np.array(r_model)
    # the paper's analytic model: start from the origin (L0 = 0) at 0.2 m/s along z
    r_paper, _ = cw_state(times, [0, 0, 0], [0, 0, 0.2], W)
    # the full CW solution from the dumbbell's own initial state
    r_same, _ = cw_state(times, [0, 0, l0], [0, 0, 0.2], W)
    d_max = np.linalg.norm(r_same, axis=1).max()
    assert d_max == pytest.approx(4 * 0.2 / W, rel=0.05)  # 4 v0 / w, plus the drift of z0
    err_same = np.linalg.norm(r_model - r_same, axis=1).max()
    assert err_same < 0.01 * d_max
    assert err_same < 1e-6 * d_max  # in fact: same ODE, different coordinates
    if l0 <= 0.01:
        assert np.linalg.norm(r_model - r_paper, axis=1).max() < 0.01 * d_max


def test_station_keeping_tension():
    sc = scenario(length_m=600.0, separation_rate_m_s=0.0)
    model = DumbbellModel(sc)
    expected = 3 * M * W * W * 600.0
    assert model.tension == pytest.approx(expected, rel=1e-12)
    assert expected == pytest.approx(0.088, abs=0.001)  # physics.md §7
    model.advance(2000.0, 0.0, 0.0)
    assert model.tension == pytest.approx(expected, rel=1e-9)
    assert abs(model.state["theta"]) < 1e-12
    # the same tension as input keeps the length
    free = DumbbellModel(sc, tension=expected)
    free.advance(2000.0, 0.0)
    assert free.state["length"] == pytest.approx(600.0, abs=1e-6)


def _zero_crossing_period(times, values):
    idx = np.nonzero(np.sign(values[:-1]) != np.sign(values[1:]))[0]
    tc = times[idx] - values[idx] * (times[idx + 1] - times[idx]) / (values[idx + 1] - values[idx])
    return 2.0 * np.mean(np.diff(tc))


@pytest.mark.parametrize("angle,expected", [
    ("in_plane_angle_rad", 2 * math.pi / (math.sqrt(3) * W)),
    ("out_of_plane_angle_rad", 2 * math.pi / (2 * W)),
])
def test_small_libration_periods(angle, expected):
    """physics.md §2: in-plane libration at sqrt(3) w; out-of-plane at 2 w."""
    model = DumbbellModel(scenario(length_m=600.0, separation_rate_m_s=0.0, **{angle: 0.01}))
    key = "theta" if angle.startswith("in") else "phi"
    times = np.arange(0.0, 2.2 * expected, 5.0)
    values = []
    for t in times:
        model.advance(t, 0.0)
        values.append(model.state[key])
    period = _zero_crossing_period(times, np.array(values))
    assert period == pytest.approx(expected, rel=0.01)


def planar_rhs(t, y, tension):
    """physics.md §2 planar dumbbell, written independently; y = (L, L', theta, theta')."""
    length, rate, th, thd = y
    ldd = length * ((thd - W) ** 2 - W * W + 3 * W * W * math.cos(th) ** 2) - tension(t) / M
    thdd = -2 * rate / length * (thd - W) - 3 * W * W * math.sin(th) * math.cos(th)
    return [rate, ldd, thd, thdd]


def test_reduces_to_planar_equations_with_tension_input():
    knots = np.array([0.0, 500.0, 1200.0, 2000.0])
    tensions = np.array([0.02, 0.005, 0.03, 0.04])

    def tension(t):
        return float(np.interp(t, knots, tensions))

    y0 = [100.0, 0.3, 0.2, 1e-4]
    ref = solve_ivp(planar_rhs, (0, knots[-1]), y0, args=(tension,), method="DOP853",
                    rtol=1e-11, atol=1e-12, dense_output=True, max_step=50.0)
    sc = scenario(length_m=y0[0], separation_rate_m_s=y0[1], in_plane_angle_rad=y0[2],
                  in_plane_rate_rad_s=y0[3])
    model = DumbbellModel(sc)
    for a, b in zip(knots[:-1], knots[1:]):
        rate = (tension(b) - tension(a)) / (b - a)
        for t in np.linspace(a, b, 6)[1:]:
            model.advance_tension(t, tension(model.t), rate)
            st = model.state
            length, _, th, thd = ref.sol(t)
            assert st["length"] == pytest.approx(length, rel=1e-7)
            assert st["theta"] == pytest.approx(th, abs=1e-7)
            assert st["theta_rate"] == pytest.approx(thd, abs=1e-10)
            assert st["phi"] == 0.0 and st["phi_rate"] == 0.0
    assert model.snapshot().tension_master == pytest.approx(tension(knots[-1]))


def test_3d_equations_match_cartesian_integration():
    """Out-of-plane motion under a constant tension: spherical form vs Cartesian Hill."""
    ini = dict(length_m=200.0, separation_rate_m_s=0.1, in_plane_angle_rad=0.4,
               in_plane_rate_rad_s=2e-4, out_of_plane_angle_rad=0.3, out_of_plane_rate_rad_s=-3e-4)
    tension = 0.02
    model = DumbbellModel(scenario(**ini), tension=tension)
    r0, v0 = relative_from_angles(ini["length_m"], ini["separation_rate_m_s"],
                                  ini["in_plane_angle_rad"], ini["in_plane_rate_rad_s"],
                                  ini["out_of_plane_angle_rad"], ini["out_of_plane_rate_rad_s"])

    def rhs(t, y):
        r, v = y[:3], y[3:]
        return np.concatenate([v, hill(r, v) - tension / M * r / np.linalg.norm(r)])

    times = np.linspace(0, 3000.0, 31)
    ref = solve_ivp(rhs, (0, times[-1]), np.r_[r0, v0], method="DOP853", rtol=1e-12,
                    atol=1e-12, t_eval=times)
    scale = np.abs(ref.y[:3]).max()
    for i, t in enumerate(times[1:], start=1):
        model.advance(t, 0.0)
        r, v = model.relative_state()
        np.testing.assert_allclose(r, ref.y[:3, i], atol=1e-7 * scale)
        np.testing.assert_allclose(v, ref.y[3:, i], atol=1e-9)


def test_prescribed_length_tension_satisfies_equation_of_motion():
    """Length mode: r'' from finite differences equals a_hill - T/m e_r with the reported T."""
    sc = scenario(length_m=50.0, separation_rate_m_s=1.0, in_plane_angle_rad=0.1,
                  out_of_plane_angle_rad=0.05)
    model = DumbbellModel(sc)
    v, a = 1.0, -1e-3  # L' = v + a t: braking deployment
    h = 0.5  # central-difference error ~ h^2: 1.4e-7 relative at 0.5 s
    model.advance(100.0, v, a)
    for _ in range(3):
        samples = [(model.relative_state(), model.tension)]
        for _k in (1, 2):
            model.advance(model.t + h, v + a * model.t, a)
            samples.append((model.relative_state(), model.tension))
        (rm, _), _ = samples[0]
        (r0, v0), t0 = samples[1]
        (rp, _), _ = samples[2]
        acc_fd = (rp - 2 * r0 + rm) / (h * h)
        acc_eq = hill(r0, v0) - t0 / M * r0 / np.linalg.norm(r0)
        assert np.linalg.norm(acc_fd - acc_eq) < 1e-6 * np.linalg.norm(acc_eq)
        model.advance(model.t + 200.0, v + a * model.t, a)
    assert model.tension > 0.0  # braking: the tether pulls


def test_negative_tension_is_reported_as_is():
    """Accelerating the pay-out faster than the orbit pulls needs a push: T < 0, slack."""
    model = DumbbellModel(scenario(length_m=50.0, separation_rate_m_s=0.1))
    model.advance(10.0, 0.1, 0.01)
    expected = M * (3 * W * W * model.state["length"] * math.cos(model.state["theta"]) ** 2
                    + model.state["length"] * ((model.state["theta_rate"] - W) ** 2 - W * W)
                    - 0.01)
    assert model.tension == pytest.approx(expected, rel=1e-9)
    snap = model.snapshot()
    assert snap.tension_master < 0.0 and snap.slack_elements == 1
    assert snap.axial_force.tolist() == [snap.tension_master]


def test_singularity_and_bad_input_give_clear_errors():
    with pytest.raises(ValueError, match="singular at L = 0"):
        DumbbellModel(load_scenario("paper-5.1.1"))  # L0 = 0
    with pytest.raises(ValueError, match="two_body"):
        DumbbellModel(scenario_from_dict({"base": "default", "orbit": {"field": "two_body"}}),
                      initial_velocity=0.0)
    with pytest.raises(ValueError, match="point masses"):
        DumbbellModel(load_scenario("paper-5.3-improved"), initial_velocity=0.0)
    model = DumbbellModel(scenario(length_m=2.0, separation_rate_m_s=-1.0))
    with pytest.raises(SolverFailure, match="fell below its floor"):
        model.advance(10.0, -1.0)  # retrieval through L = 0 at t = 2 s
    assert model.t == pytest.approx(2.0 - 1e-3, abs=0.1)
    ok = DumbbellModel(scenario(length_m=2.0))
    with pytest.raises(ValueError, match="finite"):
        ok.advance(1.0, float("nan"))
    with pytest.raises(ValueError, match="t_end"):
        ok.advance(-1.0, 0.0)


def test_snapshot_positions_and_origin():
    sc = scenario(length_m=100.0, in_plane_angle_rad=0.2, separation_rate_m_s=0.0,
                  origin="master")
    model = DumbbellModel(sc)
    s = model.snapshot()
    np.testing.assert_allclose(s.master.position, 0.0, atol=1e-12)
    np.testing.assert_allclose(s.subsatellite.position, [100 * math.sin(0.2), 0, 100 * math.cos(0.2)])
    model.advance(1500.0, 0.0)
    s = model.snapshot()
    # the centre of mass moves freely (tether forces are internal): CW from its initial state
    f = M2 / (M1 + M2)
    r0 = np.array([100 * math.sin(0.2), 0.0, 100 * math.cos(0.2)])
    c, _ = cw_state(1500.0, f * r0, np.zeros(3), W)
    com = (M1 * s.master.position + M2 * s.subsatellite.position) / (M1 + M2)
    np.testing.assert_allclose(com, c, atol=1e-9)
    assert s.distance == pytest.approx(100.0)
    assert s.node_positions.shape == (2, 3) and s.slack_elements == 0


def test_tether_mass_correction():
    """Effective mass m* (Beletsky & Levin): station keeping T = 3 m* w^2 L, and with no
    field (uniform) and no tension the angular momentum m* L^2 theta' is conserved."""
    sc = scenario(length_m=600.0, separation_rate_m_s=0.0)
    model = DumbbellModel(sc, tether_mass=True)
    mt = 970.0 * math.pi * 1e-3 ** 2 / 4 * 600.0
    m_star = (M1 + mt / 2) * (M2 + mt / 2) / (M1 + M2 + mt) - mt / 6
    assert model.reduced_mass == pytest.approx(m_star, rel=1e-12)
    assert model.tension == pytest.approx(3 * m_star * W * W * 600.0, rel=1e-12)
    flat = scenario_from_dict({"base": "default", "orbit": {"field": "uniform"},
                               "initial": {"length_m": 5.0, "separation_rate_m_s": 0.5,
                                           "in_plane_rate_rad_s": 0.05},
                               "deployment": {"kind": "constant"}})
    free = DumbbellModel(flat, tether_mass=True, tension=0.0)

    def momentum(mdl):
        st = mdl.state
        return mdl.reduced_mass * st["length"] ** 2 * st["theta_rate"]

    h0 = momentum(free)
    free.advance(200.0, 0.0)
    assert free.state["length"] > 20.0
    assert momentum(free) == pytest.approx(h0, rel=1e-8)
    # without the correction, the massless rod conserves L^2 theta' (reduced mass constant)
    rod = DumbbellModel(flat, tension=0.0)
    rod.advance(200.0, 0.0)
    assert rod.state["length"] ** 2 * rod.state["theta_rate"] == pytest.approx(5.0 ** 2 * 0.05,
                                                                               rel=1e-8)
