"""Dispersions: the flown system differs from the nominal one as stated.

References: the dumbbell's station-keeping tension ``T = 3 m w^2 L`` (reduced mass of
the flown masses), the small-angle forced libration under a constant along-track force
(hand solution of ``theta'' + 3 w^2 theta = F / (m2 L)``), a hand-computed drag force,
the exactly shifted / scaled length of a winch with a delay / velocity error, and the
ejection geometry.
"""

import math

import numpy as np
import pytest

from tss_common.physics import orbital_rate
from tss_common.scenario import load_scenario
from tss_common.settings import SettingsError
from tss_dynamics import dispersion, runner
from tss_dynamics.models import make_model


def station_keeping(length=600.0, **dispersion_over):
    return load_scenario("smoke", {
        "model": "dumbbell", "end_time_s": 100.0,
        "initial": {"length_m": length, "separation_rate_m_s": 0.0},
        "deployment": {"kind": "constant", "velocity_m_s": 0.0},
        "dispersion": dispersion_over})


def reduced(m1, m2):
    return m1 * m2 / (m1 + m2)


def test_mass_dispersion_scales_the_station_keeping_tension_by_the_reduced_mass():
    """T = 3 m w^2 L (physics.md §2) with m from the flown subsatellite mass, to 1e-9."""
    for scale in (0.8, 1.2):
        sc = station_keeping(subsatellite_mass_scale=scale)
        model = make_model(sc, initial_velocity=0.0)
        model.advance(10.0, 0.0, 0.0)
        w = orbital_rate(sc.orbit.altitude_m)
        m = reduced(sc.master.mass_kg, scale * sc.subsatellite.mass_kg)
        assert model.tension == pytest.approx(3.0 * m * w * w * 600.0, rel=1e-9)


def test_nominal_scenario_is_left_alone():
    sc = station_keeping(subsatellite_mass_scale=1.2)
    flown = dispersion.flown_scenario(sc)
    assert flown.subsatellite.mass_kg == pytest.approx(1.2 * sc.subsatellite.mass_kg)
    assert sc.subsatellite.mass_kg == load_scenario("smoke").subsatellite.mass_kg


def test_constant_along_track_force_drives_the_libration_as_the_hand_solution():
    """theta'' = -3 w^2 theta + F/(m2 L) from rest: theta = theta_eq (1 - cos(sqrt(3) w t)),
    theta_eq = F / (3 m2 w^2 L); half a libration period later theta = 2 theta_eq.  A
    force ahead (+x) tilts the tether ahead (theta > 0).  Tolerance 0.5 % (the sin/cos
    nonlinearity at 0.02 rad is ~1e-4)."""
    force, length = 1e-3, 600.0
    sc = station_keeping(length, disturbance={"constant_force_n": [force, 0.0, 0.0]})
    w = orbital_rate(sc.orbit.altitude_m)
    m2 = sc.subsatellite.mass_kg
    theta_eq = force / (3.0 * m2 * w * w * length)
    half = math.pi / (math.sqrt(3.0) * w)
    model = make_model(sc, initial_velocity=0.0)
    model.advance(half / 2, 0.0, 0.0)
    assert model.state["theta"] == pytest.approx(theta_eq, rel=5e-3)
    model.advance(half, 0.0, 0.0)
    assert model.state["theta"] == pytest.approx(2.0 * theta_eq, rel=5e-3)
    # the radial component enters the tension: F_z = 1 mN outwards (nadir, theta = 0)
    sc = station_keeping(length, disturbance={"constant_force_n": [0.0, 0.0, force]})
    model = make_model(sc, initial_velocity=0.0)
    model.advance(1.0, 0.0, 0.0)
    m = reduced(sc.master.mass_kg, m2)
    assert model.tension == pytest.approx(m * (3 * w * w * length + force / m2), rel=1e-6)


def test_periodic_force_is_orbit_periodic():
    sc = station_keeping(disturbance={"periodic_force_n": [0.0, 0.0, 2e-3],
                                      "periodic_phase_rad": math.pi / 2})
    w = orbital_rate(sc.orbit.altitude_m)
    f = dispersion.disturbance_force(sc.dispersion.disturbance, sc.orbit.altitude_m, 0.0)
    assert f == pytest.approx([0.0, 0.0, 0.0], abs=1e-18)
    quarter = dispersion.disturbance_force(sc.dispersion.disturbance, sc.orbit.altitude_m,
                                           math.pi / (2 * w))
    assert quarter[2] == pytest.approx(-2e-3, rel=1e-12)


