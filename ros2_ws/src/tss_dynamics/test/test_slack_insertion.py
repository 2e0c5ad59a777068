"""A node inserted into (or merged out of) a slack winch element does not create a force (issues 12, 18).

A long slack element can hold a stretch between a node and its first Gauss point that
no quadrature point sees (it carries no force and no energy); the exact restriction of
the cubic at a split would hand it to the shorter new elements as a spurious snap
(about 700 N on ``slack-ramp-from-rest``; the lumped-mass model of the same run, whose
segments have no hidden interior, carries nothing there).  The split caps the nodal
slopes at the largest strain the old element's Gauss points saw
(:func:`tss_dynamics.tether.unstretch_slopes`); a stretch hidden *inside* the element,
which lands between the nodes of the new elements, is cleared by turning the slopes of
the new node and the next one (:func:`tss_dynamics.tether.relax_slopes`); a merge
relaxes the exit slope and the next one the same way.
"""

import numpy as np
import pytest

from tss_common.scenario import TetherSettings
from tss_dynamics.element import gauss_legendre_01, tether_parameters
from tss_dynamics.kernel_inputs import TetherParams
from tss_dynamics.tether import (Layout, gauss_point_strains, relax_slopes, split_winch_element,
                                unstretch_slopes)

GX, GW = gauss_legendre_01(5)


def default_tether() -> TetherParams:
    """The default tether's kernel parameters with the 5 Gauss points."""
    tp, ti = tether_parameters(TetherSettings())
    return TetherParams(tp, ti, GX, GW)


def one_element(r0, d0, r1, d1):
    lay = Layout(2)
    q = np.zeros(lay.size)
    b = lay.node0
    q[b:b + 12] = np.concatenate([r0, d0, r1, d1])
    return lay, q


def test_a_hidden_stretch_at_the_exit_of_a_slack_element_is_not_handed_on():
    # a 45 m element folded back to 14 m behind the exit, its exit slope 22 % long:
    # slack at every Gauss point
    lay, q = one_element(np.zeros(3), np.array([1.22, 0.0, 0.0]), np.array([-10.0, -10.0, 0.0]),
                         np.array([-0.5, -0.5, 0.0]))
    lengths = np.array([45.0])
    seen = gauss_point_strains(lay, q, lengths, GX)
    assert seen.max() <= 0.0
    zeros = np.zeros_like(q)
    new_lay, (nq, _, _), new_lengths = split_winch_element(lay, (q, zeros, zeros), lengths, 30.0, 0.0, 0.0)
    assert gauss_point_strains(new_lay, nq, new_lengths, GX).max() > 0.05  # the exact split reveals it
    assert unstretch_slopes(new_lay, nq, (0, 1), float(seen.max())) >= 1
    assert gauss_point_strains(new_lay, nq, new_lengths, GX).max() <= 1e-12


def test_a_uniformly_stretched_taut_element_is_split_exactly():
    eps = 2e-4
    lay, q = one_element(np.zeros(3), np.array([0.0, 0.0, 1.0 + eps]), np.array([0.0, 0.0, 45.0 * (1 + eps)]),
                         np.array([0.0, 0.0, 1.0 + eps]))
    lengths = np.array([45.0])
    seen = gauss_point_strains(lay, q, lengths, GX)
    assert seen == pytest.approx(eps, abs=1e-12)
    zeros = np.zeros_like(q)
    new_lay, (nq, _, _), new_lengths = split_winch_element(lay, (q, zeros, zeros), lengths, 30.0, 0.0, 0.0)
    before = nq.copy()
    assert unstretch_slopes(new_lay, nq, (0, 1), float(seen.max())) == 0
    assert np.array_equal(nq, before)


def test_no_spurious_snap_at_the_first_insertion_of_a_slack_deployment():
    from tss_common.scenario import load_scenario
    from tss_dynamics.deployment import make_law
    from tss_dynamics.models import make_model

    sc = load_scenario("slack-ramp-from-rest", {"end_time_s": 330.0})
    law = make_law(sc)
    m = make_model(sc, "ancf", initial_velocity=law.velocity(0.0))
    t, peak = 0.0, 0.0
    while m.insertions == 0 and t < 330.0:
        t = round(t + 0.1, 10)
        m.advance(t, law.velocity(t - 0.1), (law.velocity(t) - law.velocity(t - 0.1)) / 0.1)
    assert m.insertions == 1 and t == pytest.approx(325.0, abs=0.2)  # the 45 m winch element splits
    s = m.snapshot()
    assert s.deployed_length - s.distance > 30.0  # a heap: 45 m paid out, the ends 12 m apart
    for _ in range(10):  # the second after the split
        peak = max(peak, float(np.max(m.snapshot().axial_force)))
        t = round(t + 0.1, 10)
        m.advance(t, law.velocity(t - 0.1), 0.0)
    assert peak < 1.0  # newtons; the exact split gave 688 N


