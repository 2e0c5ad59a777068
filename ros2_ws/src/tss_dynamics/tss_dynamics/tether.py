"""The tether as a chain of ANCF-ALE elements, and where its unknowns sit (physics.md §3).

Node 0 is the winch exit on the master (Eulerian: its arc length ``x1(t)`` moves with
``x1_dot = -v``), node N is attached to the subsatellite.  Only element 0, the winch
element, has a variable length; every other element keeps its unstretched length.
When the winch element grows past ``insert_length_m`` a node is inserted inside it at
``element_length_m`` from its material end (:func:`split_winch_element`); on retrieval,
below ``merge_length_m`` it is merged with its neighbour (:func:`merge_winch_element`,
the mirror image, in this file too).

Splitting is exact: Hermite data of a cubic at an interior point rebuild the same cubic
on both parts, and the material rates of the new node make the new velocity field the
old one, so mass and momentum are conserved to rounding.  Merging replaces two cubics
by one through the outer nodes: mass (``rhoA`` times the summed lengths) is exact,
momentum changes at the order of the interpolation error.

The system vector (positions, rates, multipliers) is ordered for a banded Jacobian:
master body, master attachment multipliers, node 0, ..., node N, subsatellite
attachment multipliers, subsatellite body (:class:`Layout`).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares
from tss_dynamics.jit import njit

from tss_dynamics.banded import KV
from tss_dynamics.element import element_integrals, element_kernel, element_workspace, interpolate_node
from tss_dynamics.element_constant import constant_element_kernel, constant_tables
from tss_dynamics.kernel_inputs import (TP_RHOA, ChainWorkspace, ConstantTables, ElementOut, Field,
                                        KernelLayout, Vectors)

NODE_DOF = 6
MIN_WINCH_LENGTH_M = 0.01
"""Length given to the winch element when the deployed length is shorter (L0 = 0) [m].
Physically the first centimetre of tether sits in the winch exit; it keeps every element
of finite length, and its mass (``rhoA`` times 1 cm) is negligible."""


class Layout:
    """Positions of the unknowns in the system vector.

    Parameters
    ----------
    n_nodes : int
        Tether nodes (elements + 1, at least 2).
    master_block, sub_block : int
        Slots of each body: coordinates plus internal multipliers (3 for a point mass).
    master_coords, sub_coords : int
        Coordinates of each body (the rest of its block are multipliers).
    """

    def __init__(self, n_nodes: int, master_block: int = 3, sub_block: int = 3,
                 master_coords: int | None = None, sub_coords: int | None = None):
        if n_nodes < 2:
            raise ValueError(f"a tether needs at least 2 nodes, got {n_nodes}")
        self.n_nodes = int(n_nodes)
        self.master_block = int(master_block)
        self.sub_block = int(sub_block)
        self.master_coords = self.master_block if master_coords is None else int(master_coords)
        self.sub_coords = self.sub_block if sub_coords is None else int(sub_coords)
        self.master = 0
        self.lam_master = self.master_block
        self.node0 = self.lam_master + 3
        self.lam_sub = self.node0 + NODE_DOF * self.n_nodes
        self.sub = self.lam_sub + 3
        self.size = self.sub + self.sub_block

    @property
    def n_elements(self) -> int:
        return self.n_nodes - 1

    def resized(self, n_nodes: int) -> "Layout":
        """The same layout with another number of nodes."""
        return Layout(n_nodes, self.master_block, self.sub_block,
                      self.master_coords, self.sub_coords)

    def kernel_layout(self) -> KernelLayout:
        """The slots for the kernels (:class:`~tss_dynamics.kernel_inputs.KernelLayout`)."""
        return KernelLayout(*(int(getattr(self, name)) for name in KernelLayout._fields))

    def dynamic_mask(self) -> np.ndarray:
        """True where the slot is a coordinate, False where it is a multiplier."""
        mask = np.ones(self.size, dtype=bool)
        mask[self.master + self.master_coords:self.master + self.master_block] = False
        mask[self.lam_master:self.lam_master + 3] = False
        mask[self.lam_sub:self.lam_sub + 3] = False
        mask[self.sub + self.sub_coords:self.sub + self.sub_block] = False
        return mask

    def nodes(self, vec: np.ndarray) -> np.ndarray:
        """View ``(n_nodes, 6)`` of the node block of a system vector: ``[r, r']`` per node."""
        return vec[self.node0:self.lam_sub].reshape(self.n_nodes, NODE_DOF)


@njit(cache=True)
def chain_workspace(n_gauss):
    """Scratch arrays of :func:`assemble_chain` (allocated once, reused every step; also
    called inside Numba code)."""
    return ChainWorkspace(element_workspace(),
                          ElementOut(np.zeros(12), np.zeros(12), np.empty((12, 12)),
                                     np.empty(max(n_gauss, 1))),
                          ConstantTables(np.zeros((n_gauss, 3, 4)), np.zeros((5, 4)),
                                         np.zeros((12, 12))),
                          np.zeros(2))


@njit(cache=True)
def prepare_tables(ws, l_c, tether, field, wts):
    """Fill the constant-element tables of a workspace for length ``l_c`` [m] and the
    Jacobian weights ``wts`` (see :func:`tss_dynamics.element_constant.constant_tables`)."""
    ok = constant_tables(l_c, tether, field, wts, ws.tables)
    ws.tinfo[0] = 1.0 if ok else 0.0
    ws.tinfo[1] = l_c


@njit(cache=True)
def assemble_chain(lay, vec, lengths, v, vd, tether, field, wts, want_jac, out, ws):
    """Add every element's forces (and Jacobian) to the system vectors (physics.md §3).

    Parameters
    ----------
    lay : KernelLayout
        Offset of node 0 in the system vector and number of nodes.
    vec : Vectors
        System coordinates, rates and second rates.
    lengths : ndarray, shape (n_nodes - 1,)
        Element lengths, winch element first [m].
    v, vd : float
        Pay-out velocity [m/s] and its rate [m/s^2] (act on element 0 only).
    tether, field : TetherParams, Field
        Tether, quadrature and orbit parameters (see
        :func:`tss_dynamics.element.element_kernel`).
    wts : Weights
        Jacobian weights.
    want_jac : bool
    out : SystemOut
        System inertial and force vectors ``fin``, ``fout`` and the band storage ``ab``
        (:mod:`tss_dynamics.banded`, when ``want_jac``), added to; ``ngp``, shape
        ``(n_nodes - 1, n_gauss)``: the axial force at every Gauss point [N].
    ws : ChainWorkspace
        :func:`chain_workspace`, with tables from :func:`prepare_tables` for the same
        weights (else every element takes the general kernel).
    """
    # every structure is unpacked once here, none in the loop (each extraction of an
    # array from a tuple is reference-counted)
    fin, fout, _, ab, ngp = out
    scr, eout, tables, tinfo = ws
    fe_in, fe_out, je, ng = eout
    nq = tether.gx.shape[0]
    fast_ok = tinfo[0] != 0.0
    l_c = tinfo[1]
    for k in range(lay.n_nodes - 1):
        b = lay.node0 + 6 * k
        if k > 0 and fast_ok and abs(lengths[k] - l_c) <= 1e-9 * l_c:
            constant_element_kernel(vec, b, l_c, tether, field, tables, wts, want_jac, scr,
                                    eout)
        else:
            vk = v if k == 0 else 0.0
            vdk = vd if k == 0 else 0.0
            element_kernel(vec, b, lengths[k], vk, vdk, tether, field, wts, want_jac, scr,
                           eout)
        for i in range(12):
            fin[b + i] += fe_in[i]
            fout[b + i] += fe_out[i]
        for i in range(nq):
            ngp[k, i] = ng[i]
        if want_jac:
            for j in range(12):
                col = b + j
                for i in range(12):
                    ab[KV + i - j, col] += je[i, j]


@njit(cache=True)
def chain_integrals(lay, q, qd, lengths, v, tether, field, out):
    """Sum of :func:`tss_dynamics.element.element_integrals` over the chain
    (``lay``: :class:`~tss_dynamics.kernel_inputs.KernelLayout`).

    ``out`` (8,): ``[mass, px, py, pz, kinetic, strain, bending, hill potential]``
    [kg, kg m/s, J].
    """
    tmp = np.empty(8)
    for i in range(8):
        out[i] = 0.0
    for k in range(lay.n_nodes - 1):
        b = lay.node0 + 6 * k
        element_integrals(q[b:b + 12], qd[b:b + 12], lengths[k], v if k == 0 else 0.0,
                          tether, field, tmp)
        for i in range(8):
            out[i] += tmp[i]


def initial_lengths(length_m: float, element_length_m: float, merge_length_m: float) -> np.ndarray:
    """Element lengths of a tether of deployed length ``length_m``, winch element first.

    Full elements of ``element_length_m`` are laid from the subsatellite end; the rest
    is the winch element.  A rest below ``merge_length_m`` is joined to its neighbour
    (so the winch element is shorter than ``element_length_m + merge_length_m``), and a
    deployed length below :data:`MIN_WINCH_LENGTH_M` (e.g. L0 = 0) becomes one element
    of that length.

    Parameters
    ----------
    length_m, element_length_m, merge_length_m : float
        [m]

    Returns
    -------
    ndarray
        Element lengths [m].
    """
    if length_m < 0.0:
        raise ValueError(f"the deployed tether length cannot be negative, got {length_m} m")
    if length_m <= MIN_WINCH_LENGTH_M:
        return np.array([MIN_WINCH_LENGTH_M])
    n_full = int(np.floor(length_m / element_length_m + 1e-12))
    rest = length_m - n_full * element_length_m
    if rest < merge_length_m and n_full >= 1:
        n_full -= 1
        rest += element_length_m
    if rest < MIN_WINCH_LENGTH_M:
        rest = MIN_WINCH_LENGTH_M
    return np.array([rest] + [element_length_m] * n_full)


def split_winch_element(layout: Layout, vectors, lengths, element_length_m, v, vd):
    """Insert a node in the winch element at ``element_length_m`` from its material end.

    Parameters
    ----------
    layout : Layout
    vectors : sequence of ndarray
        ``(q, qd, qdd)`` system vectors; multiplier and body slots are carried over.
    lengths : ndarray
        Element lengths, winch element first [m].
    element_length_m : float
        Length of the new constant element [m] (below the winch element's).
    v, vd : float
        Pay-out velocity [m/s] and rate [m/s^2] at this instant.

    Returns
    -------
    (layout, vectors, lengths)
        New layout with one node more, the new vectors and lengths.
    """
    l0 = float(lengths[0])
    if not l0 > element_length_m:
        raise ValueError("the winch element is shorter than the element to split off")
    q, qd, qdd = vectors
    b = layout.node0
    xi = (l0 - element_length_m) / l0
    node = np.empty((3, NODE_DOF))
    interpolate_node(Vectors(q, qd, qdd), b, l0, v, vd, xi, node)
    new_layout = layout.resized(layout.n_nodes + 1)
    out = []
    cut = layout.node0 + NODE_DOF   # after node 0
    for vec, row in zip((q, qd, qdd), node):
        out.append(np.concatenate([vec[:cut], row, vec[cut:]]))
    new_lengths = np.concatenate([[l0 - element_length_m, element_length_m], lengths[1:]])
    return new_layout, out, new_lengths


def gauss_point_strains(layout: Layout, q, lengths, gx, element: int = 0) -> np.ndarray:
    """Axial strain ``|r'| - 1`` of an element (default the winch element) at the element
    coordinates ``gx``."""
    out = np.empty((3, NODE_DOF))
    zero = np.zeros_like(q)
    strains = np.empty(len(gx))
    b = layout.node0 + NODE_DOF * element
    for k, xi in enumerate(gx):
        interpolate_node(Vectors(q, zero, zero), b, float(lengths[element]), 0.0, 0.0,
                         float(xi), out)
        strains[k] = np.linalg.norm(out[0, 3:6]) - 1.0
    return strains


def unstretch_slopes(layout: Layout, q, nodes, max_strain: float) -> int:
    """Shorten the slope ``r'`` of each of ``nodes`` to at most ``1 + max_strain``.

    Used when a node is inserted in the winch element, with ``max_strain`` the largest
    strain at that element's Gauss points (or 0 if it was slack at all of them).  A long
    element (up to ``insert_length_m``) can hold a stretched region between a node and
    its first Gauss point that no quadrature point sees: with the tension-only law it
    carries no force and no energy, so nothing resists it, and in a slack tether it
    grows (+22 % at the winch exit of ``slack-ramp-from-rest`` before the first
    insertion).  The split's shorter elements sample it, and the exact restriction of
    the cubic turns it into a force the discrete tether never had: about 700 N in the
    first step after the insertion, a spurious snap.  Capped at what the element's own
    quadrature saw, the new elements carry what the element they replace carried.  In a
    taut tether the strain varies smoothly, and the cap is met or changes a slope by the
    strain gradient over a Gauss-point spacing (about 1e-8 on the default tether).

    Parameters
    ----------
    layout : Layout
    q : ndarray
        System coordinates, changed in place.
    nodes : iterable of int
        Tether node indices (0: the winch exit).
    max_strain : float
        Largest allowed ``|r'| - 1`` [-]; a negative value counts as 0.

    Returns
    -------
    int
        Slopes shortened.
    """
    cap = 1.0 + max(0.0, float(max_strain))
    changed = 0
    for k in nodes:
        b = layout.node0 + NODE_DOF * k + 3
        norm = float(np.linalg.norm(q[b:b + 3]))
        if norm > cap:
            q[b:b + 3] *= cap / norm
            changed += 1
    return changed


SPLIT_STRAIN_TOLERANCE = 1e-6
"""Strain [-] by which a Gauss point of the two elements of a split may exceed what the
split (or merged) elements' own Gauss points saw before :func:`relax_slopes` acts (``EA`` times
it: 0.024 N on the default tether); a taut split exceeds it by about 1e-8 and is left
exactly as it is."""
SLOPE_CHANGE_WEIGHT = 1e-4
"""Weight of the slope change against the strain excess in :func:`relax_slopes` [-]:
of the slopes that clear the excess, the one nearest the old is taken."""


def relax_slopes(layout: Layout, q, lengths, gx, max_strain: float, node: int = 1) -> bool:
    """Adjust the slopes ``r'`` of a node and of the node after it (after a split: the
    inserted node; after a merge: the winch exit, ``node = 0``) so that no Gauss point of
    the elements they bound is strained beyond ``max_strain`` (the largest strain the
    replaced elements' own Gauss points saw; a negative value counts as 0).

    A long winch element in a slack heap is folded (``|r'|`` from near 0 to above 1
    within it) and can hold a stretched region *between* its Gauss points, which no
    quadrature point sees (``slack-ramp-from-rest`` at 625 s: +4.6 % strain between the
    points of a 45 m element whose points are all compressed).  The exact split hands
    that region to a Gauss point of a shorter element, and even with the nodal slopes
    capped (:func:`unstretch_slopes`) one new point was at +1.1 % (266 N), and at 925 s
    one at +2.6 % in the middle of the new element (212 N): spurious snaps where the
    element carried nothing, which the lumped model of the same run does not have.  A
    merge of a folded 1 m winch element with its compressed 10 m neighbour did the same
    inside the merged cubic (+31 %, 7.2 kN at a Gauss point; the nodes then whipped at
    470 m/s and Newton failed), with both nodal slopes already capped.  The
    positions stay as they are; only the two slopes move, by the least that clears the
    excess (``least_squares`` on the strain excesses plus :data:`SLOPE_CHANGE_WEIGHT`
    times the slope change: 1.4 % and 5 % in those examples).  Nothing happens unless a
    point exceeds ``max_strain`` by :data:`SPLIT_STRAIN_TOLERANCE`.

    Parameters
    ----------
    layout : Layout
        The layout after the split.
    q : ndarray
        System coordinates after the split, changed in place.
    lengths : ndarray
        Element lengths after the split [m].
    gx : ndarray
        Gauss points on ``[0, 1]``.
    max_strain : float
        Largest allowed Gauss-point strain [-].
    node : int
        The first node whose slope may move (1 after a split: the inserted node between
        the new winch element and the new element; 0 after a merge).

    Returns
    -------
    bool
        Whether the slopes were changed.
    """
    cap = max(0.0, float(max_strain))
    n_elements = layout.n_nodes - 1
    elements = [e for e in (node - 1, node, node + 1) if 0 <= e < n_elements]
    slots = [layout.node0 + NODE_DOF * k + 3 for k in (node, node + 1) if k < layout.n_nodes]

    def strains():
        return np.concatenate([gauss_point_strains(layout, q, lengths, gx, e) for e in elements])

    if strains().max() <= cap + SPLIT_STRAIN_TOLERANCE:
        return False
    old = np.concatenate([q[b:b + 3] for b in slots])

    def put(x):
        for i, b in enumerate(slots):
            q[b:b + 3] = x[3 * i:3 * i + 3]

    def residual(x):
        put(x)
        return np.concatenate([np.maximum(0.0, strains() - cap), SLOPE_CHANGE_WEIGHT * (x - old)])

    # central differences: a slope component that the strains depend on only through its
    # square (out of plane, in a planar run) has a zero gradient and stays where it is
    put(least_squares(residual, old, jac="3-point", xtol=1e-14, ftol=1e-14, gtol=1e-14).x)
    return True


def merge_winch_element(layout: Layout, vectors, lengths, v=0.0, tether=None,
                        conserve_momentum=True, max_strain=None, relax=False):
    """Merge the winch element with its neighbour by removing node 1.

    The merged cubic goes through node 0 and node 2; the tether's mass is kept exactly.
    The mirror image of :func:`split_winch_element` and :func:`unstretch_slopes`: with
    ``max_strain`` (the largest strain the two old elements' Gauss points saw) the
    merged element's two nodal slopes are capped at ``1 + max(0, max_strain)`` before
    the momentum correction, so that the merged cubic cannot hand a slack tether a
    stretch the discrete tether did not carry (a spurious snap); a taut tether meets
    the cap.
    With ``conserve_momentum`` (and ``tether`` given) the rate of the exit slope
    ``r0'`` is corrected so that the linear momentum of the merged element (material
    velocity ``S e_dot + S_dot e``) equals that of the two elements it replaces: it
    enters the momentum only through ``int rhoA S_2 dx = rhoA l^2 / 12``, so
    ``delta r0'_dot = 12 delta p / (rhoA l^2)``.  Without it the momentum changes at the
    order of the interpolation error.

    Parameters
    ----------
    layout : Layout
    vectors : sequence of ndarray
        ``(q, qd, qdd)``.
    lengths : ndarray
        Element lengths [m].
    v : float
        Pay-out velocity [m/s] (negative on retrieval).
    tether : TetherParams, optional
        Tether and quadrature parameters (needed for ``conserve_momentum``).
    conserve_momentum : bool
    max_strain : float, optional
        Cap of the merged element's nodal slopes, ``|r'| - 1`` [-].
    relax : bool
        Also relax the slopes against the Gauss-point strains (needs ``max_strain`` and
        ``tether``).

    Returns
    -------
    (layout, vectors, lengths)
        New layout with one node fewer, the new vectors and lengths.
    """
    if layout.n_nodes < 3:
        raise ValueError("the winch element has no neighbour to merge with")
    cut = layout.node0 + NODE_DOF
    out = [np.concatenate([vec[:cut], vec[cut + NODE_DOF:]]) for vec in vectors]
    new_lengths = np.concatenate([[lengths[0] + lengths[1]], lengths[2:]])
    new_layout = layout.resized(layout.n_nodes - 1)
    if max_strain is not None:
        unstretch_slopes(new_layout, out[0], (0, 1), max_strain)
        if relax and tether is not None:
            relax_slopes(new_layout, out[0], new_lengths, tether.gx, max_strain, node=0)
    if conserve_momentum and tether is not None:
        q, qd = vectors[0], vectors[1]
        b = layout.node0
        tmp = np.zeros(8)
        no_field = Field(2, np.zeros(6))    # uniform, zero: momentum only
        p_old = np.zeros(3)
        for k, vk in ((0, v), (1, 0.0)):
            element_integrals(q[b + 6 * k:b + 6 * k + 12], qd[b + 6 * k:b + 6 * k + 12],
                              float(lengths[k]), vk, tether, no_field, tmp)
            p_old += tmp[1:4]
        element_integrals(out[0][b:b + 12], out[1][b:b + 12], float(new_lengths[0]), v,
                          tether, no_field, tmp)
        l = float(new_lengths[0])
        out[1][b + 3:b + 6] += 12.0 * (p_old - tmp[1:4]) / (tether.tp[TP_RHOA] * l * l)
    return new_layout, out, new_lengths
