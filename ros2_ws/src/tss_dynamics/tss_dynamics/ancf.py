"""The ANCF-ALE model of the tethered system (physics.md §3, §4; paper Secs. 2–3).

:class:`AncfModel` assembles the orbit (:mod:`tss_dynamics.orbit`), the chain of
ANCF-ALE elements (:mod:`tss_dynamics.element`, :mod:`tss_dynamics.tether`), the end
bodies (:mod:`tss_dynamics.satellite`) and the HHT-alpha integrator
(:mod:`tss_dynamics.integrator`) from a :class:`~tss_common.scenario.Scenario` and
implements :class:`~tss_dynamics.interface.TetherModel`.

Initial state (``scenario.initial``): the tether straight from the master's attachment
point along ``u = (cos phi sin theta, sin phi, cos phi cos theta)``, deployed length
``L0`` split by :func:`tss_dynamics.tether.initial_lengths` (full elements from the
subsatellite end), at zero strain, or stretched to the quasi-static tension with
``initial.static_pretension``.  Velocities: the relative motion ``L' u + L u'``
(``L'`` = ``separation_rate_m_s`` or the pay-out velocity at t = 0, ``u'`` from
``theta0'``, ``phi0'``); the tether material moves along ``u`` at the pay-out velocity
at the exit and at ``L'`` at the subsatellite, linearly in between.  ``origin``:
``center_of_mass`` puts the system's centre of mass (bodies and tether) at O at rest,
``master`` the master's centre of mass.

End bodies (:mod:`tss_dynamics.satellite`): point masses, or rigid bodies with
``rigid: true`` (attitude in Euler parameters, attachment at the body-fixed offset
``A(p) d``; ``docs/attitude.md``).  A rigid body starts at ``attitude_xyzw`` turning at
``angular_velocity_rad_s`` relative to the orbital frame; the tether starts from the
master's attachment point ``A(p) d`` and, with all its material, moves with that
point's velocity (``omega x A d``) on top of the relative motion above; the
subsatellite's centre of mass sits ``A(p) d`` behind the last node.

With ``tether.tension_ignored`` (paper Sec. 5.1.1) no force sets the direction in
which the tether leaves the winch: for the Eulerian exit node the inflow of a
force-free material is ill-posed (the exit slope is free, material leaves along it,
and the Galerkin system drifts).  The exit slope is then held at the initial
direction ``u``, the winch's exit guide; with tether forces it is free.

Disturbance (``dispersion.disturbance``): a force ``F`` on the subsatellite's centre
of mass, orbital frame, added to its translation equation ``m a = m a_orb + lambda + F``
(:data:`tss_dynamics.satellite.BP_FORCE`), held over the pieces of
:func:`tss_dynamics.dispersion.disturbance_spans` at their midpoint value.

Snapshot kinematics: ``node_positions`` / ``node_velocities`` are the nodes' position
coordinates and their rates; node 0 is the winch exit (Eulerian), so its velocity is
the attachment point's on the master (``v_master``, plus ``omega x A d`` for a rigid
master), not that of the material passing it (``+ v r0'``).  Bodies: centre of mass,
its velocity, the attitude quaternion relative to the orbital frame and the angular
velocity relative to it in orbital axes (identity and zero for point masses).

Reported tension: ``axial_force`` of an element is the mean of ``N`` over its Gauss
points; ``tension_master`` / ``tension_subsatellite`` are ``N`` at the Gauss point
nearest to the winch exit / the subsatellite (not extrapolated).  ``slack_elements``
counts elements with ``N = 0`` at one or more Gauss points.
"""

from __future__ import annotations

import logging
import math

import numpy as np
from scipy.integrate import trapezoid

from tss_common.planar_dumbbell import reduced_mass
from tss_dynamics.assembly import (DOF_COORDINATE, DOF_MULTIPLIER, DOF_PRESCRIBED, DOF_ROTATION,
                                   consistent_accelerations)
