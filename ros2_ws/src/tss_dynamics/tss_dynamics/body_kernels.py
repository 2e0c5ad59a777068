"""Numba kernels of the end bodies: equations of motion, attachment constraints and
their exact Jacobians (physics.md §4; the equations are derived in the module docstring
of :mod:`tss_dynamics.satellite` and in ``docs/attitude.md``).

:func:`body_kernel` dispatches on the body ``kind``: :func:`_point_kernel` for a point
mass, for a rigid body :func:`_rigid_terms` (the kinematic and torque terms of the
state), :func:`_rotation_residual`, :func:`_rotation_jacobian` and, for the
``two_body`` field, :func:`_torque_position_jacobian`.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from tss_dynamics.jit import njit

from tss_dynamics.banded import KV
from tss_dynamics.orbit import field_terms

BODY_POINT_MASS = 0
BODY_RIGID = 1
BODY_PARAMETERS = 15
"""Length of a body's parameter row: ``[mass, dx, dy, dz, Jx, Jy, Jz, 0, s0, s1, s2, s3,
Fx, Fy, Fz]``; ``s = alpha p_ddot_n`` is the integrator's memory of a rigid body (see
:func:`body_kernel`), kept and updated by :func:`tss_dynamics.integrator.hht_steps`;
``F`` an external force at the centre of mass, orbital frame [N] (the disturbance of
:mod:`tss_dynamics.dispersion`, set by the model between steps)."""
BP_FORCE = 12
"""First slot of the external force ``F`` in a body's parameter row."""

BP_MASS = 0
"""Slot of the mass [kg] in a body's parameter row."""
BP_OFFSET = 1
"""First slot of the attachment offset ``d`` (3) [m]."""
BP_INERTIA = 4
"""First slot of the principal moments ``Jx, Jy, Jz`` [kg m^2]."""
BP_MEMORY = 8
"""First slot of the integrator memory ``s = alpha p_ddot_n`` (4) [1/s^2]."""


@njit(cache=True)
def a_matrix(p, A):
    """``A(p)`` (body -> orbital axes) of Euler parameters ``p`` into ``A``."""
    e0, e1, e2, e3 = p[0], p[1], p[2], p[3]
    s = e0 * e0 - e1 * e1 - e2 * e2 - e3 * e3
    A[0, 0] = s + 2.0 * e1 * e1
    A[1, 1] = s + 2.0 * e2 * e2
    A[2, 2] = s + 2.0 * e3 * e3
    A[0, 1] = 2.0 * (e1 * e2 - e0 * e3)
    A[1, 0] = 2.0 * (e1 * e2 + e0 * e3)
    A[0, 2] = 2.0 * (e1 * e3 + e0 * e2)
    A[2, 0] = 2.0 * (e1 * e3 - e0 * e2)
    A[1, 2] = 2.0 * (e2 * e3 - e0 * e1)
    A[2, 1] = 2.0 * (e2 * e3 + e0 * e1)


@njit(cache=True)
def _gmat(p, G):
    """``G(p) = [-e, e0 I - [e]x]`` (3 x 4); ``G(p) y = -G(y) p``."""
    e0, e1, e2, e3 = p[0], p[1], p[2], p[3]
    G[0, 0] = -e1
    G[1, 0] = -e2
    G[2, 0] = -e3
    G[0, 1] = e0
    G[0, 2] = e3
    G[0, 3] = -e2
    G[1, 1] = -e3
    G[1, 2] = e0
    G[1, 3] = e1
    G[2, 1] = e2
    G[2, 2] = -e1
    G[2, 3] = e0


@njit(cache=True)
def _skew(v, S):
    S[0, 0] = 0.0
    S[1, 1] = 0.0
    S[2, 2] = 0.0
    S[0, 1] = -v[2]
    S[0, 2] = v[1]
    S[1, 0] = v[2]
    S[1, 2] = -v[0]
    S[2, 0] = -v[1]
    S[2, 1] = v[0]


