"""The ANCF-ALE cable element (physics.md §3) against independent references.

References: the closed-form Hermite mass matrix (rhoA l / 420 [156, 22 l, ...]), the
gradient of the element's energies (strain, bending, Hill potential) by finite
differences, finite differences of the generalised forces for the Jacobians, finite
differences in time of ``r(x, t) = S(xi(t), l(t)) e(t)`` at a fixed material point
for the ALE kinematics, and a 20-point quadrature of ``rhoA S^T r_ddot`` for the
mass-flow force.
"""


import numpy as np
import pytest

from tss_common.scenario import OrbitSettings, TetherSettings
from tss_dynamics.element import (element_forces, element_integrals, gauss_legendre_01,
                                  interpolate_node, mass_matrix, tether_parameters)
from tss_dynamics.element_elastic import (LAW_SYMMETRIC, LAW_TENSION_ONLY, LAW_TENSION_ONLY_GATED,
                                          axial_law)
from tss_dynamics.element_shape import shape_functions
from tss_dynamics.kernel_inputs import Field, TetherParams, Vectors
from tss_dynamics.orbit import Orbit

# the tether these element checks were written for (the pre-calibration defaults:
# E = 100 GPa, c = 100 N s); the calibrated 2000 N s puts the 'winch' case's damping
# force across the smoothed tension-only kink, where finite differences are meaningless
TETHER = TetherSettings(youngs_modulus_pa=1e11, damping_n_s=100.0)
TP, TI = tether_parameters(TETHER)
RHOA, EA = TP[0], TP[1]
HILL = Orbit(OrbitSettings())
FCODE, FPAR = HILL.kernel_parameters()
GX, GW = gauss_legendre_01(5)


def hermite(xi, l):
    """Independent Hermite shape functions (physics.md §3)."""
    return np.array([1 - 3 * xi ** 2 + 2 * xi ** 3, l * (xi - 2 * xi ** 2 + xi ** 3),
                     3 * xi ** 2 - 2 * xi ** 3, l * (-xi ** 2 + xi ** 3)])


def hermite_x(xi, l):
    """d S / dx = (1/l) d S / d xi."""
    return np.array([-6 * xi + 6 * xi ** 2, l * (1 - 4 * xi + 3 * xi ** 2),
                     6 * xi - 6 * xi ** 2, l * (-2 * xi + 3 * xi ** 2)]) / l


def curved_element(l=30.0, strain=1e-5, straight=False):
    """A slightly curved (or straight), slightly stretched element state [m, -]."""
    ta = np.array([0.3, 0.1, 0.95])
    ta /= np.linalg.norm(ta)
    tb = ta.copy() if straight else np.array([0.25, 0.12, 0.96])
    tb /= np.linalg.norm(tb)
    ra = np.array([1.0, 2.0, 3.0])
    rb = ra + l * (1 + strain) * (ta + tb) / np.linalg.norm(ta + tb)
    return np.concatenate([ra, (1 + strain) * ta, rb, (1 + strain) * tb])


def forces(e, ed, edd, l, v=0.0, vd=0.0, tp=TP, ti=TI, fcode=FCODE, fpar=FPAR, **kw):
    return element_forces(e, ed, edd, l, v, vd, tp, ti, GX, GW, fcode, fpar, **kw)


def test_gauss_points_on_unit_interval():
    x, w = gauss_legendre_01(5)
    assert w.sum() == pytest.approx(1.0, rel=1e-15)
    # exact for degree 9: int_0^1 x^9 dx = 1/10
    assert (w * x ** 9).sum() == pytest.approx(0.1, rel=1e-13)
    with pytest.raises(ValueError, match="gauss_points"):
        gauss_legendre_01(0)


def test_mass_matrix_is_the_hermite_closed_form_and_carries_rhoA_l():
    l = 30.0
    m = mass_matrix(l, RHOA)
    m4 = RHOA * l / 420.0 * np.array([[156, 22 * l, 54, -13 * l],
                                      [22 * l, 4 * l * l, 13 * l, -3 * l * l],
                                      [54, 13 * l, 156, -22 * l],
                                      [-13 * l, -3 * l * l, -22 * l, 4 * l * l]])
    np.testing.assert_allclose(m, np.kron(m4, np.eye(3)), rtol=1e-13, atol=1e-18)
    # translation part: a rigid translation u (positions 1, slopes 0) has mass rhoA l
    for axis in range(3):
        u = np.zeros(12)
        u[axis] = u[6 + axis] = 1.0
        assert u @ m @ u == pytest.approx(RHOA * l, rel=1e-14)
    # the kernel's inertial force is M e_ddot
    edd = np.linspace(-1, 1, 12)
    f = forces(curved_element(), np.zeros(12), edd, l)
    np.testing.assert_allclose(f["inertia"], m @ edd, rtol=1e-12, atol=1e-18)
    with pytest.raises(ValueError, match="positive"):
        mass_matrix(0.0, RHOA)