from tss_dynamics.banded import LDAB
from tss_dynamics.body_kernels import BP_FORCE, BP_MEMORY
from tss_dynamics.deployment import initial_pay_out_velocity
from tss_dynamics.dispersion import disturbance_spans
from tss_dynamics.ancf_figures import element_forces, peak_and_slack, watch_state
from tss_dynamics.element import gauss_legendre_01, tether_parameters
from tss_dynamics.integrator import HHTAlpha, controls
from tss_dynamics.interface import (BodyState, Probe, Snapshot, SolverFailure, TetherModel,
                                    check_advance, relative_angles, slack_clause)
from tss_dynamics.kernel_entry import assemble_system_entry, hht_steps_entry, plain
from tss_dynamics.kernel_inputs import (ST_ITERS, ST_JACOBIANS, ST_PHI, ST_PIVOTED, ST_REJECTED,
                                        ST_STEPS, STATUS_FAILED, STATUS_INSERT, STATUS_MERGE,
                                        STATUS_RETRIEVED, TP_C, Controls, Factorisation, Field,
                                        State, System, TetherParams)
from tss_dynamics.orbit import Orbit
from tss_dynamics.satellite import make_body
from tss_dynamics.step_control import StepController
from tss_dynamics.tether import (MIN_WINCH_LENGTH_M, Layout, chain_integrals, chain_workspace,
                                 gauss_point_strains, initial_lengths, merge_winch_element,
                                 relax_slopes, split_winch_element, unstretch_slopes)

_TIME_EPS = 1e-9
LOG = logging.getLogger(__name__)
_CTL_WINCH = Controls._fields.index("t_cmd")
"""Slot of the winch law ``(t_cmd, v_cmd, a_cmd)`` in :class:`~tss_dynamics.kernel_inputs.Controls`."""


def _element_forces(ngp: np.ndarray) -> tuple[np.ndarray, float, int]:
    """(axial forces [N], their maximum [N], slack elements) of Gauss-point forces ``ngp``."""
    axial = np.empty(ngp.shape[0])
    peak, slack = element_forces(ngp, axial)
    return axial, peak, slack


def _norm3(v: np.ndarray) -> float:
    """Euclidean norm of a 3-vector [same unit as v]."""
    return math.sqrt(float(v @ v))