@njit(cache=True)
def _dav(p, v, sign, D):
    """Exact ``d(A(p) v)/dp`` (``sign = 1``) or ``d(A(p)^T v)/dp`` (``sign = -1``), 3 x 4.

    ``A^(T) v = (e0^2 - e.e) v + 2 e (e.v) +- 2 e0 (e x v)``.
    """
    e0 = p[0]
    e = p[1:4]
    ev = e[0] * v[0] + e[1] * v[1] + e[2] * v[2]
    exv0 = e[1] * v[2] - e[2] * v[1]
    exv1 = e[2] * v[0] - e[0] * v[2]
    exv2 = e[0] * v[1] - e[1] * v[0]
    D[0, 0] = 2.0 * (e0 * v[0] + sign * exv0)
    D[1, 0] = 2.0 * (e0 * v[1] + sign * exv1)
    D[2, 0] = 2.0 * (e0 * v[2] + sign * exv2)
    for i in range(3):
        for j in range(3):
            D[i, 1 + j] = 2.0 * (e[i] * v[j] - v[i] * e[j])
        D[i, 1 + i] += 2.0 * ev
    # -+ 2 e0 [v]x  (d(e x v)/de = -[v]x)
    D[0, 2] += -sign * 2.0 * e0 * -v[2]
    D[0, 3] += -sign * 2.0 * e0 * v[1]
    D[1, 1] += -sign * 2.0 * e0 * v[2]
    D[1, 3] += -sign * 2.0 * e0 * -v[0]
    D[2, 1] += -sign * 2.0 * e0 * -v[1]
    D[2, 2] += -sign * 2.0 * e0 * v[0]


@njit(cache=True)
def _atv(A, v, out):
    for i in range(3):
        out[i] = A[0, i] * v[0] + A[1, i] * v[1] + A[2, i] * v[2]


@njit(cache=True)
def _cross(a, b, out):
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]



@njit(cache=True)
def body_kernel(kind, bp, slots, vec, field, wts, want_jac, out):
    """Body equations and attachment constraint of one end body (physics.md §4).

    Adds into the system vectors: the body rows (``fin`` inertial, ``fout`` the rest;
    the multiplier force is ``Phi_q^T lambda``), ``+lambda`` on the attached node's
    position rows, the constraint residuals ``Phi`` on the multiplier slots (``phi``)
    and, if ``want_jac``, the exact Jacobian ``cM d/da + cK d/dq + cC d/dv`` of the
    coordinate rows (multiplier columns weighted by ``lamc``; the ``p``-dependence of a
    rigid body's inertial term by ``cK / lamc = beta h^2``, as ``fin`` is not weighted
    by ``1 + alpha``) and ``Phi_q`` in the constraint rows, in band storage.

    Parameters
    ----------
    kind : int
        :data:`BODY_POINT_MASS` or :data:`BODY_RIGID`.
    bp : ndarray, shape (15,)
        Parameter row ``[mass (kg), offset (m, 3), Jx, Jy, Jz (kg m^2), 0, s (4), F (N, 3)]``
        (slots :data:`BP_MASS`, :data:`BP_OFFSET`, :data:`BP_INERTIA`,
        :data:`BP_MEMORY`, :data:`BP_FORCE`); ``s = alpha p_ddot_n`` [1/s^2], added to
        the Euler-parameter accelerations that the rigid body's mass matrix multiplies
        (0 outside HHT steps); ``F`` an external force on the centre of mass (orbital
        frame), independent of the state.
    slots : (int, int, int)
        Slots of the body block, of the attachment multipliers and of the attached
        node's position.
    vec : Vectors
        System vectors (multipliers in ``q``).
    field : Field
        Orbit field (:func:`tss_dynamics.orbit.field_terms`).
    wts : Weights
        Jacobian weights (``lamc = 1 + alpha``; ``cK = lamc beta h^2``).
    want_jac : bool
    out : SystemOut
        ``fin, fout, phi`` added to [N, N m, m]; ``ab`` band storage
        (:mod:`tss_dynamics.banded`), added to.
    """
    if kind == BODY_RIGID:
        _rigid_kernel(bp, slots, vec, field, wts, want_jac, out)
    else:
        _point_kernel(bp, slots, vec, field, wts, want_jac, out)


@njit(cache=True)
def body_gamma(kind, bp, q, qd, ib, il, rhs):
    """Right-hand side ``Phi_q q_ddot = gamma`` of the constraints at acceleration level.

    Point mass: 0.  Rigid body: the attachment ``gamma = 2 A(p_dot) d`` (``A(p) d`` is
    quadratic in ``p``) and the norm ``gamma = -p_dot . p_dot``; written into ``rhs``
    at the multiplier slots.
    """
    for i in range(3):
        rhs[il + i] = 0.0
    if kind != BODY_RIGID:
        return
    A = np.empty((3, 3))
    pd = qd[ib + 3:ib + 7]
    a_matrix(pd, A)
    d = bp[BP_OFFSET:BP_OFFSET + 3]
    for i in range(3):
        rhs[il + i] = 2.0 * (A[i, 0] * d[0] + A[i, 1] * d[1] + A[i, 2] * d[2])
    rhs[ib + 7] = -(pd[0] * pd[0] + pd[1] * pd[1] + pd[2] * pd[2] + pd[3] * pd[3])


