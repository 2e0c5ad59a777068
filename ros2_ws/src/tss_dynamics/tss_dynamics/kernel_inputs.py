"""The named structures the ANCF-ALE Numba kernels take, defined once.

Every kernel input that used to be a positional argument or a raw index into an
anonymous array is a field of one of these named tuples (Numba types a named tuple
by its fields, passes it by value with no overhead, and caches functions that take
one; a change of a field list here changes the kernel-source hash of
:mod:`tss_dynamics.jit`).  The arrays inside stay mutable: a kernel writes into
``State.q`` or ``Factorisation.ab`` as before.

Layout of the system vector (:class:`KernelLayout`, from
:meth:`tss_dynamics.tether.Layout.kernel_layout`), the tether and orbit parameters
(:class:`TetherParams`, :class:`Field`), the Jacobian weights (:class:`Weights`), the
vectors of one configuration (:class:`Vectors`), the assembled outputs
(:class:`SystemOut`, :class:`ElementOut`), the system description
(:class:`System`), the integrator state (:class:`State`), the step settings
(:class:`Controls`) and the kept factorisation (:class:`Factorisation`).
"""

from __future__ import annotations

from collections import namedtuple

KernelLayout = namedtuple("KernelLayout", ["master", "master_coords", "lam_master", "node0",
                                           "n_nodes", "lam_sub", "sub", "sub_coords", "size"])
"""Slots of the system vector (int): first slot of the master block, its coordinates,
master attachment multipliers, node 0, number of nodes, subsatellite attachment
multipliers, subsatellite block, its coordinates, total size."""

TetherParams = namedtuple("TetherParams", ["tp", "ti", "gx", "gw"])
"""Tether parameters ``tp`` (float, :data:`tss_dynamics.element.TP_RHOA` ...), flags
``ti`` (int, :data:`tss_dynamics.element.TI_LAW` ...) and Gauss points ``gx`` and
weights ``gw`` on [0, 1]."""

Field = namedtuple("Field", ["code", "par"])
"""Orbit field code and parameter vector (:func:`tss_dynamics.orbit.field_rows`)."""

Weights = namedtuple("Weights", ["cM", "cK", "cC", "lamc"])
"""Jacobian weights ``cM d/da + cK d/dq + cC d/dv`` of the coordinate rows and the
weight ``lamc = 1 + alpha`` of the multiplier columns."""

Vectors = namedtuple("Vectors", ["q", "qd", "qdd"])
"""System (or element) coordinates, rates and second rates of one configuration."""

SystemOut = namedtuple("SystemOut", ["fin", "fout", "phi", "ab", "ngp"])
"""Outputs of an assembly: inertial force ``M a``, the rest ``F`` [N], constraint
residual ``Phi`` [m], band Jacobian and Gauss-point axial forces [N]."""

ElementOut = namedtuple("ElementOut", ["fin", "fout", "jac", "ngp"])
"""Outputs of one element: ``M e_ddot``, ``f`` (12) [N], Jacobian (12 x 12) and the
axial force at its Gauss points [N]."""

ElementScratch = namedtuple("ElementScratch", ["w4", "v3", "m3", "h6", "x6"])
"""Scratch rows of the element kernels (:func:`tss_dynamics.element.element_workspace`)."""

ConstantTables = namedtuple("ConstantTables", ["tab", "m4", "j0"])
"""Precomputed data of the constant-length elements
(:func:`tss_dynamics.element_constant.constant_tables`)."""

ChainWorkspace = namedtuple("ChainWorkspace", ["scr", "out", "tables", "tinfo"])
"""Scratch of :func:`tss_dynamics.tether.assemble_chain`: the element scratch
(:class:`~tss_dynamics.kernel_inputs.ElementScratch`), one element's outputs
(:class:`~tss_dynamics.kernel_inputs.ElementOut`), the constant-element tables
(:class:`~tss_dynamics.kernel_inputs.ConstantTables`) and ``tinfo = [tables valid,
their element length (m)]``."""

System = namedtuple("System", ["lay", "dyn", "tether", "field", "kinds", "bpar"])
"""What the integrator integrates: :class:`KernelLayout`, the code of every slot
(``tss_dynamics.assembly.DOF_*``), :class:`TetherParams`, :class:`Field`, the body
kinds (master, subsatellite) and their parameter rows
(:data:`tss_dynamics.satellite.BODY_PARAMETERS`; the rigid bodies' integrator memory in
``bpar[:, 8:12]`` is updated by the kernels)."""

