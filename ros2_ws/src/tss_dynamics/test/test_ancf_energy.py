"""Jacobi integral of the undamped, constant-length ANCF model (physics.md §1, §3).

Under the Hill field the rotating-frame energy

    J = kinetic (relative to Oxyz) + potential (-(3/2) w^2 z^2 + (1/2) w^2 y^2 per kg)
        + strain + bending energy

is conserved (the Coriolis force does no work), so its drift measures the integrator.
Paper Sec. 5.1.2 geometry (600 m, theta0 = 9.7 deg, librating), damping c = 0, 10
elements, pre-tensioned start, HHT with alpha = 0 (no numerical dissipation), Newton
tolerance 1e-8, one orbit.  Tolerance: the largest drift below 1e-6 of the largest
kinetic energy, and at least twice smaller with half the step (second order: ~4x).
"""

import math

import numpy as np

from tss_common.scenario import load_scenario
from tss_dynamics.ancf import AncfModel


def jacobi_drift(step):
    sc = load_scenario("paper-5.1.2", {
        "integrator": {"step_s": step, "alpha": 0.0, "newton_tolerance": 1e-8},
        "initial": {"static_pretension": True},
        "tether": {"damping_n_s": 0.0, "element_length_m": 60.0, "insert_length_m": 90.0}})
    model = AncfModel(sc)
    j0 = model.integrals()["jacobi"]
    period = 2 * math.pi / model.orbit.w
    drift, kin = 0.0, 0.0
    for t in np.linspace(100.0, period, 57):
        model.advance(float(t), 0.0)
        it = model.integrals()
        drift = max(drift, abs(it["jacobi"] - j0))
        kin = max(kin, it["kinetic"])
    return drift, kin


def test_jacobi_integral_is_conserved_and_converges():
    d_coarse, kin = jacobi_drift(0.2)
    d_fine, _ = jacobi_drift(0.1)
    assert kin > 0.5                       # the libration carries ~0.75 J
    assert d_coarse < 1e-6 * kin
    assert d_fine < 0.5 * d_coarse
