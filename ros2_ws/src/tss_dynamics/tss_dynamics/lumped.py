"""Lumped-mass tether model: beads joined by tension-only springs (physics.md §8).

:class:`LumpedModel` is a bead–spring model of the kind MoorDyn- and TEMPEST-class
tether tools use, beside the ANCF-ALE model (:mod:`tss_dynamics.ancf`) as a fast model
for studies and an independent check on slack cases.  Beads ``0..n``: bead 0 is the
master (at the winch exit), bead n the subsatellite; segment j joins beads j and j + 1.

Equations (orbital frame, SI; kernels in :mod:`tss_dynamics.lumped_kernels`)
---------------------------------------------------------------------------
Each bead of mass ``m_i`` feels ``m_i a(x_i, v_i)``, the force field of
``orbit.field`` (:func:`tss_dynamics.orbit.field_rows`: ``hill``, ``two_body`` or
``uniform``), and the axial forces of its segments.  Segment j, unstretched length
``l_j``, chord ``d = x_{j+1} - x_j``, ``e = d / |d|``:

    eps = (|d| - l) / l,      eps_dot = e . (v_{j+1} - v_j) / l - |d| l_dot / l^2,
    N = max(0, EA eps + c eps_dot)  while eps > 0,      N = 0  while eps <= 0,

(Kelvin–Voigt, ``EA`` from ``tether.youngs_modulus_pa`` and ``diameter_m``, ``c`` =
``tether.damping_n_s``): a slack segment carries no force, damping included.  Bead j
gets ``+N e``, bead j + 1 ``-N e``.  ``tether.tension_ignored`` sets N = 0.

Mass and pay-out: the winch segment 0 has ``l_0' = v(t)`` (the winch command) and puts
all its mass ``rhoA l_0`` on bead 1 (that material left the winch moving like bead 1);
segments j >= 1 put ``rhoA l_j / 2`` on each end; the master has ``m1 - rhoA P(t)``
(``P = int v dt``, m1 includes the stored tether), the subsatellite ``m2`` plus its
share.  Material leaves the winch at ``v_exit = v_0 + v e_0``: the master feels
``-rhoA v^2 e_0``, bead 1 ``rhoA v (v_exit - v_1)``, so the total momentum is conserved
and the master sees ``N_0 - rhoA v^2``, the continuum result.

Bending (``tether.bending``, on by default as in the ANCF model, with the same
``EJ = E pi d^4 / 64``): a hinge at every interior bead with the discrete curvature
``kappa_i = 2 sin(phi_i / 2) / lbar_i`` (MoorDyn v2), energy
``E_b = sum EJ kappa_i^2 lbar_i / 2`` and forces ``-grad E_b``
(:mod:`tss_dynamics.lumped_bending`); ``lbar_i`` is the mean unstretched length of the
two segments, the winch segment's current one included.  Zero for a straight chain.

Insertion: when ``l_0`` exceeds ``tether.insert_length_m`` a bead is put on the chord at
material distance ``tether.element_length_m`` from bead 1 (both new segments keep the
old strain, so the force does not jump), its velocity interpolated along the material
between ``v_exit`` and ``v_1``; the masses are re-lumped (mass is conserved exactly)
and the momentum defect removed by a uniform velocity shift of all beads (relative
velocities, hence strain rates, unchanged).  Retrieval mirrors it: below
``tether.merge_length_m`` bead 1 is removed and its segment merged with the next, the
mass re-lumped and the momentum defect removed the same way.

Integration and why: the system is stiff (axial modes up to ``2 sqrt(EA / (l m))``,
~1100 rad/s for 10 m segments, damped at ~5e4 1/s) and the force has a jump at every
slack->taut transition (``c eps_dot`` switches on).  SciPy's ``solve_ivp`` (Radau,
BDF) with ``events`` was not used: one event function per segment (100 at 10 m) is
called from Python at every step, plus SciPy's per-step overhead, for the ~10^5 steps
of the 7680 s abrupt-stop case: far beyond the 25 s that 300x real time allows.
Instead a compiled TR-BDF2 (L-stable, stiffly accurate, order 2, embedded order 3,
error estimate filtered through ``(I - d h J)^-1`` as Hosea & Shampine 1996; the
integrator of MATLAB's ode23tb) in the second-order form, one block-tridiagonal solve
per Newton iteration with the analytic Jacobian (simplified Newton, semismooth at the
``max(0, .)`` kinks; :mod:`tss_dynamics.lumped_trbdf2`).  Each segment's force law is frozen
over a step (taut or slack mode); a step in which any segment's strain crosses 0 is
redone up to the crossing located on the dense output, the modes switch there and
the integration restarts (event location).  Tolerances: the ``lumped`` section.

Snapshot: ``node_positions`` / ``node_velocities`` are the beads (node 0 the master,
the last the subsatellite); ``axial_force`` is N of each segment by the law above;
``tension_master`` / ``tension_subsatellite`` the N of the first / last segment;
``slack_elements`` is exactly the number of segments whose ``axial_force`` is zero;
``newton_iterations`` counts the integrator's Newton iterations.

Ends: point masses at the chain's ends, attachment offsets ignored; ``rigid: true``
is refused.  The disturbance of ``dispersion.disturbance`` acts on the subsatellite bead,
held over the pieces of :func:`tss_dynamics.dispersion.disturbance_spans`.
"""