State = namedtuple("State", ["q", "qd", "qdd", "fn", "lengths", "ngp"])
"""Integrator state, updated in place: system vectors, ``F_n`` of the last step,
element lengths [m] (winch element first) and Gauss-point axial forces [N]."""

Controls = namedtuple("Controls", ["alpha", "tol", "max_iterations", "max_age",
                                   "insert_length", "merge_length", "min_length",
                                   "t_cmd", "v_cmd", "a_cmd", "max_tension_change",
                                   "snap_floor"])
"""Settings of :func:`tss_dynamics.integrator.hht_steps`: HHT ``alpha``, the relative
Newton tolerance, the most Newton iterations, the largest Jacobian age in steps (0:
a fresh Jacobian at every iteration), the insertion and merge lengths and the smallest
winch-element length [m], the winch law ``v(t) = v_cmd + a_cmd (t - t_cmd)`` [s, m/s,
m/s^2], the largest axial-force change per step [N] (0: no limit) and the smallest step
that limit may ask for [s]."""

Material = namedtuple("Material", ["ea", "c", "ej", "law", "hw", "axial", "bending"])
"""The tether constants of one point's visco-elastic force
(:func:`tss_dynamics.element_elastic.material`, read once per element): axial stiffness
EA [N], damping c [N s], bending stiffness EJ [N m^2], material law code, half-width h of
the smoothed kink [N], axial forces on, bending on (scalars only: no reference counting)."""

Factorisation = namedtuple("Factorisation", ["ab", "ipiv", "jinfo"])
"""The kept Newton factorisation: band storage, pivots and ``jinfo = [valid, its step
h, its age in steps, pivoted, p of the master (4), p of the subsatellite (4)]``."""

# ---------------------------------------------------------------- array layouts
TP_RHOA, TP_EA, TP_C, TP_EJ, TP_HW = range(5)
"""Slots of the tether parameter vector ``tp`` (:func:`tss_dynamics.element.tether_parameters`):
mass per length [kg/m], axial stiffness EA [N], damping c [N s], bending stiffness EJ
[N m^2], half-width of the smoothed tension-only kink [N]."""
TI_LAW, TI_AXIAL, TI_BENDING = range(3)
"""Slots of the tether flags ``ti``: material law code, axial forces on, bending on."""

# Rows of the element scratch (ElementScratch): 4-vectors per shape function in ``w4``,
(W_S, W_SX, W_SXX, W_SXXX, W_SD, W_SDD, W_G, W_GD, W_GDD, W_P) = range(10)
# 3-vectors in ``v3``,
(V_R, V_RD, V_ACC, V_ACCM, V_A1, V_A1D, V_B1, V_FA, V_T, V_WV, V_GBA, V_GBB) = range(12)
# 3 x 3 matrices in ``m3``.
M_AR, M_AV, M_K1, M_K2, M_HAA, M_HAB, M_HBB = range(7)

# ---------------------------------------------------------------- HHT step
StepCoefficients = namedtuple("StepCoefficients", ["h", "alpha", "beta", "gamma", "bh2", "gh",
                                                   "cphi"])
"""HHT-alpha coefficients of one step size (:func:`tss_dynamics.hht_step.step_coefficients`):
``h`` [s], ``alpha``, ``beta = (1 - alpha)^2 / 4``, ``gamma = (1 - 2 alpha) / 2``,
``beta h^2`` [s^2], ``gamma h`` [s] and the constraint-row scale ``1 / (beta h^2)``."""

StepWork = namedtuple("StepWork", ["new", "out", "rhs", "dlast", "ws", "lengths"])
"""Scratch of one HHT step: the iterate (:class:`Vectors`), its assembly
(:class:`SystemOut`, sharing the band storage of the kept :class:`Factorisation`), the
Newton right-hand side and last correction, the chain workspace and the element
lengths at the end of the step [m]."""

STATUS_DONE, STATUS_INSERT, STATUS_MERGE, STATUS_RETRIEVED, STATUS_FAILED = range(5)
"""Return codes of :func:`tss_dynamics.integrator.hht_steps`: all steps done, a node
insertion or merge is due, the winch element would vanish, a step failed."""

(ST_STEPS, ST_ITERS, ST_RESID, ST_PHI, ST_LASTIT, ST_PIVOTED, ST_JACOBIANS,
 ST_REJECTED) = range(8)
"""Slots of the statistics array of :func:`tss_dynamics.integrator.hht_steps`: steps
done, Newton iterations, last relative residual, last ``|Phi|`` [m], iterations of the
last step, factorisations with row interchanges, Jacobian evaluations, steps rejected
by the acceptance tests (the counters are added to)."""