# The first three elements of ``slack-ramp-from-rest`` at 924.9 s, just before the 5th
# insertion (nodes 0..3: position, slope; a heap, every Gauss point of the 45 m winch
# element compressed).
HEAP_LENGTHS = np.array([44.980000000011806, 30.0, 30.0])
HEAP_NODES = np.array([
    [-8.2028061847784162e-01, 0.0, -1.9579190246800997e+00, -2.0935151988847231e-01, 0.0, -2.4515165227660232e-01],
    [-2.5609974166776492e+01, 0.0, -3.0099429547015770e+01, -4.7773792576283947e-01, 0.0, -6.5237748072035928e-01],
    [-3.6813500369320600e+01, 0.0, -4.6618494972283955e+01, 2.2115355194238590e-01, 0.0, 1.7905301096341353e-01],
    [-2.2873319464350921e+01, 0.0, -2.7800174694252643e+01, 5.7143199697324565e-01, 0.0, 8.0238096071869824e-01],
])


def test_a_stretch_hidden_inside_a_slack_element_is_not_handed_on():
    lay = Layout(4)
    q = np.zeros(lay.size)
    q[lay.node0:lay.node0 + 24] = HEAP_NODES.ravel()
    seen = float(gauss_point_strains(lay, q, HEAP_LENGTHS, GX).max())
    assert seen <= 0.0                                    # slack at every Gauss point
    zeros = np.zeros_like(q)
    new_lay, (nq, _, _), lengths = split_winch_element(lay, (q, zeros, zeros), HEAP_LENGTHS, 30.0, 0.0, 0.0)
    unstretch_slopes(new_lay, nq, (0, 1), seen)
    def worst(vec):
        return max(gauss_point_strains(new_lay, vec, lengths, GX, e).max() for e in (0, 1, 2))
    assert worst(nq) > 0.004             # the capped split still shows it: 0.43 %, 100 N at EA = 2.4e4 N
    before = nq.copy()
    assert relax_slopes(new_lay, nq, lengths, GX, seen)
    assert worst(nq) <= 1e-6             # at most 0.024 N
    slopes = [new_lay.node0 + 6 * k + 3 + i for k in (1, 2) for i in range(3)]
    others = np.setdiff1d(np.arange(nq.size), slopes)
    assert np.array_equal(nq[others], before[others])    # positions and other slopes untouched
    assert np.linalg.norm(nq[slopes] - before[slopes]) < 0.1


def test_a_taut_split_is_not_relaxed():
    eps = 2e-4
    lay, q = one_element(np.zeros(3), np.array([0.0, 0.0, 1.0 + eps]), np.array([0.0, 0.0, 45.0 * (1 + eps)]),
                         np.array([0.0, 0.0, 1.0 + eps]))
    lengths = np.array([45.0])
    seen = float(gauss_point_strains(lay, q, lengths, GX).max())
    zeros = np.zeros_like(q)
    new_lay, (nq, _, _), new_lengths = split_winch_element(lay, (q, zeros, zeros), lengths, 30.0, 0.0, 0.0)
    before = nq.copy()
    assert not relax_slopes(new_lay, nq, new_lengths, GX, seen)
    assert np.array_equal(nq, before)


def test_no_spurious_snap_at_the_first_five_insertions_of_a_slack_deployment():
    """Through 930 s of ``slack-ramp-from-rest`` (insertions at 325, 475, 625, 775 and
    925 s) no Gauss point carries a newton: before the slopes were relaxed the
    insertions at 625 and 925 s gave 266 N and 212 N (end tensions of 26 and 42 N in
    the bag), where the lumped model of the same run stays below 5 mN."""
    from tss_common.scenario import load_scenario
    from tss_dynamics.deployment import make_law
    from tss_dynamics.models import make_model

    sc = load_scenario("slack-ramp-from-rest")
    law = make_law(sc)
    m = make_model(sc, "ancf", initial_velocity=law.velocity(0.0))
    t, peak = 0.0, 0.0
    while t < 930.0:
        t = round(t + 0.1, 10)
        m.advance(t, law.velocity(t - 0.1), (law.velocity(t) - law.velocity(t - 0.1)) / 0.1)
        peak = max(peak, float(m.gauss_axial_forces().max()))
    assert m.insertions == 5
    assert peak < 1.0  # newtons


def two_elements(r0, d0, r1, d1, r2, d2):
    lay = Layout(3)
    q = np.zeros(lay.size)
    b = lay.node0
    q[b:b + 18] = np.concatenate([r0, d0, r1, d1, r2, d2])
    return lay, q