@njit(cache=True, inline="always")
def _translation_residual(m, slots, vec, field, out, Ar, Av, fext):
    """Translation rows of a body (point mass or rigid): ``m a - m a_orb(r, v) - lambda -
    F`` on the body, ``+lambda`` on the attached node; fills the field Jacobians ``Ar``,
    ``Av``.  ``fext``: the external force ``F`` [N] (constant: no Jacobian)."""
    ib, il, ia = slots
    q, qd, qdd = vec
    fin = out.fin
    fout = out.fout
    fa = np.empty(3)
    field_terms(field.code, field.par, q[ib:ib + 3], qd[ib:ib + 3], fa, Ar, Av)
    for i in range(3):
        lam = q[il + i]
        fin[ib + i] += m * qdd[ib + i]
        fout[ib + i] += -m * fa[i] - lam - fext[i]
        fout[ia + i] += lam


@njit(cache=True, inline="always")
def _translation_jacobian(m, slots, wts, Ar, Av, ab):
    """Band entries of the translation rows and of ``dPhi/dr = -I``, ``dPhi/dr_node = I``."""
    ib, il, ia = slots
    cM, cK, cC, lamc = wts
    for i in range(3):
        for j in range(3):
            ab[KV + i - j, ib + j] += -m * (cK * Ar[i, j] + cC * Av[i, j])
        ab[KV, ib + i] += cM * m
        ab[KV + ib - il, il + i] -= lamc           # body rows, multiplier columns
        ab[KV + ia - il, il + i] += lamc           # node rows
        ab[KV + il - ib, ib + i] -= 1.0            # dPhi/dr
        ab[KV + il - ia, ia + i] += 1.0            # dPhi/dr_node


@njit(cache=True)
def _point_kernel(bp, slots, vec, field, wts, want_jac, out):
    """Point mass: ``m a - m a_orb(r, v) - lambda`` and ``Phi = r_node - r - d``."""
    ib, il, ia = slots
    q = vec.q
    m = bp[BP_MASS]
    Ar = np.empty((3, 3))
    Av = np.empty((3, 3))
    _translation_residual(m, slots, vec, field, out, Ar, Av, bp[BP_FORCE:BP_FORCE + 3])
    phi = out.phi
    for i in range(3):
        phi[il + i] = q[ia + i] - q[ib + i] - bp[BP_OFFSET + i]
    if not want_jac:
        return
    _translation_jacobian(m, slots, wts, Ar, Av, out.ab)


RigidTerms = namedtuple("RigidTerms", ["p", "pd", "x", "A", "G", "Om", "Wb", "wr", "wa", "Jwa",
                                       "rho", "s", "rn2", "u", "Ju", "uJu", "y", "DAd", "Jar",
                                       "px", "Ad"])
"""Terms of a rigid body's rotation rows at one state (:func:`_rigid_terms`; symbols of
the :mod:`tss_dynamics.satellite` docstring): ``p``, ``p_dot``, ``x = p_ddot + s``,
``A(p)``, ``G(p)``, the frame rate ``Omega`` and ``W_b = A^T Omega``, ``w_r``, ``w_a``,
``J w_a``, the nadir ``rho`` and the gravity-gradient factor ``s`` (with ``|rho|^2``),
``u = A^T rho``, ``J u``, ``u x J u``, the torque terms ``y``, ``d(A d)/dp``,
``J a_r`` (``a_r = 2 G x``), ``p . x`` and ``A d``."""