from __future__ import annotations

import math

import numpy as np

from tss_common.planar_dumbbell import reduced_mass
from tss_dynamics import lumped_kernels as lk
from tss_dynamics import lumped_trbdf2 as lt
from tss_dynamics.deployment import initial_pay_out_velocity
from tss_dynamics.dispersion import disturbance_spans
from tss_dynamics.lumped_bending import bending_forces
from tss_dynamics.interface import (BodyState, Probe, Snapshot, SolverFailure, TetherModel,
                                    check_advance, make_probe, relative_angles, slack_count)
from tss_dynamics.orbit import Orbit
from tss_dynamics.tether import MIN_WINCH_LENGTH_M, initial_lengths

_TIME_EPS = 1e-9


def _direction(ini):
    """Unit vector ``u`` of the initial tether and its rate ``u'`` [1/s]."""
    th, ph = ini.in_plane_angle_rad, ini.out_of_plane_angle_rad
    u = np.array([math.cos(ph) * math.sin(th), math.sin(ph), math.cos(ph) * math.cos(th)])
    du_th = np.array([math.cos(ph) * math.cos(th), 0.0, -math.cos(ph) * math.sin(th)])
    du_ph = np.array([-math.sin(ph) * math.sin(th), math.cos(ph), -math.sin(ph) * math.cos(th)])
    return u, ini.in_plane_rate_rad_s * du_th + ini.out_of_plane_rate_rad_s * du_ph