class AncfModel(TetherModel):
    """Flexible tether of ANCF-ALE cable elements between two satellites (point masses
    or rigid bodies).

    Parameters
    ----------
    scenario : tss_common.scenario.Scenario
        Every section but ``planner``, ``winch`` and ``output`` is used.
    initial_velocity : float, optional
        Pay-out velocity at t = 0 [m/s], the default separation rate; by default the
        scenario's ``constant`` velocity or the value of its ``table`` / ``profile``
        law at t = 0 (0 for ``plan``: runners pass the planned value).

    Attributes
    ----------
    orbit : Orbit
    master, subsatellite : tss_dynamics.satellite.PointMass or RigidBody
    integrator : HHTAlpha
    layout : tss_dynamics.tether.Layout
    lengths : ndarray
        Unstretched element lengths, winch element first [m].
    """

    name = "ancf"

    def __init__(self, scenario, initial_velocity: float | None = None):
        self.scenario = scenario
        self.orbit = Orbit(scenario.orbit)
        self.master = make_body("master", scenario.master)
        self.subsatellite = make_body("subsatellite", scenario.subsatellite)
        self.integrator = HHTAlpha(scenario.integrator)
        ts = scenario.tether
        self._ts = ts
        self._tp, self._ti = tether_parameters(ts)
        self._gx, self._gw = gauss_legendre_01(ts.gauss_points)
        self._fcode, self._fpar = self.orbit.kernel_parameters()
        self._tether = TetherParams(self._tp, self._ti, self._gx, self._gw)
        self._field = Field(int(self._fcode), self._fpar)
        self._kinds = np.array([self.master.kind, self.subsatellite.kind], dtype=np.int64)
        self._bpar = np.vstack([self.master.parameters(), self.subsatellite.parameters()])
        # the disturbance at t = 0, so that the initial accelerations are consistent with it
        self._disturbed = scenario.dispersion.disturbance.active
        self._bpar[1, BP_FORCE:BP_FORCE + 3] = disturbance_spans(
            scenario.dispersion.disturbance, scenario.orbit.altitude_m, 0.0, 0.0)[0][1]
        ctl = plain(controls(self.integrator, ts.insert_length_m, ts.merge_length_m,
                             0.5 * MIN_WINCH_LENGTH_M))
        # the winch command's three fields change at every advance: the plain Controls is
        # rebuilt from the fixed fields around them (Controls._replace cost 5-15 us per
        # advance, up to 15 % of a taut benchmark's CPU)
        self._ctl_head, self._ctl_tail = ctl[:_CTL_WINCH], ctl[_CTL_WINCH + 3:]
        self._ctl_plain = ctl
        self._stats = np.zeros(8)
        # residual-only evaluations: no tables; plain tuples for the kernel entry points
        self._ws_plain = plain(chain_workspace(len(self._gx)))
        v0 = initial_pay_out_velocity(scenario) if initial_velocity is None else float(initial_velocity)
        if not math.isfinite(v0):
            raise ValueError(f"initial pay-out velocity must be finite, got {v0}")
        self._t = 0.0
        self._v = v0
        self._vd = 0.0
        self._control = StepController(self.integrator.step, self.integrator.min_step)
        self.newton_iterations = 0
        self.jacobian_evaluations = 0
        self.pivoted_factorisations = 0
        self.rejected_steps = 0
        self.steps = 0
        self.constraint_residual = 0.0
        self.insertions = 0
        self.merges = 0
        self.undamped_steps = 0
        self._watch = None
        self._build_initial_state(v0)

    # ------------------------------------------------------------------ set-up
    def _build_initial_state(self, v0: float):
        sc = self.scenario
        ini = sc.initial
        ts = self._ts
        lengths = initial_lengths(ini.length_m, ts.element_length_m, ts.merge_length_m)
        L = float(lengths.sum())
        nn = len(lengths) + 1
        lay = Layout(nn, self.master.n_block, self.subsatellite.n_block,
                     self.master.n_coordinates, self.subsatellite.n_coordinates)
        th, ph = ini.in_plane_angle_rad, ini.out_of_plane_angle_rad
        thd, phd = ini.in_plane_rate_rad_s, ini.out_of_plane_rate_rad_s
        u = np.array([math.cos(ph) * math.sin(th), math.sin(ph), math.cos(ph) * math.cos(th)])
        du_th = np.array([math.cos(ph) * math.cos(th), 0.0, -math.cos(ph) * math.sin(th)])
        du_ph = np.array([-math.sin(ph) * math.sin(th), math.cos(ph), -math.sin(ph) * math.cos(th)])
        ud = thd * du_th + phd * du_ph
        Ld = v0 if ini.separation_rate_m_s is None else float(ini.separation_rate_m_s)
        rhoA, EA = self._tp[0], self._tp[1]
        m1, m2 = self.master.mass, self.subsatellite.mass
        s_nodes = np.concatenate([[0.0], np.cumsum(lengths)])
        # strain along the tether
        if ini.static_pretension and self._ti[1] and EA > 0.0:
            w = self.orbit.w if self.orbit.rotating else 0.0
            k = (w * w * (3.0 * u[2] ** 2 - u[1] ** 2) - 2.0 * w * thd * math.cos(ph) ** 2
                 + float(ud @ ud))
            k = max(k, 0.0)
            mred = reduced_mass(m1, m2)

            def strain(s):
                return k * (mred * L + 0.5 * rhoA * (L * L - s * s)) / EA
        else:
            def strain(s):
                return 0.0 * s
        # stretched distance d(s) = int_0^s (1 + eps) ds (fine trapezoid)
        sf = np.linspace(0.0, L, 2001)
        ef = strain(sf)
        df = np.concatenate([[0.0], np.cumsum(0.5 * (2.0 + ef[1:] + ef[:-1]) * np.diff(sf))])
        d_nodes = np.interp(s_nodes, sf, df)
        eps_nodes = strain(s_nodes)
        dL = float(df[-1])
        D = float(trapezoid(df, sf))                        # int_0^L d(s) ds
        # master at the origin and at rest first, then shift to the requested origin;
        # the attachment point and its velocity (a spinning rigid master moves it)
        anchor, v_anchor = self.master.initial_anchor()
        q = np.zeros(lay.size)
        qd = np.zeros(lay.size)
        nodes, nodes_d = lay.nodes(q), lay.nodes(qd)
        along = v0 + (Ld - v0) * d_nodes / dL                # material speed along u
        nodes[:, :3] = anchor + d_nodes[:, None] * u
        nodes[:, 3:] = (1.0 + eps_nodes)[:, None] * u
        nodes_d[:, :3] = along[:, None] * u + d_nodes[:, None] * ud
        nodes_d[0, :3] = 0.0                                 # Eulerian node: the exit point
        if ts.tension_ignored:
            nodes_d[0, 3:] = 0.0                             # exit slope held (see class doc)
        nodes_d[:, 3:] = ((Ld - v0) / dL) * u + (1.0 + eps_nodes)[:, None] * ud
        nodes_d[:, :3] += v_anchor                           # the tether follows the exit
        arm_sub, v_arm_sub = self.subsatellite.initial_anchor()
        r_sub = nodes[-1, :3] - arm_sub
        v_sub = nodes_d[-1, :3] - v_arm_sub
        mt = rhoA * L
        if ini.origin == "center_of_mass":
            first = m2 * r_sub + rhoA * (L * anchor + D * u)
            mom = (m2 * v_sub + rhoA * (u * (v0 * L + (Ld - v0) * D / dL) + ud * D)
                   + mt * v_anchor)
            mtot = m1 + m2 + mt
            shift, vshift = -first / mtot, -mom / mtot
        else:
            shift, vshift = np.zeros(3), np.zeros(3)
        nodes[:, :3] += shift
        nodes_d[:, :3] += vshift
        for body, off, r_b, v_b in ((self.master, lay.master, shift, vshift),
                                    (self.subsatellite, lay.sub, r_sub + shift, v_sub + vshift)):
            block, rates = body.initial_block(r_b, v_b)
            q[off:off + body.n_block] = block
            qd[off:off + body.n_block] = rates
        self.layout = lay
        self.lengths = lengths
        self.q, self.qd, self.qdd = q, qd, np.zeros(lay.size)
        self.fn = np.zeros(lay.size)
        self._reinitialise_accelerations()

    def _new_factor_storage(self):
        n = self.layout.size
        self._fac = Factorisation(np.zeros((LDAB, n)), np.zeros(n, dtype=np.int64), np.zeros(12))
        self._fac_plain = plain(self._fac)

    def _new_system(self):
        """Slot codes and the kernels' system description of the current layout."""
        self._dyn = self._dof_codes()
        self._lay = self.layout.kernel_layout()
        self._sys = System(self._lay, self._dyn, self._tether, self._field, self._kinds,
                           self._bpar)
        self._sys_plain = plain(self._sys)

    def _ngp(self):
        return np.zeros((self.layout.n_elements, len(self._gx)))

    def _dof_codes(self) -> np.ndarray:
        """Slot codes for the kernels (see ``tss_dynamics.integrator.DOF_*``)."""
        lay = self.layout
        dyn = np.where(lay.dynamic_mask(), DOF_COORDINATE, DOF_MULTIPLIER).astype(np.int64)
        if self._ts.tension_ignored:
            dyn[lay.node0 + 3:lay.node0 + 6] = DOF_PRESCRIBED
        for body, off in ((self.master, lay.master), (self.subsatellite, lay.sub)):
            if body.rigid:
                dyn[off + 3:off + 7] = DOF_ROTATION      # Euler parameters
        return dyn

    def _reinitialise_accelerations(self):
        lay = self.layout
        self._new_factor_storage()
        self._new_system()
        info = consistent_accelerations(
            self._sys, State(self.q, self.qd, self.qdd, self.fn, self.lengths, self._ngp()),
            self._v, self._vd)
        if info != 0:
            raise SolverFailure(f"singular system at t = {self._t:.6g} s (pivot {info}) "
                                "while computing consistent accelerations")
        # integrator memory of the rigid bodies: alpha times the true accelerations
        for k, (body, off) in enumerate(((self.master, lay.master), (self.subsatellite, lay.sub))):
            if body.rigid:
                self._bpar[k, BP_MEMORY:BP_MEMORY + 4] = (self.integrator.alpha
                                                          * self.qdd[off + 3:off + 7])
        _, phi, self._ngp_state = self._evaluate()
        self.constraint_residual = self._constraint_max(phi)

    def _evaluate(self):
        """Force vector F, constraint residual and Gauss-point axial forces of the state."""
        lay = self.layout
        n = lay.size
        fin, fout, phi = np.zeros(n), np.zeros(n), np.zeros(n)
        ngp = self._ngp()
        assemble_system_entry(self._sys_plain, (self.q, self.qd, self.qdd), self.lengths,
                              self._v, self._vd, (1.0, 0.0, 0.0, 1.0), False,
                              (fin, fout, phi, np.zeros((LDAB, 1)), ngp), self._ws_plain)
        return fout, phi, ngp

    def _constraint_max(self, phi: np.ndarray) -> float:
        """Largest constraint violation of a residual ``phi`` from :meth:`_evaluate` [m or 1]."""
        return float(np.abs(phi[self._dyn == DOF_MULTIPLIER]).max())

    def _remesh(self, status: int):
        vecs = (self.q, self.qd, self.qdd)
        if status == STATUS_INSERT:
            seen = float(gauss_point_strains(self.layout, self.q, self.lengths, self._gx).max())
            lay, vecs, lengths = split_winch_element(self.layout, vecs, self.lengths,
                                                     self._ts.element_length_m, self._v, self._vd)
            unstretch_slopes(lay, vecs[0], (0, 1), seen)
            if not self._ts.tension_ignored:    # no axial force, no spurious snap
                relax_slopes(lay, vecs[0], lengths, self._gx, seen)
            self.insertions += 1
        else:
            seen = max(float(gauss_point_strains(self.layout, self.q, self.lengths, self._gx,
                                                 k).max()) for k in (0, 1))
            lay, vecs, lengths = merge_winch_element(
                self.layout, vecs, self.lengths, self._v, self._tether,
                conserve_momentum=not self._ts.tension_ignored, max_strain=seen,
                relax=not self._ts.tension_ignored)
            self.merges += 1
        self.layout, self.lengths = lay, lengths
        self.q, self.qd, self.qdd = vecs
        self._new_system()
        self._new_factor_storage()
        fout, phi, ngp = self._evaluate()
        self.fn = np.where(self._dyn == DOF_COORDINATE, fout, 0.0)
        self._ngp_state = ngp
        self.constraint_residual = self._constraint_max(phi)

    # ------------------------------------------------------------------ TetherModel
    @property
    def t(self) -> float:
        return self._t

    @property
    def deployed_length(self) -> float:
        """Unstretched tether length paid out [m]."""
        return float(self.lengths.sum())

    def advance(self, t_end: float, velocity: float, acceleration: float = 0.0) -> None:
        """Integrate to ``t_end`` with pay-out ``v(t) = velocity + acceleration (t - t0)``.

        Parameters
        ----------
        t_end : float
            End time [s], not before :attr:`t`.
        velocity, acceleration : float
            Pay-out velocity at the call [m/s] and its rate [m/s^2].

        Raises
        ------
        ValueError
            ``t_end`` before the current time or non-finite command.
        SolverFailure
            Newton failed down to ``integrator.min_step_s``, or the tether was fully
            retrieved.
        """
        check_advance(self._t, t_end, velocity, acceleration, _TIME_EPS)
        t_cmd = self._t
        self._ctl_plain = (self._ctl_head + (float(t_cmd), float(velocity), float(acceleration))
                           + self._ctl_tail)
        self._v = float(velocity)
        self._vd = float(acceleration)
        if not self._disturbed:   # the force stays zero: one piece, no spans to build
            self._integrate(t_end, velocity, acceleration, t_cmd)
            return
        for t_stop, force in disturbance_spans(self.scenario.dispersion.disturbance,
                                               self.scenario.orbit.altitude_m, t_cmd, t_end):
            self._bpar[1, BP_FORCE:BP_FORCE + 3] = force
            self._integrate(t_stop, velocity, acceleration, t_cmd)

    def _integrate(self, t_end, velocity, acceleration, t_cmd):
        """HHT steps to ``t_end`` under the command set by :meth:`advance` at ``t_cmd``."""
        ctl = self._control
        while t_end - self._t > _TIME_EPS:
            remaining = t_end - self._t
            h, n, nrun = ctl.plan(remaining)
            status, done = self._steps(h, nrun, t_end if nrun == n else None, velocity,
                                       acceleration, t_cmd)
            ctl.accepted(done)
            if status == STATUS_FAILED:
                try:
                    ctl.failed(h)
                except ValueError:
                    status = self._undamped_step(h, t_end if n - done == 1 else None,
                                                 velocity, acceleration, t_cmd)
            if status == STATUS_RETRIEVED:
                raise SolverFailure(f"the tether is fully retrieved at t = {self._t:.6g} s "
                                    f"(deployed length {self.deployed_length:.4g} m)")
            if status in (STATUS_INSERT, STATUS_MERGE):
                self._remesh(status)
        if self._watch is not None:
            self._watch_now()

    def _steps(self, h, nrun, t_last, velocity, acceleration, t_cmd) -> tuple[int, int]:
        """Up to ``nrun`` HHT steps of ``h`` [s] from the current state (the kernel), and
        the counters; ``t_last`` [s] is the time the last of them ends on (the period's
        end, set exactly) or None.  Returns the kernel's status and the steps taken."""
        t0 = self._t
        ngp = self._ngp_state
        state = (self.q, self.qd, self.qdd, self.fn, self.lengths, ngp)    # a plain State
        status = hht_steps_entry(self._sys_plain, state, t0, h, nrun, self._ctl_plain,
                                 self._fac_plain, self._stats)
        done = int(self._stats[ST_STEPS])
        self._t = t_last if (t_last is not None and done == nrun) else t0 + done * h
        self._v = velocity + acceleration * (self._t - t_cmd)
        self.steps += done
        self.newton_iterations += int(self._stats[ST_ITERS])
        self.jacobian_evaluations += int(self._stats[ST_JACOBIANS])
        self.pivoted_factorisations += int(self._stats[ST_PIVOTED])
        self.rejected_steps += int(self._stats[ST_REJECTED])
        self._stats[ST_ITERS] = self._stats[ST_JACOBIANS] = self._stats[ST_PIVOTED] = 0.0
        self._stats[ST_REJECTED] = 0.0
        if done:
            self.constraint_residual = float(self._stats[ST_PHI])
        return status, done

    def _undamped_step(self, h, t_last, velocity, acceleration, t_cmd) -> int:
        """The last resort of a step that failed at the smallest step ``h`` [s]: the same
        step once more with the tether's damping off (physics.md §9, "undamped rescue
        steps").

        Under the gated law a slack point that turns taut at a strain rate ``eps_dot``
        switches ``c eps_dot`` on within a strain of ``slack_smoothing_strain``: in a
        folded element of a heaped tether, hundreds of newtons that no step resolves,
        while the same tether undamped flies on.  One step of ``integrator.min_step_s``
        order without the damping gives up an impulse of at most ``c eps_dot h`` at those
        points.  Counted in :attr:`undamped_steps`, with a warning at the first.

        Returns
        -------
        int
            The kernel's status after the step.

        Raises
        ------
        SolverFailure
            The undamped step failed too, or the tether has no damping to drop.
        """
        c = float(self._tp[TP_C])
        status = STATUS_FAILED
        if c > 0.0 and not self._ts.tension_ignored:
            self._tp[TP_C] = 0.0        # in place: the kernels read this array
            self._fac.jinfo[0] = 0.0    # the kept Jacobian holds the damping
            try:
                status, done = self._steps(h, 1, t_last, velocity, acceleration, t_cmd)
            finally:
                self._tp[TP_C] = c
                self._fac.jinfo[0] = 0.0
            if status != STATUS_FAILED:
                self._control.accepted(done)
                if self.undamped_steps == 0:
                    LOG.warning("t = %.6g s: a step of %.3g s taken without the tether's damping, "
                                "as a last resort (a slack point snapping taut switches c eps_dot "
                                "on faster than any step resolves)", self._t, h)
                self.undamped_steps += 1
                return status
        raise SolverFailure(
            f"Newton did not converge (or a tether slope kept jumping) at "
            f"t = {self._t:.6g} s even with the step halved to {h:.3g} s "
            f"(integrator.min_step_s = {self.integrator.min_step} s)"
            + (", nor without the tether's damping" if c > 0.0 else "")
            + slack_clause(self.probe()))

    def snapshot(self) -> Snapshot:
        lay = self.layout
        nodes = lay.nodes(self.q)
        nodes_d = lay.nodes(self.qd)
        # element forces: the mean over the Gauss points, whose strains oscillate within
        # an element that pulls as a whole; the end tensions are the end elements'. The
        # Gauss-point forces and the constraint residual are the integrator's at the
        # accepted state (the same evaluation, not repeated here)
        axial, _, slack = _element_forces(self._ngp_state)
        rm = self.q[lay.master:lay.master + 3].copy()
        rs = self.q[lay.sub:lay.sub + 3].copy()
        rel = rs - rm
        theta, phi_ang = relative_angles(rel)
        arc = np.zeros(len(self.lengths) + 1)
        self.lengths.cumsum(out=arc[1:])
        return Snapshot(
            t=self._t, model=self.name, deployed_length=self.deployed_length,
            deployment_velocity=self._v, distance=_norm3(rel),
            in_plane_angle=theta, out_of_plane_angle=phi_ang,
            node_positions=nodes[:, :3].copy(), node_velocities=nodes_d[:, :3].copy(),
            node_arc_length=arc, axial_force=axial,
            tension_master=float(axial[0]), tension_subsatellite=float(axial[-1]),
            slack_elements=slack,
            master=self._body_state(self.master, lay.master, rm),
            subsatellite=self._body_state(self.subsatellite, lay.sub, rs),
            newton_iterations=self.newton_iterations,
            constraint_residual=self.constraint_residual,
        )

    def probe(self) -> Probe:
        """:meth:`snapshot`'s tension, slack count, length and distance only (no nodes,
        no bodies, no messages), from the Gauss-point forces the integrator evaluated at
        the accepted state (``_ngp_state``, the same evaluation :meth:`snapshot` repeats)."""
        lay, q = self.layout, self.q
        peak, slack = peak_and_slack(self._ngp_state)
        rel = q[lay.sub:lay.sub + 3] - q[lay.master:lay.master + 3]
        return Probe(self._t, float(self.lengths.sum()), _norm3(rel), peak, slack)

    def watch(self) -> np.ndarray:
        """Keep a run's summary figures from now on: the array :data:`~tss_dynamics.ancf_figures.WATCH_FIELDS`,
        updated with the current state and at the end of every :meth:`advance` (one
        kernel call, no probe), the peak and slack as :meth:`probe` finds them; length
        and distance summed in the kernel (equal to the probe's to round-off)."""
        self._watch = np.array([-np.inf, np.nan, -1.0, 0.0, np.nan, np.nan, np.nan])
        self._watch_now()
        return self._watch

    def _watch_now(self) -> None:
        lay = self.layout
        watch_state(self._ngp_state, self.q, self.lengths, lay.master, lay.sub, self._t,
                    self._watch)

    def _body_state(self, body, off, position) -> BodyState:
        block = self.q[off:off + body.n_block]
        rates = self.qd[off:off + body.n_block]
        quat, omega = body.attitude(block, rates)
        return BodyState(body.name, position, self.qd[off:off + 3].copy(),
                         orientation_xyzw=quat, angular_velocity=omega)

    # ------------------------------------------------------------------ diagnostics
    @property
    def dof(self) -> int:
        """Generalised coordinates (bodies and nodes, not multipliers)."""
        return int(np.count_nonzero(self._dyn != DOF_MULTIPLIER))

    def gauss_axial_forces(self) -> np.ndarray:
        """Axial force ``N`` at every Gauss point, shape (elements, points) [N]."""
        return self._evaluate()[2]

    def attachment_forces(self) -> tuple[np.ndarray, np.ndarray]:
        """Force of the tether on the master and on the subsatellite (the multipliers) [N]."""
        lay = self.layout
        return (self.q[lay.lam_master:lay.lam_master + 3].copy(),
                self.q[lay.lam_sub:lay.lam_sub + 3].copy())

    def integrals(self) -> dict:
        """Mass, momentum and energies of the system relative to the orbital frame.

        Returns
        -------
        dict
            ``tether_mass`` [kg], ``momentum`` (3) [kg m/s], ``kinetic``, ``strain``
            (elastic, ``c`` ignored), ``bending`` and ``potential`` (``hill`` field,
            0 for the others) [J] and ``jacobi`` = kinetic + potential + strain +
            bending, the Jacobi integral of an undamped system under the ``hill``
            field [J].  Rigid bodies add their rotational kinetic energy relative to
            the orbital frame to ``kinetic`` and their centrifugal and gravity-gradient
            potential to ``potential`` (:meth:`RigidBody.rotational_integrals
            <tss_dynamics.satellite.RigidBody.rotational_integrals>`).
        """
        lay = self.layout
        out = np.zeros(8)
        chain_integrals(self._lay, self.q, self.qd, self.lengths, self._v, self._tether,
                        self._field, out)
        mom = out[1:4].copy()
        kin, pot = out[4], out[7]
        for body, off in ((self.master, lay.master), (self.subsatellite, lay.sub)):
            r = self.q[off:off + 3]
            v = self.qd[off:off + 3]
            mom += body.mass * v
            kin += 0.5 * body.mass * float(v @ v)
            if self.orbit.field == "hill":
                pot += body.mass * float(self.orbit.potential(r))
            k_rot, p_rot = body.rotational_integrals(self.q[off:off + body.n_block],
                                                     self.qd[off:off + body.n_block],
                                                     self.orbit.w, self.orbit.field)
            kin += k_rot
            pot += p_rot
        return {"tether_mass": out[0], "momentum": mom, "kinetic": kin, "strain": out[5],
                "bending": out[6], "potential": pot,
                "jacobi": kin + pot + out[5] + out[6]}