def test_drag_at_500_km_against_a_hand_computation():
    """V = sqrt(3.986004418e14 / 6.871e6) = 7616.5 m/s, rho = 6.967e-13 kg/m^3
    (Vallado Table 8-4 at its 500 km base): D = 0.5 rho 2.2 0.144 V^2 = 6.40e-6 N."""
    sc = station_keeping(disturbance={"drag": True})
    f = dispersion.disturbance_force(sc.dispersion.disturbance, 500e3, 0.0)
    assert f[0] == pytest.approx(-0.5 * 6.967e-13 * 2.2 * 0.144 * 7616.5 ** 2, rel=1e-4)
    assert f[1] == f[2] == 0.0
    assert dispersion.atmospheric_density(550e3) == pytest.approx(
        6.967e-13 * math.exp(-50.0 / 63.822), rel=1e-12)
    with pytest.raises(ValueError, match="400-1100 km"):
        dispersion.atmospheric_density(300e3)


def _lengths(sc):
    snaps = []
    runner.run(sc, on_snapshot=snaps.append)
    return np.array([s.t for s in snaps]), np.array([s.deployed_length for s in snaps])


def test_winch_delay_shifts_the_length_history_by_the_delay():
    """A ramp from rest through a winch delayed by 3 s: L_d(t) = L(t - 3 s) (1e-9 m)."""
    base = {"model": "dumbbell", "end_time_s": 40.0,
            "initial": {"length_m": 10.0, "separation_rate_m_s": 0.0},
            "deployment": {"kind": "table", "table": [[0.0, 0.0], [10.0, 0.5], [30.0, 0.2]]}}
    t, ref = _lengths(load_scenario("smoke", base))
    t_d, delayed = _lengths(load_scenario("smoke", {**base, "dispersion": {"winch": {"delay_s": 3.0}}}))
    assert np.array_equal(t, t_d)
    shifted = np.interp(t - 3.0, t, ref, left=ref[0])
    assert np.max(np.abs(delayed - shifted)) < 1e-9


def test_winch_bias_and_scale_change_the_paid_out_length():
    """v = 0.9 v_cmd + 0.01 m/s: L - L0 = 0.9 (L_nominal - L0) + 0.01 t (1e-9 m)."""
    base = {"model": "dumbbell", "end_time_s": 20.0,
            "initial": {"length_m": 10.0, "separation_rate_m_s": 0.0},
            "deployment": {"kind": "table", "table": [[0.0, 0.0], [10.0, 0.5]]}}
    t, ref = _lengths(load_scenario("smoke", base))
    over = {**base, "dispersion": {"winch": {"velocity_scale": 0.9, "velocity_bias_m_s": 0.01}}}
    _, flown = _lengths(load_scenario("smoke", over))
    assert np.max(np.abs(flown - 10.0 - (0.9 * (ref - 10.0) + 0.01 * t))) < 1e-9


def test_ejection_velocity_and_direction_set_the_initial_motion():
    """v_e = 0.05 + 0.05 m/s tilted 30 deg ahead from L0 = 10 m: L'(0) = 0.1 cos 30 deg,
    theta'(0) = 0.1 sin 30 deg / 10 m."""
    sc = load_scenario("smoke", {"model": "dumbbell", "initial": {"separation_rate_m_s": 0.05},
                                 "dispersion": {"ejection_velocity_error_m_s": 0.05,
                                                "ejection_direction_rad": math.radians(30)}})
    flown = dispersion.flown_scenario(sc)
    assert flown.initial.separation_rate_m_s == pytest.approx(0.1 * math.cos(math.radians(30)))
    assert flown.initial.in_plane_rate_rad_s == pytest.approx(
        sc.initial.in_plane_rate_rad_s + 0.1 * 0.5 / sc.initial.length_m)


def test_bad_dispersions_are_refused_with_the_entry_named():
    with pytest.raises(SettingsError, match="dispersion.subsatellite_mass_scale"):
        load_scenario("smoke", {"dispersion": {"subsatellite_mass_scale": -1.0}})
    with pytest.raises(SettingsError, match="dispersion.winch.delay_s"):
        load_scenario("smoke", {"dispersion": {"winch": {"delay_s": -0.1}}})
    sc = load_scenario("smoke", {"model": "analytic", "dispersion": {"disturbance": {"drag": True}}})
    with pytest.raises(ValueError, match="does not take a disturbance force"):
        make_model(sc, initial_velocity=0.0)