def test_constant_length_element_is_the_standard_ancf_cable():
    """v = 0: no mass-flow terms, and the forces are the gradient of the energies."""
    sf = shape_functions(0.37, 30.0)
    for key in ("S_dot", "S_ddot", "g_dot", "g_ddot"):
        assert not sf[key].any()
    np.testing.assert_allclose(sf["S"], hermite(0.37, 30.0), rtol=1e-15)
    np.testing.assert_allclose(sf["g"], hermite_x(0.37, 30.0), rtol=1e-14)
    l = 30.0
    e = curved_element(l, strain=2e-5)
    f = forces(e, np.zeros(12), np.zeros(12), l)["force"]

    def energy(x):
        out = np.zeros(8)
        element_integrals(x, np.zeros(12), l, 0.0, TetherParams(TP, TI, GX, GW),
                          Field(FCODE, FPAR), out)
        return out[5] + out[6] + out[7]     # strain + bending + Hill potential

    grad = np.zeros(12)
    for j in range(12):
        d = np.zeros(12)
        d[j] = 1e-4 if j % 6 < 3 else 1e-7
        grad[j] = (energy(e + d) - energy(e - d)) / (2 * d[j])
    # f = -Q = dU/de for a conservative element at rest (c eps_dot = 0, no Coriolis)
    np.testing.assert_allclose(f, grad, rtol=2e-5, atol=1e-7 * np.abs(f).max())


def fd_jacobian(fun, x, steps):
    cols = []
    for j in range(len(x)):
        d = np.zeros(len(x))
        d[j] = steps[j]
        cols.append((fun(x + d) - fun(x - d)) / (2 * steps[j]))
    return np.array(cols).T


STEPS = np.array([1e-4] * 3 + [1e-7] * 3 + [1e-4] * 3 + [1e-7] * 3)


@pytest.mark.parametrize("case", ["taut", "smoothing_band", "slack", "symmetric", "winch",
                                  "winch_slack", "two_body"])
def test_jacobian_matches_finite_differences(case):
    l = 30.0
    v = vd = 0.0
    tp, ti = TP.copy(), TI.copy()
    fcode, fpar = FCODE, FPAR
    # the curved state is ~1e-4 longer along the arc than its chord stretch says
    strain = {"taut": 1e-5, "smoothing_band": 2e-8, "slack": -1e-3, "symmetric": -1e-3,
              "winch": 1e-5, "winch_slack": -1e-3, "two_body": 1e-5}[case]
    if case == "symmetric":
        ti[0] = LAW_SYMMETRIC
    if case.startswith("winch"):
        v, vd, l = 0.7, 0.05, 17.0
    if case == "two_body":
        fcode, fpar = Orbit(OrbitSettings(field="two_body")).kernel_parameters()
    band = case == "smoothing_band"
    e = curved_element(l, strain, straight=band)
    rng = np.random.default_rng(3)
    # strain rates ~1e-5/s so that damping acts (~1e-9/s inside the smoothing band)
    ed = rng.normal(scale=1e-7 if band else 1e-3, size=12)
    edd = rng.normal(scale=1e-3, size=12)

    def f_e(x):
        return forces(x, ed, edd, l, v, vd, tp, ti, fcode, fpar, want_jac=False)["force"]

    def f_ed(x):
        return forces(e, x, edd, l, v, vd, tp, ti, fcode, fpar, want_jac=False)["force"]

    k = forces(e, ed, edd, l, v, vd, tp, ti, fcode, fpar, cM=0.0, cK=1.0, cC=0.0)["jacobian"]
    c = forces(e, ed, edd, l, v, vd, tp, ti, fcode, fpar, cM=0.0, cK=0.0, cC=1.0)["jacobian"]
    # inside the smoothing band (|strain| < 1e-7) the steps must not leave it
    k_fd = fd_jacobian(f_e, e, STEPS * (1e-3 if band else 1.0))
    c_fd = fd_jacobian(f_ed, ed, np.full(12, 1e-6))
    np.testing.assert_allclose(k, k_fd, rtol=1e-5, atol=1e-6 * np.abs(k_fd).max())
    np.testing.assert_allclose(c, c_fd, rtol=1e-5, atol=1e-6 * np.abs(c_fd).max())
    ngp = forces(e, ed, edd, l, v, vd, tp, ti, fcode, fpar)["axial_force"]
    if case in ("slack", "winch_slack"):
        assert not ngp.any()            # tension-only: no axial force when compressed
    elif case == "symmetric":
        assert (ngp < 0).all()          # the symmetric law pushes
    elif band:
        assert ((ngp > 0) & (ngp < tp[4])).all()     # inside the smoothed kink
    else:
        assert (ngp > 0).all()


