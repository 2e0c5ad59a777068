"""Physics helpers shared by the dynamics, the planner and the analysis, computed from a
scenario's values: the orbit rate of the reference orbit (physics.md §1) and the
dumbbell's station-keeping tension (physics.md §2).  The dumbbell's reduced mass and
equations of motion are :mod:`tss_common.planar_dumbbell`; the tether's section, axial
stiffness and mass per length are properties of
:class:`~tss_common.scenario.TetherSettings` (``area_m2``, ``axial_stiffness_n``,
``mass_per_length_kg_m``).
"""

from __future__ import annotations

import math

MU_EARTH = 3.986004418e14
"""Earth's gravitational parameter [m^3/s^2]."""
R_EARTH = 6371e3
"""Mean Earth radius used for the altitude of the reference orbit [m]."""


def orbital_rate(altitude_m: float) -> float:
    """Rate of the circular reference orbit, ``w = sqrt(mu / R0^3)`` (physics.md §1).

    Parameters
    ----------
    altitude_m : float
        Altitude of the reference orbit above the mean Earth radius [m].

    Returns
    -------
    float
        Orbit rate w [rad/s].
    """
    r0 = R_EARTH + float(altitude_m)
    if not r0 > 0.0:
        raise ValueError(f"the orbit radius must be positive; altitude {altitude_m!r} m is below "
                         f"the Earth's centre")
    return math.sqrt(MU_EARTH / r0 ** 3)


def station_keeping_tension(reduced_mass_kg: float, orbit_rate_rad_s: float, length_m: float) -> float:
    """Tension holding a dumbbell of length ``L`` on the local vertical, ``T = 3 m w^2 L``
    (physics.md §2: ``L'' = 0`` with ``L' = theta = theta' = 0``).

    Parameters
    ----------
    reduced_mass_kg : float
        Reduced mass m of the two end bodies [kg] (:func:`tss_common.planar_dumbbell.reduced_mass`).
    orbit_rate_rad_s : float
        Orbit rate w [rad/s] (:func:`orbital_rate`).
    length_m : float
        Distance L between the end bodies [m].

    Returns
    -------
    float
        Tension T [N].
    """
    return 3.0 * reduced_mass_kg * orbit_rate_rad_s ** 2 * length_m