@njit(cache=True)
def _rigid_terms(bp, vec, ib, field):
    """The :class:`RigidTerms` of the body whose block starts at ``ib``."""
    q, qd, qdd = vec
    d = bp[BP_OFFSET:BP_OFFSET + 3]
    Jd = bp[BP_INERTIA:BP_INERTIA + 3]
    ip = ib + 3
    p = q[ip:ip + 4]
    pd = qd[ip:ip + 4]
    pa = qdd[ip:ip + 4]
    A = np.empty((3, 3))
    G = np.empty((3, 4))
    a_matrix(p, A)
    _gmat(p, G)
    w = field.par[0] if field.code != 2 else 0.0
    Om = np.zeros(3)
    Om[1] = -w
    Wb = np.empty(3)
    _atv(A, Om, Wb)
    # x = a + s: the acceleration the mass matrix multiplies (Arnold-Bruls form)
    x = np.empty(4)
    for j in range(4):
        x[j] = pa[j] + bp[BP_MEMORY + j]
    wr = np.zeros(3)
    ar = np.zeros(3)
    for i in range(3):
        for j in range(4):
            wr[i] += 2.0 * G[i, j] * pd[j]
            ar[i] += 2.0 * G[i, j] * x[j]
    wa = wr + Wb
    c = np.empty(3)
    _cross(Wb, wr, c)
    Jwa = Jd * wa
    gy = np.empty(3)
    _cross(wa, Jwa, gy)
    # gravity gradient: u = A^T rho, n = s (u x J u)
    rho = np.zeros(3)
    s = 0.0
    rn2 = 1.0
    if field.code == 0:
        rho[2] = 1.0
        s = 3.0 * w * w
    elif field.code == 1:
        rho[0] = -q[ib]
        rho[1] = -q[ib + 1]
        rho[2] = field.par[1] - q[ib + 2]
        rn2 = rho[0] * rho[0] + rho[1] * rho[1] + rho[2] * rho[2]
        s = 3.0 * field.par[2] / (rn2 * rn2 * math.sqrt(rn2))
    u = np.empty(3)
    _atv(A, rho, u)
    Ju = Jd * u
    uJu = np.empty(3)
    _cross(u, Ju, uJu)
    y = Jd * c + gy - s * uJu
    # d(lambda . A d)/dp = DA(p, d)^T lambda
    DAd = np.empty((3, 4))
    _dav(p, d, 1.0, DAd)
    Jar = Jd * ar
    px = p[0] * x[0] + p[1] * x[1] + p[2] * x[2] + p[3] * x[3]
    Ad = np.empty(3)
    for i in range(3):
        Ad[i] = A[i, 0] * d[0] + A[i, 1] * d[1] + A[i, 2] * d[2]
    return RigidTerms(p, pd, x, A, G, Om, Wb, wr, wa, Jwa, rho, s, rn2, u, Ju, uJu, y, DAd, Jar,
                      px, Ad)


@njit(cache=True)
def _rotation_residual(bp, t, slots, q, out):
    """Euler-parameter rows ``4 G^T J G x + k p (p.x)`` (``fin``) and ``2 G^T y + p mu -
    DA(p, d)^T lambda`` (``fout``), the norm constraint and the attachment ``Phi = r_node
    - r - A(p) d`` of a rigid body from its :class:`RigidTerms` ``t``."""
    ib, il, ia = slots
    Jd = bp[BP_INERTIA:BP_INERTIA + 3]
    kaug = 4.0 * (Jd[0] + Jd[1] + Jd[2]) / 3.0
    ip = ib + 3
    imu = ib + 7
    lam = q[il:il + 3]
    mu = q[imu]
    p, G, Jar, y, DAd, Ad, px = t.p, t.G, t.Jar, t.y, t.DAd, t.Ad, t.px
    fin, fout, phi, _, _ = out
    for j in range(4):
        gin = 0.0
        gout = 0.0
        gl = 0.0
        for i in range(3):
            gin += G[i, j] * Jar[i]
            gout += G[i, j] * y[i]
            gl += DAd[i, j] * lam[i]
        fin[ip + j] += 2.0 * gin + kaug * p[j] * px
        fout[ip + j] += 2.0 * gout + p[j] * mu - gl
    phi[imu] = 0.5 * (p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3] - 1.0)
    for i in range(3):
        phi[il + i] = q[ia + i] - q[ib + i] - Ad[i]