@pytest.mark.parametrize("strain", [1e-5, 2e-8, -2e-8], ids=["taut", "band_upper", "band_lower"])
def test_gated_law_jacobian_matches_finite_differences(strain):
    """The strain-gated tension-only law N = G(eps) max(0, u): exact Jacobian against
    finite differences, taut and on both sides of the middle of the gate's band."""
    l = 30.0
    tp, ti = TP.copy(), TI.copy()
    ti[0] = LAW_TENSION_ONLY_GATED
    band = abs(strain) < 1e-7
    e = curved_element(l, strain, straight=band)
    rng = np.random.default_rng(5)
    ed = rng.normal(scale=1e-7 if band else 1e-3, size=12)
    edd = np.zeros(12)
    k = forces(e, ed, edd, l, tp=tp, ti=ti, cM=0.0, cK=1.0, cC=0.0)["jacobian"]
    c = forces(e, ed, edd, l, tp=tp, ti=ti, cM=0.0, cK=0.0, cC=1.0)["jacobian"]
    # inside the band the gate curves on the scale of the band (2e-7 of strain): smaller
    # steps than for the tension-only kink alone
    k_fd = fd_jacobian(lambda x: forces(x, ed, edd, l, tp=tp, ti=ti, want_jac=False)["force"], e,
                       STEPS * (np.array([1e-4] * 3 + [1e-3] * 3 + [1e-4] * 3 + [1e-3] * 3) if band else 1.0))
    c_fd = fd_jacobian(lambda x: forces(e, x, edd, l, tp=tp, ti=ti, want_jac=False)["force"], ed,
                       np.full(12, 1e-6 if not band else 1e-9))
    np.testing.assert_allclose(k, k_fd, rtol=1e-5, atol=1e-6 * np.abs(k_fd).max())
    np.testing.assert_allclose(c, c_fd, rtol=1e-5, atol=1e-6 * np.abs(c_fd).max())


def test_gated_law_carries_no_damping_force_in_slack():
    """A compressed tether being straightened (eps = -1e-3, eps_dot = +1e-3/s) with strong
    damping: plain tension-only gives c eps_dot - EA |eps| > 0, the gated law gives 0."""
    l = 30.0
    tp = TP.copy()
    tp[2] = 1e6                       # c eps_dot = 1000 N >> EA |eps| = 78.5 N
    e = curved_element(l, -1e-3, straight=True)
    ed = 1e-3 * e                     # homogeneous stretching: eps_dot = 1e-3 (1 + eps) / s
    plain, gated = TI.copy(), TI.copy()
    plain[0], gated[0] = LAW_TENSION_ONLY, LAW_TENSION_ONLY_GATED
    n_plain = forces(e, ed, np.zeros(12), l, tp=tp, ti=plain)["axial_force"]
    n_gated = forces(e, ed, np.zeros(12), l, tp=tp, ti=gated)["axial_force"]
    assert (n_plain > 900.0).all()
    assert not n_gated.any()
    # taut, the two laws agree exactly
    e_taut = curved_element(l, 1e-5, straight=True)
    a = forces(e_taut, ed, np.zeros(12), l, tp=tp, ti=plain)["axial_force"]
    b = forces(e_taut, ed, np.zeros(12), l, tp=tp, ti=gated)["axial_force"]
    np.testing.assert_array_equal(a, b)


def test_fast_constant_kernel_equals_the_general_kernel():
    l = 30.0
    e = curved_element(l, 3e-6)
    rng = np.random.default_rng(5)
    ed, edd = rng.normal(scale=1e-3, size=12), rng.normal(size=12)
    for field in ("hill", "uniform"):
        fcode, fpar = Orbit(OrbitSettings(field=field)).kernel_parameters()
        kw = dict(cM=1.0, cK=2e-3, cC=3e-2)
        a = forces(e, ed, edd, l, fcode=fcode, fpar=fpar, **kw)
        b = forces(e, ed, edd, l, fcode=fcode, fpar=fpar, fast=True, **kw)
        for key in ("inertia", "force", "jacobian", "axial_force"):
            np.testing.assert_allclose(b[key], a[key], rtol=1e-11, atol=1e-14 * np.abs(a[key]).max())