def test_summary_carries_both_sets():
    sc = station_keeping(subsatellite_mass_scale=0.8, winch={"delay_s": 0.5})
    out = dispersion.summary(sc, initial_velocity=0.0)
    assert out["nominal"]["subsatellite_mass_kg"] == pytest.approx(sc.subsatellite.mass_kg)
    assert out["flown"]["subsatellite_mass_kg"] == pytest.approx(0.8 * sc.subsatellite.mass_kg)
    assert out["flown"]["winch_delay_s"] == 0.5 and out["nominal"]["winch_delay_s"] == 0.0


def test_stiffness_and_damping_dispersions_reach_the_flexible_models():
    """The lumped model flies EA = 0.5 x pi d^2/4 E and c = 1.5 x c_nominal; the nominal
    scenario (what the planner sees) keeps its values."""
    sc = load_scenario("smoke", {"model": "lumped", "dispersion": {
        "tether_stiffness_scale": 0.5, "tether_damping_scale": 1.5}})
    model = make_model(sc, initial_velocity=0.72)
    ea = sc.tether.youngs_modulus_pa * math.pi * sc.tether.diameter_m ** 2 / 4.0
    assert model.EA == pytest.approx(0.5 * ea, rel=1e-12)
    assert model.scenario.tether.damping_n_s == pytest.approx(1.5 * sc.tether.damping_n_s)
    assert sc.tether.youngs_modulus_pa == 3.0e10


def test_a_winch_turning_at_t0_turns_with_its_error():
    """A winch 1 % fast with a 0.2 mm/s bias, already turning at t = 0 under the planned
    0.5 m/s: it turns at 1.01 x 0.5 + 0.0002 m/s from t = 0 (the model's initial state and,
    through a 3 s delay, until the first command takes effect), not at 0.5 m/s with a
    step to the erroneous speed at the first command."""
    sc = load_scenario("smoke", {
        "model": "dumbbell", "end_time_s": 10.0, "initial": {"length_m": 10.0},
        "deployment": {"kind": "constant", "velocity_m_s": 0.5},
        "dispersion": {"winch": {"velocity_scale": 1.01, "velocity_bias_m_s": 2e-4,
                                 "delay_s": 3.0}}})
    v = 1.01 * 0.5 + 2e-4
    assert dispersion.initial_winch_velocity(sc, 0.5) == pytest.approx(v, rel=1e-15)
    model = make_model(sc, initial_velocity=0.5)
    assert model.snapshot().deployment_velocity == pytest.approx(v, rel=1e-15)
    model.advance(2.0, 0.5, 0.0)
    assert model.snapshot().deployed_length == pytest.approx(10.0 + 2.0 * v, abs=1e-9)


def test_an_ejection_drawing_the_tether_starts_it_without_a_strain_rate():
    """ANCF-ALE, 10 m at its quasi-static tension, the subsatellite ejected 0.05 m/s faster
    than the planned 0.3 m/s.  With ``ejection_draws_tether`` the winch turns at the flown
    0.35 m/s and the tether's tension at t = 0 is that of the same tether ejected at
    0.35 m/s as planned (the reference: no mismatch), to 1e-12 N; without it the tether
    starts stretching at 0.05 m/s over 10 m, a Kelvin-Voigt load c dv / L0 above 1 N
    (measured 9.1 N)."""
    over = {"model": "ancf", "initial": {"length_m": 10.0, "static_pretension": True}}
    ref = make_model(load_scenario("smoke", over), initial_velocity=0.35).snapshot()
    for draws in (True, False):
        sc = load_scenario("smoke", {**over, "dispersion": {
            "ejection_velocity_error_m_s": 0.05, "ejection_draws_tether": draws}})
        snap = make_model(sc, initial_velocity=0.3).snapshot()
        if draws:
            assert snap.deployment_velocity == pytest.approx(0.35, rel=1e-15)
            assert abs(snap.tension_master - ref.tension_master) < 1e-12
            assert dispersion.summary(sc, 0.3)["flown"]["winch_velocity_at_t0_m_s"] == \
                pytest.approx(0.35, rel=1e-15)
        else:
            assert snap.deployment_velocity == 0.3 and snap.tension_master > 1.0