@njit(cache=True)
def _torque_rates(bp, t):
    """``dy/dp`` and ``dy/dp_dot`` (3 x 4 each) of the torque terms ``y = J c + w_a x J w_a
    - n_gg`` and the gravity-gradient Hessian ``Hn = s ([u]x J - [J u]x)``."""
    Jd = bp[BP_INERTIA:BP_INERTIA + 3]
    S = np.empty((3, 3))
    T3 = np.empty((3, 3))
    # dwr/dp = -2 G(pd); dWb/dp = DAT(p, Om); dwa/dp = sum
    Gpd = np.empty((3, 4))
    _gmat(t.pd, Gpd)
    DWb = np.empty((3, 4))
    _dav(t.p, t.Om, -1.0, DWb)
    Du = np.empty((3, 4))
    _dav(t.p, t.rho, -1.0, Du)
    # Gm = [wa]x J - [J wa]x  (d(wa x J wa)/dwa);  Hn = s ([u]x J - [J u]x)
    Gm = np.empty((3, 3))
    _skew(t.wa, S)
    _skew(t.Jwa, T3)
    for i in range(3):
        for j in range(3):
            Gm[i, j] = S[i, j] * Jd[j] - T3[i, j]
    Hn = np.empty((3, 3))
    _skew(t.u, S)
    _skew(t.Ju, T3)
    for i in range(3):
        for j in range(3):
            Hn[i, j] = t.s * (S[i, j] * Jd[j] - T3[i, j])
    SW = np.empty((3, 3))
    _skew(t.Wb, SW)
    Swr = np.empty((3, 3))
    _skew(t.wr, Swr)
    # dy/dp = J (SW dwr - Swr dWb) + Gm (dwr + dWb) - Hn Du ;  dy/dpd = (J SW + Gm) 2 G
    dyp = np.zeros((3, 4))
    dyv = np.zeros((3, 4))
    G = t.G
    for i in range(3):
        for j in range(4):
            acc_p = 0.0
            acc_v = 0.0
            for k in range(3):
                dwr = -2.0 * Gpd[k, j]
                dwb = DWb[k, j]
                acc_p += (Jd[i] * (SW[i, k] * dwr - Swr[i, k] * dwb) + Gm[i, k] * (dwr + dwb)
                          - Hn[i, k] * Du[k, j])
                acc_v += (Jd[i] * SW[i, k] + Gm[i, k]) * 2.0 * G[k, j]
            dyp[i, j] = acc_p
            dyv[i, j] = acc_v
    return dyp, dyv, Hn


@njit(cache=True)
def _rotation_jacobian(bp, t, dyp, dyv, slots, q, wts, ab):
    """Band entries of the Euler-parameter rows (w.r.t. ``p``, the multipliers ``mu`` and
    ``lambda``) and of the norm and attachment constraint rows w.r.t. ``p``."""
    ib, il, _ = slots
    cM, cK, cC, lamc = wts
    Jd = bp[BP_INERTIA:BP_INERTIA + 3]
    d = bp[BP_OFFSET:BP_OFFSET + 3]
    kaug = 4.0 * (Jd[0] + Jd[1] + Jd[2]) / 3.0
    ip = ib + 3
    imu = ib + 7
    mu = q[imu]
    p = t.p
    x = t.x
    G = t.G
    DAd = t.DAd
    px = t.px
    cKin = cK / lamc   # fin is not weighted by 1 + alpha
    Gpa = np.empty((3, 4))
    _gmat(x, Gpa)
    # K(x) = [[0, -x^T], [x, -[x]x]] with G(p)^T x = K(x) p
    Ky = np.empty((4, 4))
    Kj = np.empty((4, 4))
    _kmat(t.y, Ky)
    _kmat(t.Jar, Kj)
    # Q of lambda . A(p) d = p^T Q p
    Qm = np.empty((4, 4))
    _qform(q[il:il + 3], d, Qm)
    for a_ in range(4):
        for b_ in range(4):
            gjg = 0.0      # (G^T J G)[a, b]
            gjga = 0.0     # (G^T J G(x))[a, b]
            gdp = 0.0      # (G^T dy/dp)[a, b]
            gdv = 0.0
            for k in range(3):
                gjg += G[k, a_] * Jd[k] * G[k, b_]
                gjga += G[k, a_] * Jd[k] * Gpa[k, b_]
                gdp += G[k, a_] * dyp[k, b_]
                gdv += G[k, a_] * dyv[k, b_]
            val = (cM * (4.0 * gjg + kaug * p[a_] * p[b_])
                   + cKin * (2.0 * Kj[a_, b_] - 4.0 * gjga + kaug * p[a_] * x[b_])
                   + cK * (2.0 * Ky[a_, b_] + 2.0 * gdp - 2.0 * Qm[a_, b_])
                   + cC * 2.0 * gdv)
            if a_ == b_:
                val += cK * mu + cKin * kaug * px
            ab[KV + a_ - b_, ip + b_] += val
        # multiplier columns: mu and lambda (Phi_p^T = -DA(p, d)^T)
        ab[KV + ip + a_ - imu, imu] += lamc * p[a_]
        for j in range(3):
            ab[KV + ip + a_ - (il + j), il + j] += -lamc * DAd[j, a_]
        # constraint rows: norm p^T, attachment -DA(p, d)
        ab[KV + imu - (ip + a_), ip + a_] += p[a_]
        for i in range(3):
            ab[KV + il + i - (ip + a_), ip + a_] += -DAd[i, a_]