def test_tension_only_law_and_its_smoothing():
    hw = 1e-2
    assert axial_law(1.0, LAW_TENSION_ONLY, hw) == (1.0, 1.0)
    assert axial_law(-1.0, LAW_TENSION_ONLY, hw) == (0.0, 0.0)
    assert axial_law(-1.0, LAW_SYMMETRIC, hw) == (-1.0, 1.0)
    # C1 at both ends of the band
    for u in (-hw, hw):
        lo, hi = axial_law(u - 1e-12, LAW_TENSION_ONLY, hw), axial_law(u + 1e-12, LAW_TENSION_ONLY, hw)
        assert lo[0] == pytest.approx(hi[0], abs=1e-11)
        assert lo[1] == pytest.approx(hi[1], abs=1e-9)
    # sharp kink without smoothing
    assert axial_law(1e-9, LAW_TENSION_ONLY, 0.0) == (1e-9, 1.0)
    assert axial_law(-1e-9, LAW_TENSION_ONLY, 0.0) == (0.0, 0.0)
    # the settings give h = EA * slack_smoothing_strain
    assert TP[4] == pytest.approx(EA * TETHER.slack_smoothing_strain)


def test_tension_ignored_switches_the_tether_forces_off():
    tp, ti = tether_parameters(TetherSettings(tension_ignored=True))
    assert ti[1] == 0 and ti[2] == 0     # axial and bending off: passive mass
    e = curved_element(30.0, 1e-3)
    f = forces(e, np.zeros(12), np.zeros(12), 30.0, tp=tp, ti=ti)
    assert not f["axial_force"].any()
    with pytest.raises(ValueError, match="material law"):
        tether_parameters(TetherSettings(material_law="rubber"))


def material_state(t, e0, ed0, edd0, x, x1_0, x2, v0, vd):
    """r(x, t) and r'(x, t) of a material point x for e(t) = e0 + ed0 t + edd0 t^2/2."""
    x1 = x1_0 - v0 * t - 0.5 * vd * t * t          # x1_dot = -v(t)
    l = x2 - x1
    xi = (x - x1) / l
    e = e0 + ed0 * t + 0.5 * edd0 * t * t
    E = e.reshape(4, 3)
    return hermite(xi, l) @ E, hermite_x(xi, l) @ E


def test_ale_kinematics_of_a_material_point():
    """S_dot, S_ddot, g_dot, g_ddot against time differences at fixed material x."""
    e0 = curved_element(12.0, 1e-4)
    rng = np.random.default_rng(7)
    ed0, edd0 = rng.normal(scale=0.1, size=12), rng.normal(scale=0.01, size=12)
    x1_0, x2, v0, vd = 0.0, 12.0, 0.8, 0.06
    x = 4.5
    out = np.zeros((3, 6))
    xi = (x - x1_0) / (x2 - x1_0)
    interpolate_node(Vectors(e0, ed0, edd0), 0, x2 - x1_0, v0, vd, xi, out)
    dt = 1e-4
    states = [material_state(s * dt, e0, ed0, edd0, x, x1_0, x2, v0, vd) for s in (-1, 0, 1)]
    for j in range(2):  # position, slope
        p = [st[j] for st in states]
        np.testing.assert_allclose(out[0, 3 * j:3 * j + 3], p[1], rtol=1e-13)
        np.testing.assert_allclose(out[1, 3 * j:3 * j + 3], (p[2] - p[0]) / (2 * dt),
                                   rtol=1e-6, atol=1e-9)
        np.testing.assert_allclose(out[2, 3 * j:3 * j + 3], (p[2] - 2 * p[1] + p[0]) / dt ** 2,
                                   rtol=1e-4, atol=2e-6)


def test_mass_flow_force_is_the_integral_of_the_material_acceleration():
    """fin + fout = int rhoA S^T r_ddot(material) dx when no other force acts."""
    tp, ti = tether_parameters(TetherSettings(tension_ignored=True, bending=False))
    fcode, fpar = Orbit(OrbitSettings(field="uniform", uniform_acceleration_m_s2=[0, 0, 0])
                        ).kernel_parameters()
    l, v, vd = 9.0, 1.3, -0.2
    e = curved_element(l, 1e-4)
    rng = np.random.default_rng(11)
    ed, edd = rng.normal(scale=0.2, size=12), rng.normal(scale=0.02, size=12)
    f = forces(e, ed, edd, l, v, vd, tp=tp, ti=ti, fcode=fcode, fpar=fpar, want_jac=False)
    xg, wg = np.polynomial.legendre.leggauss(20)
    ref = np.zeros(12)
    out = np.zeros((3, 6))
    for xq, wq in zip(0.5 * (xg + 1), 0.5 * wg):
        interpolate_node(Vectors(e, ed, edd), 0, l, v, vd, xq, out)   # material r_ddot at xi
        ref += tp[0] * l * wq * np.kron(hermite(xq, l), out[2, :3])
    np.testing.assert_allclose(f["inertia"] + f["force"], ref, rtol=1e-11,
                               atol=1e-13 * np.abs(ref).max())
