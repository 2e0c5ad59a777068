"""The physics helpers against independent references: the period of a known orbit and
the dumbbell's radial equilibrium (physics.md §1, §2)."""

import math

import pytest

from tss_common import planar_dumbbell
from tss_common.physics import orbital_rate, station_keeping_tension


def test_orbit_rate_gives_the_period_of_a_500_km_orbit():
    """A circular orbit 500 km above the 6371 km mean radius lasts 94.47 min = 5668 s
    (the usual figure for a 500 km low Earth orbit), to 1 s: the units and constants
    (m, m^3/s^2, rad/s) are the right ones."""
    assert 2.0 * math.pi / orbital_rate(500e3) == pytest.approx(5668.0, abs=1.0)


def test_orbit_rate_refuses_an_altitude_below_the_earth_centre():
    with pytest.raises(ValueError, match="orbit radius must be positive"):
        orbital_rate(-7000e3)


@pytest.mark.parametrize("length_m", [10.0, 600.0, 20e3])
def test_station_keeping_tension_holds_the_dumbbell_in_equilibrium(length_m):
    """With the station-keeping tension, the planar dumbbell at rest on the vertical
    (L' = theta = theta' = 0) has L'' = 0 (planar_dumbbell.rhs), to round-off."""
    m1, m2, w = 1000.0, 40.0, orbital_rate(500e3)
    m = planar_dumbbell.reduced_mass(m1, m2)
    tension = station_keeping_tension(m, w, length_m)
    rates = planar_dumbbell.rhs([length_m, 0.0, 0.0, 0.0], tension / m, w, math.sin, math.cos)
    assert rates[1] == pytest.approx(0.0, abs=1e-12 * w * w * length_m)
    assert tension > 0.0