class LumpedModel(TetherModel):
    """Lumped-mass tether between two point masses (module docstring).

    Parameters
    ----------
    scenario : tss_common.scenario.Scenario
        Uses ``orbit``, the masses, ``tether`` (diameter, density, E, damping,
        ``bending``, ``tension_ignored``, element / insert / merge lengths), ``initial`` and
        ``lumped``.
    initial_velocity : float, optional
        Pay-out velocity at t = 0 [m/s], the default separation rate; by default the
        scenario law's value at t = 0.

    Raises
    ------
    ValueError
        A rigid body, or a scenario the model cannot start from.
    """

    name = "lumped"

    def __init__(self, scenario, initial_velocity: float | None = None):
        for body in ("master", "subsatellite"):
            if getattr(scenario, body).rigid:
                raise ValueError(f"the lumped model treats the satellites as point masses; "
                                 f"{body}.rigid: true is not supported (use model 'ancf')")
        self.scenario = scenario
        self.orbit = Orbit(scenario.orbit)
        self._fcode, self._fpar = self.orbit.kernel_parameters()
        ts, ls = scenario.tether, scenario.lumped
        self.rhoA = ts.mass_per_length_kg_m
        self.EA = ts.axial_stiffness_n
        v0 = initial_pay_out_velocity(scenario) if initial_velocity is None else float(initial_velocity)
        if not math.isfinite(v0):
            raise ValueError(f"initial pay-out velocity must be finite, got {v0}")
        if not ts.tension_ignored and scenario.initial.length_m <= MIN_WINCH_LENGTH_M \
                and v0 <= 0.0:
            raise ValueError("the lumped model needs a tether to start from: initial.length_m "
                             f"= {scenario.initial.length_m} m and no pay-out")
        u, ud = _direction(scenario.initial)
        p = np.zeros(lk.N_PARAMS)
        p[lk.P_EA], p[lk.P_C], p[lk.P_RHOA] = self.EA, ts.damping_n_s, self.rhoA
        p[lk.P_M1], p[lk.P_M2] = scenario.master.mass_kg, scenario.subsatellite.mass_kg
        p[lk.P_TI] = 1.0 if ts.tension_ignored else 0.0
        p[lk.P_RTOL], p[lk.P_ATOLX], p[lk.P_ATOLV] = ls.rtol, ls.atol_position_m, ls.atol_velocity_m_s
        p[lk.P_STRAIN], p[lk.P_HMAX], p[lk.P_HMIN] = ls.strain_tolerance, ls.max_step_s, ls.min_step_s
        p[lk.P_INSERT], p[lk.P_MERGE] = ts.insert_length_m, ts.merge_length_m
        p[lk.P_UX:lk.P_UZ + 1] = u
        p[lk.P_MINLEN], p[lk.P_MAXEV] = 0.5 * MIN_WINCH_LENGTH_M, ls.max_events_per_advance
        self.EJ = ts.bending_stiffness_n_m2 if ts.bending else 0.0
        p[lk.P_EJ] = self.EJ
        self._p = p
        self._disturbed = scenario.dispersion.disturbance.active   # else its force stays 0
        self._t = 0.0
        self._v = v0
        self._paid = 0.0
        self._h = min(1e-3, ls.max_step_s)
        self._stats = np.zeros(lt.N_STATS)
        self.insertions = 0
        self.merges = 0
        self._work = None           # lt.workspace of the current bead count
        self._build_initial_state(v0, u, ud)

    # ------------------------------------------------------------------ set-up
    def _strain_profile(self, L, u):
        """Initial strain at arc length s (``initial.static_pretension``, as the ANCF model)."""
        ini, sc = self.scenario.initial, self.scenario
        if not (ini.static_pretension and not sc.tether.tension_ignored and self.EA > 0.0):
            return lambda s: 0.0 * s
        w = self.orbit.w if self.orbit.rotating else 0.0
        _, ud = _direction(ini)
        thd, ph = ini.in_plane_rate_rad_s, ini.out_of_plane_angle_rad
        k = max(0.0, w * w * (3.0 * u[2] ** 2 - u[1] ** 2) - 2.0 * w * thd * math.cos(ph) ** 2
                + float(ud @ ud))
        m1, m2 = sc.master.mass_kg, sc.subsatellite.mass_kg
        mred = reduced_mass(m1, m2)
        return lambda s: k * (mred * L + 0.5 * self.rhoA * (L * L - s * s)) / self.EA

    def _build_initial_state(self, v0, u, ud):
        sc, ts = self.scenario, self.scenario.tether
        ini = sc.initial
        lengths = initial_lengths(ini.length_m, ts.element_length_m, ts.merge_length_m)
        L = float(lengths.sum())
        Ld = v0 if ini.separation_rate_m_s is None else float(ini.separation_rate_m_s)
        s_beads = np.concatenate([[0.0], np.cumsum(lengths)])
        strain = self._strain_profile(L, u)
        sf = np.linspace(0.0, L, 2001)
        ef = strain(sf)
        df = np.concatenate([[0.0], np.cumsum(0.5 * (2.0 + ef[1:] + ef[:-1]) * np.diff(sf))])
        d_beads = np.interp(s_beads, sf, df)
        along = v0 + (Ld - v0) * d_beads / df[-1]
        X = d_beads[:, None] * u[None, :]
        V = along[:, None] * u[None, :] + d_beads[:, None] * ud[None, :]
        V[0] = 0.0
        self.lengths = lengths.astype(float)
        m = self.masses()
        if ini.origin == "center_of_mass":
            X -= (m @ X) / m.sum()
            V -= (m @ V) / m.sum()
        self.X, self.V = np.ascontiguousarray(X), np.ascontiguousarray(V)
        self.mode = np.zeros(len(lengths), dtype=np.int64)
        lk.flip_modes(self.X, self.V, self.lengths, self.lengths[0], self._v, self.mode, self._p,
                      np.empty(3))

    # ------------------------------------------------------------------ state
    @property
    def t(self) -> float:
        return self._t

    @property
    def deployed_length(self) -> float:
        """Unstretched tether length paid out [m]."""
        return float(self.lengths.sum())

    @property
    def steps(self) -> int:
        """Accepted integration steps since the start."""
        return int(self._stats[lt.ST_STEPS])

    @property
    def events(self) -> int:
        """Slack <-> taut transitions of segments located since the start."""
        return int(self._stats[lt.ST_EVENTS])

    @property
    def rejected_steps(self) -> int:
        return int(self._stats[lt.ST_REJECTED])

    @property
    def newton_iterations(self) -> int:
        return int(self._stats[lt.ST_NEWTON])

    def masses(self) -> np.ndarray:
        """Lumped bead masses now, master first [kg]."""
        m = np.empty(len(self.lengths) + 1)
        lk.bead_masses(self.lengths, self.lengths[0], self._paid, self._p, m)
        return m

    def axial_forces(self) -> np.ndarray:
        """N of every segment by the law of the module docstring, winch segment first [N]."""
        n = np.empty(len(self.lengths))
        lk.axial_forces(self.X, self.V, self.lengths, self.lengths[0], self._v, self._p, n)
        return n

    def integrals(self) -> dict:
        """``mass`` [kg], ``momentum`` (3) [kg m/s], ``kinetic`` [J] (relative to the
        orbital frame), ``strain`` energy ``sum EA l eps^2 / 2`` over taut segments [J]
        and ``bending`` energy ``E_b`` (:mod:`tss_dynamics.lumped_bending`) [J]."""
        m = self.masses()
        d = np.linalg.norm(np.diff(self.X, axis=0), axis=1)
        eps = np.maximum(d / self.lengths - 1.0, 0.0)
        ej = 0.0 if self.scenario.tether.tension_ignored else self.EJ
        bend = bending_forces(self.X, self.lengths, self.lengths[0], ej, np.zeros_like(self.X),
                              False, np.zeros((2, 1, 3, 3)), np.empty(3), np.empty(3))
        return {"mass": float(m.sum()), "momentum": m @ self.V,
                "kinetic": 0.5 * float(m @ np.einsum("ij,ij->i", self.V, self.V)),
                "strain": 0.5 * self.EA * float(self.lengths @ eps ** 2), "bending": float(bend)}

    # ------------------------------------------------------------------ stepping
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
            ``t_end`` before the current time or a non-finite command.
        SolverFailure
            The step fell below ``lumped.min_step_s``, too many slack/taut transitions,
            the tether was fully retrieved or the master ran out of stored tether.
        """
        check_advance(self._t, t_end, velocity, acceleration, _TIME_EPS)
        t0 = self._t
        tl = np.array([t0, float(velocity), float(acceleration), t0, self.lengths[0], self._paid])
        if not self._disturbed:   # the force stays zero: one piece, no spans to build
            self._integrate(t_end, velocity, acceleration, t0, tl)
        else:
            for t_stop, force in disturbance_spans(self.scenario.dispersion.disturbance,
                                                   self.scenario.orbit.altitude_m, t0, t_end):
                self._p[lk.P_FX:lk.P_FZ + 1] = force
                self._integrate(t_stop, velocity, acceleration, t0, tl)
        self._t = float(t_end)
        if not self._p[lk.P_M1] - self.rhoA * self._paid > 0.0:     # bead 0 of masses()
            raise SolverFailure(f"lumped model: the master's stored tether is used up at "
                                f"t = {self._t:.6g} s (master mass m1 - rhoA P <= 0)")

    def _integrate(self, t_end, velocity, acceleration, t0, tl) -> None:
        """Steps to ``t_end`` under the pay-out law ``tl`` set by :meth:`advance` at ``t0``."""
        while t_end - self._t > _TIME_EPS:
            if self._work is None or self._work[0].shape[1] != self.X.shape[0]:
                self._work = lt.workspace(self.X.shape[0])
            status, t, h = lt.advance_chain(self.X, self.V, self.lengths, self.mode, self._t,
                                            float(t_end), self._h, self._p, self._fcode,
                                            self._fpar, tl, self._stats, *self._work)
            self._t, self._h = float(t), float(h)
            self._paid = float(tl[lk.TL_P])
            self._v = float(velocity + acceleration * (self._t - t0))
            if status == lt.STATUS_DONE:
                break
            if status == lt.STATUS_INSERT:
                self._insert()
            elif status == lt.STATUS_MERGE:
                self._merge()
            else:
                raise SolverFailure(self._failure(status))
            tl[lk.TL_L0] = self.lengths[0]
        self._t = float(t_end)

    def _failure(self, status) -> str:
        where = f"at t = {self._t:.6g} s"
        if status == lt.STATUS_RETRIEVED:
            return f"the tether is fully retrieved {where} (deployed length {self.deployed_length:.4g} m)"
        if status == lt.STATUS_EVENTS:
            return (f"lumped model: more than {self._p[lk.P_MAXEV]:.0f} slack/taut transitions in "
                    f"one winch period {where} (lumped.max_events_per_advance)")
        return (f"lumped model: the error-controlled step fell below lumped.min_step_s = "
                f"{self._p[lk.P_HMIN]:g} s {where}")

    def _exit_velocity(self) -> np.ndarray:
        """Velocity of the material leaving the winch, ``v_0 + v e_0`` [m/s]."""
        d = self.X[1] - self.X[0]
        n = float(np.linalg.norm(d))
        e = d / n if n > 1e-9 else self._p[lk.P_UX:lk.P_UZ + 1]
        return self.V[0] + self._v * e

    def _relump(self, momentum_before: np.ndarray) -> None:
        """Remove the momentum defect of a remeshing by a uniform velocity shift."""
        m = self.masses()
        self.V += (momentum_before - m @ self.V) / m.sum()
        self.X = np.ascontiguousarray(self.X)
        self.V = np.ascontiguousarray(self.V)
        lk.flip_modes(self.X, self.V, self.lengths, self.lengths[0], self._v, self.mode, self._p,
                      np.empty(3))

    def _insert(self) -> None:
        """Split the winch segment: a new bead at material distance element_length_m from bead 1."""
        p_before = self.masses() @ self.V
        l0, lnom = self.lengths[0], self.scenario.tether.element_length_m
        f = lnom / l0
        x_new = self.X[1] + f * (self.X[0] - self.X[1])
        v_new = self.V[1] + f * (self._exit_velocity() - self.V[1])
        self.X = np.insert(self.X, 1, x_new, axis=0)
        self.V = np.insert(self.V, 1, v_new, axis=0)
        self.lengths = np.concatenate([[l0 - lnom, lnom], self.lengths[1:]])
        self.mode = np.insert(self.mode, 1, self.mode[0])
        self._relump(p_before)
        self.insertions += 1

    def _merge(self) -> None:
        """Remove bead 1: the winch segment takes over its neighbour (retrieval)."""
        p_before = self.masses() @ self.V
        self.X = np.delete(self.X, 1, axis=0)
        self.V = np.delete(self.V, 1, axis=0)
        self.lengths = np.concatenate([[self.lengths[0] + self.lengths[1]], self.lengths[2:]])
        self.mode = np.delete(self.mode, 1)
        self._relump(p_before)
        self.merges += 1

    # ------------------------------------------------------------------ output
    def probe(self) -> Probe:
        """:meth:`snapshot`'s probe from the segment forces and the end beads only."""
        n = self.axial_forces()
        return make_probe(self._t, self.deployed_length, float(np.linalg.norm(self.X[-1] - self.X[0])),
                          n[0], n[-1], n)

    def snapshot(self) -> Snapshot:
        n = self.axial_forces()
        rel = self.X[-1] - self.X[0]
        theta, phi = relative_angles(rel)
        att = [np.array(getattr(self.scenario, b).attitude_xyzw, dtype=float)
               for b in ("master", "subsatellite")]
        return Snapshot(
            t=self._t, model=self.name, deployed_length=self.deployed_length,
            deployment_velocity=self._v, distance=float(np.linalg.norm(rel)),
            in_plane_angle=theta, out_of_plane_angle=phi,
            node_positions=self.X.copy(), node_velocities=self.V.copy(),
            node_arc_length=np.concatenate([[0.0], np.cumsum(self.lengths)]),
            axial_force=n, tension_master=float(n[0]), tension_subsatellite=float(n[-1]),
            slack_elements=slack_count(n),
            master=BodyState("master", self.X[0].copy(), self.V[0].copy(), att[0]),
            subsatellite=BodyState("subsatellite", self.X[-1].copy(), self.V[-1].copy(), att[1]),
            newton_iterations=self.newton_iterations,
        )