@njit(cache=True)
def _torque_position_jacobian(t, Hn, ib, cK, ab):
    """``two_body`` field: the torque depends on ``r``, ``dn/dr = (u x J u) 5 s rho^T /
    |rho|^2 - Hn A^T``; its band entries in the Euler-parameter rows."""
    ip = ib + 3
    A, G, uJu, rho, s, rn2 = t.A, t.G, t.uJu, t.rho, t.s, t.rn2
    dyr = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            hat = Hn[i, 0] * A[j, 0] + Hn[i, 1] * A[j, 1] + Hn[i, 2] * A[j, 2]
            dyr[i, j] = -(s * uJu[i] * 5.0 * rho[j] / rn2 - hat)
    for a_ in range(4):
        for j in range(3):
            val = 0.0
            for k in range(3):
                val += G[k, a_] * dyr[k, j]
            ab[KV + ip + a_ - (ib + j), ib + j] += cK * 2.0 * val


@njit(cache=True)
def _rigid_kernel(bp, slots, vec, field, wts, want_jac, out):
    """Rigid body (see the module docstring of :mod:`tss_dynamics.satellite`): translation
    as a point mass, rotation in Euler parameters with the norm constraint, attachment
    at ``r + A(p) d``."""
    m = bp[BP_MASS]
    Ar = np.empty((3, 3))
    Av = np.empty((3, 3))
    _translation_residual(m, slots, vec, field, out, Ar, Av, bp[BP_FORCE:BP_FORCE + 3])
    t = _rigid_terms(bp, vec, slots[0], field)
    _rotation_residual(bp, t, slots, vec.q, out)
    if not want_jac:
        return
    _translation_jacobian(m, slots, wts, Ar, Av, out.ab)
    dyp, dyv, Hn = _torque_rates(bp, t)
    _rotation_jacobian(bp, t, dyp, dyv, slots, vec.q, wts, out.ab)
    if field.code == 1:
        _torque_position_jacobian(t, Hn, slots[0], wts.cK, out.ab)


@njit(cache=True)
def _kmat(x, K):
    """``K(x)`` with ``G(p)^T x = K(x) p``: ``[[0, -x^T], [x, -[x]x]]``."""
    K[0, 0] = 0.0
    for i in range(3):
        K[0, 1 + i] = -x[i]
        K[1 + i, 0] = x[i]
        K[1 + i, 1 + i] = 0.0
    K[1, 2] = x[2]
    K[1, 3] = -x[1]
    K[2, 1] = -x[2]
    K[2, 3] = x[0]
    K[3, 1] = x[1]
    K[3, 2] = -x[0]


@njit(cache=True)
def _qform(lam, d, Q):
    """Symmetric ``Q`` with ``lambda . A(p) d = p^T Q p``:
    ``Q00 = lambda.d``, ``Q0e = d x lambda``, ``Qee = -(lambda.d) I + lambda d^T + d lambda^T``."""
    ld = lam[0] * d[0] + lam[1] * d[1] + lam[2] * d[2]
    Q[0, 0] = ld
    dxl0 = d[1] * lam[2] - d[2] * lam[1]
    dxl1 = d[2] * lam[0] - d[0] * lam[2]
    dxl2 = d[0] * lam[1] - d[1] * lam[0]
    Q[0, 1] = dxl0
    Q[1, 0] = dxl0
    Q[0, 2] = dxl1
    Q[2, 0] = dxl1
    Q[0, 3] = dxl2
    Q[3, 0] = dxl2
    for i in range(3):
        for j in range(3):
            Q[1 + i, 1 + j] = lam[i] * d[j] + d[i] * lam[j]
        Q[1 + i, 1 + i] -= ld