def test_merging_a_slack_winch_element_hands_on_no_hidden_stretch():
    """The mirror image at a merge (retrieval): a 30 m slack element whose far slope is
    22 % long, hidden from its Gauss points, behind a 0.9 m winch element that turns the
    tether round at the exit.  The merged cubic through the outer nodes shows that
    stretch at its last Gauss point (the exit slope now points the other way); capped at
    what the two old elements' Gauss points saw, it does not."""
    from tss_dynamics.tether import merge_winch_element

    ex = np.array([1.0, 0.0, 0.0])
    lay, q = two_elements(np.zeros(3), -ex, np.array([-0.3, 0.2, 0.0]), ex,
                          np.array([-0.2, 0.5, 0.0]), 1.22 * ex)
    lengths = np.array([0.9, 30.0])
    seen = max(gauss_point_strains(lay, q, lengths, GX, k).max() for k in (0, 1))
    assert seen <= 0.0                                   # slack at every Gauss point
    zeros = np.zeros_like(q)
    new_lay, (plain, _, _), new_lengths = merge_winch_element(
        lay, (q, zeros, zeros), lengths, conserve_momentum=False)
    assert gauss_point_strains(new_lay, plain, new_lengths, GX).max() > 0.05
    new_lay, (capped, _, _), _ = merge_winch_element(
        lay, (q, zeros, zeros), lengths, conserve_momentum=False, max_strain=float(seen))
    assert gauss_point_strains(new_lay, capped, new_lengths, GX).max() <= 1e-12


def test_merging_a_folded_winch_element_hides_no_stretch_inside_the_merged_element():
    """A merge during a retrieval into a heap (issue 12's reversal case at 10 m elements:
    +31 % inside the merged cubic, 7.2 kN at a Gauss point, the nodes then whipped at
    470 m/s): a 1 m winch element folded back behind the exit and a compressed 10 m
    neighbour, slack at every Gauss point of both.  The merged cubic through the outer
    nodes is stretched by 27 % between its nodes, where capping the two nodal slopes
    cannot reach; relaxing the slopes (``relax``, :func:`relax_slopes` from node 0) brings
    every Gauss point back to what the old elements saw, the positions untouched."""
    from tss_dynamics.tether import SPLIT_STRAIN_TOLERANCE, merge_winch_element

    lay, q = two_elements(np.zeros(3), np.array([-0.516, 0.0, -0.773]),
                          np.array([0.095, 0.0, 0.412]), np.array([-0.124, 0.0, 0.704]),
                          np.array([0.327, 0.0, 7.117]), np.array([-0.776, 0.0, -0.2]))
    lengths = np.array([1.0, 10.0])
    seen = max(gauss_point_strains(lay, q, lengths, GX, k).max() for k in (0, 1))
    assert seen <= 0.0                                   # slack at every Gauss point
    tether = default_tether()
    zeros = np.zeros_like(q)
    new_lay, (capped, _, _), new_lengths = merge_winch_element(
        lay, (q, zeros, zeros), lengths, tether=tether, conserve_momentum=False,
        max_strain=float(seen))
    assert gauss_point_strains(new_lay, capped, new_lengths, GX).max() > 0.2
    _, (relaxed, _, _), _ = merge_winch_element(
        lay, (q, zeros, zeros), lengths, tether=tether, conserve_momentum=False,
        max_strain=float(seen), relax=True)
    assert gauss_point_strains(new_lay, relaxed, new_lengths, GX).max() <= SPLIT_STRAIN_TOLERANCE
    b = new_lay.node0
    for k in range(new_lay.n_nodes):                    # the positions stay where they were
        np.testing.assert_array_equal(relaxed[b + 6 * k:b + 6 * k + 3], capped[b + 6 * k:b + 6 * k + 3])


def test_merging_a_uniformly_stretched_taut_tether_leaves_the_slopes():
    from tss_dynamics.tether import merge_winch_element

    eps, ez = 2e-4, np.array([0.0, 0.0, 1.0])
    lay, q = two_elements(np.zeros(3), (1 + eps) * ez, 0.9 * (1 + eps) * ez, (1 + eps) * ez,
                          30.9 * (1 + eps) * ez, (1 + eps) * ez)
    lengths = np.array([0.9, 30.0])
    seen = max(gauss_point_strains(lay, q, lengths, GX, k).max() for k in (0, 1))
    assert seen == pytest.approx(eps, abs=1e-12)
    zeros = np.zeros_like(q)
    _, (plain, _, _), _ = merge_winch_element(lay, (q, zeros, zeros), lengths,
                                              conserve_momentum=False)
    _, (capped, _, _), _ = merge_winch_element(lay, (q, zeros, zeros), lengths,
                                               conserve_momentum=False, max_strain=float(seen))
    assert np.array_equal(plain, capped)
    tether = default_tether()
    _, (relaxed, _, _), _ = merge_winch_element(lay, (q, zeros, zeros), lengths, tether=tether,
                                                conserve_momentum=False, max_strain=float(seen),
                                                relax=True)
    assert np.array_equal(plain, relaxed)               # a taut merge is left exactly as it is
