"""The optimal deployment problem: what the planner is asked to do (physics.md §2, §5, §7).

:class:`DeploymentProblem` holds the request in SI units, builds itself from a
:class:`tss_common.scenario.Scenario` (:meth:`DeploymentProblem.from_scenario`) or
from explicit arguments, says in plain sentences what is wrong with a request
(:meth:`DeploymentProblem.problems`) and provides the scaled planar dumbbell that the
transcriptions collocate.

Scaling (physics.md §7): time ``tau = w t`` with the orbit rate ``w = sqrt(mu / R0^3)``,
length ``Lambda = L / Lf``, tension ``u = T / (m w^2 Lf)``.  A prime below is
``d / d tau``.  The planar dumbbell of physics.md §2 becomes

    Lambda'' = Lambda [ (theta' - 1)^2 - 1 + 3 cos^2 theta ] - u
    theta''  = -2 (Lambda' / Lambda) (theta' - 1) - 3 sin theta cos theta

and station keeping (``Lambda' = theta = 0``) needs ``u = 3 Lambda``, i.e.
``T = 3 m w^2 L``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

from tss_common import planar_dumbbell
from tss_common.physics import orbital_rate as orbit_rate, station_keeping_tension  # the one orbit-rate formula
from tss_common.planar_dumbbell import reduced_mass

OBJECTIVES = ("optimal", "improved")
CONTROL_BOUNDS = ("bernstein", "dense", "lg")
"""Where the tension bounds may hold (:class:`tss_planner.gpm.GaussPseudospectral`)."""
REFINEMENTS = ("switches", "error")
"""Mesh refinement of :mod:`tss_planner.planner`: ``switches`` (arcs located, breaks at
the switch times as variables, residual refinement; :mod:`tss_planner.switches`) or
``error`` (ph refinement on the verified end-state error only).  ``lg`` bounds always
use ``error``: the classical GPM of the paper is reproduced unchanged."""
LAMBDA_FLOOR = 0.2
"""During the solve the length is kept above ``LAMBDA_FLOOR * min(L0, Lf)``: the
dumbbell is singular at L = 0 and IPOPT must not step there."""


@dataclass(frozen=True)
class ObjectiveWeights:
    """Weights of the running cost in scaled time (paper Eq. 47; physics.md §7).

    ``g = angle * theta^2 + rate * theta'^2 (+ acceleration * Lambda''^2 if improved)``.
    """

    angle: float = 1.0
    """Weight of theta^2 [1/rad^2]."""
    rate: float = 1.0
    """Weight of (d theta / d tau)^2 [1/rad^2]."""
    acceleration: float = 0.1
    """Weight of (d^2 Lambda / d tau^2)^2 (improved objective only) [-]."""


@dataclass(frozen=True)
class MeshOptions:
    """Initial mesh and refinement limits of the pseudospectral transcription."""

    intervals: int = 8
    """Number of mesh intervals of the first solve."""
    points_per_interval: int = 12
    """Legendre–Gauss points N per interval of the first solve."""
    clustering_ratio: float = 2.0
    """Length ratio of consecutive intervals (>= 1): intervals grow geometrically from
    the start, where the short tether makes the libration fast."""
    max_refinements: int = 5
    """Re-solves allowed when the verified error exceeds the tolerance."""
    max_points_per_interval: int = 16
    """Above this an interval is split instead of raised in degree (16 keeps every
    refined interval within the Bernstein bound of :mod:`tss_planner.gpm`)."""
    control_bounds: str = "bernstein"
    """Where the tension (and monotone pay-out) bounds hold, ``bernstein``, ``dense``
    or ``lg`` (:class:`tss_planner.gpm.GaussPseudospectral`)."""
    refinement: str = "switches"
    """``switches`` or ``error`` (:data:`REFINEMENTS`)."""


@dataclass(frozen=True)
class DeploymentProblem:
    """A deployment (Lf > L0) or retrieval (Lf < L0) of the planar dumbbell (physics.md §5).

    Constraints (the paper's Table 2 is lost; this is the project's choice, physics.md §7):
    ``L(0) = L0``, ``theta(0) = theta0``, ``theta'(0) = theta0'`` (default 0),
    ``L'(0) = initial_velocity`` if given, else free in
    ``[0, initial_velocity_max]`` (``[-initial_velocity_max, 0]`` for retrieval,
    ``[-v, v]`` if L0 = Lf), ``L(tf) = Lf``, ``L'(tf) = 0``, ``|theta(tf)| <= band`` and
    ``|d theta/d tau (tf)| <= band`` (equalities for band 0),
    ``Tmin <= T <= Tmax`` and, if ``monotone``, ``L' >= 0`` (``L' <= 0`` in retrieval;
    with L0 = Lf ``monotone`` has no direction and the length is left free: the
    zero-cost optimum is then station keeping, since theta = 0 throughout forces
    L' = 0 by the theta equation).

    Attributes are SI; see :meth:`problems` for what is accepted.  The plan runs on
    its own clock ``[0, duration]``; ``start_time_s`` is the mission time of its
    initial state (a re-plan), added to the profile's times.
    """

    initial_length_m: float = 10.0
    final_length_m: float = 600.0
    duration_s: float = 3000.0
    tension_min_n: float = 0.0
    tension_max_n: float = 0.4
    initial_velocity_max_m_s: float = 10.0
    initial_velocity_m_s: float | None = None
    """Pay-out velocity L'(0) [m/s], a constraint; ``None`` leaves it free (see above)."""
    initial_angle_rad: float = 0.0
    """In-plane angle theta(0) from the local vertical [rad]."""
    initial_angle_rate_rad_s: float = 0.0
    """theta'(0) relative to the orbital frame [rad/s]."""
    start_time_s: float = 0.0
    """Mission time of the initial state [s]."""
    strict: bool = False
    """If True, an IPOPT stop at ``Solved_To_Acceptable_Level`` is a failure."""
    reduced_mass_kg: float = 40.0
    orbit_rate_rad_s: float = orbit_rate(500e3)
    objective: str = "improved"
    weights: ObjectiveWeights = field(default_factory=ObjectiveWeights)
    monotone: bool = True
    final_angle_band_rad: float = 0.0
    tolerance_m: float = 0.1
    """Largest accepted verified final-state error [m] (see :mod:`tss_planner.verify`)."""
    sample_rate_hz: float = 1.0
    mesh: MeshOptions = field(default_factory=MeshOptions)
    scenario_name: str = ""

    # ------------------------------------------------------------------ factories
    @classmethod
    def from_scenario(cls, scenario: Any, **overrides: Any) -> "DeploymentProblem":
        """Problem of a scenario's ``planner`` section (physics.md §7 defaults).

        Parameters
        ----------
        scenario : tss_common.scenario.Scenario
            Uses ``planner``, ``initial`` (``length_m`` L0, ``in_plane_angle_rad``
            theta0, ``in_plane_rate_rad_s`` theta0', ``separation_rate_m_s`` L'(0) if
            not null), ``orbit.altitude_m`` (w) and
            ``master.mass_kg``, ``subsatellite.mass_kg`` (reduced mass).
        **overrides
            Any field of :class:`DeploymentProblem`, replacing the scenario's value.
            The largest refined degree (``MeshOptions.max_points_per_interval``) is
            not a scenario setting; it keeps the :class:`MeshOptions` default unless
            ``mesh`` is overridden.

        Returns
        -------
        DeploymentProblem
        """
        p = scenario.planner
        w = p.weights
        init = scenario.initial
        v0 = getattr(init, "separation_rate_m_s", None)
        kwargs = dict(
            initial_length_m=float(init.length_m),
            initial_velocity_m_s=None if v0 is None else float(v0),
            initial_angle_rad=float(getattr(init, "in_plane_angle_rad", 0.0)),
            initial_angle_rate_rad_s=float(getattr(init, "in_plane_rate_rad_s", 0.0)),
            strict=bool(getattr(p, "strict", False)),
            final_length_m=float(p.final_length_m),
            duration_s=float(p.duration_s),
            tension_min_n=float(p.tension_min_n),
            tension_max_n=float(p.tension_max_n),
            initial_velocity_max_m_s=float(p.initial_velocity_max_m_s),
            reduced_mass_kg=reduced_mass(float(scenario.master.mass_kg),
                                         float(scenario.subsatellite.mass_kg)),
            orbit_rate_rad_s=orbit_rate(float(scenario.orbit.altitude_m)),
            objective=str(p.objective),
            weights=ObjectiveWeights(float(w.angle), float(w.rate), float(w.acceleration)),
            monotone=bool(p.monotone),
            final_angle_band_rad=float(p.final_angle_band_rad),
            tolerance_m=float(p.tolerance_m),
            sample_rate_hz=float(p.sample_rate_hz),
            mesh=MeshOptions(
                intervals=int(p.intervals),
                points_per_interval=int(p.points_per_interval),
                clustering_ratio=float(p.clustering_ratio),
                max_refinements=int(p.max_refinements),
                control_bounds=str(p.control_bounds),
                refinement=str(getattr(p, "refinement", MeshOptions.refinement)),
            ),
            scenario_name=str(getattr(scenario, "name", "")),
        )
        kwargs.update(overrides)
        return cls(**kwargs)

    def with_changes(self, **changes: Any) -> "DeploymentProblem":
        """A copy with some fields replaced (``mesh`` may be given as a dict of changes)."""
        mesh = changes.get("mesh")
        if isinstance(mesh, dict):
            changes["mesh"] = replace(self.mesh, **mesh)
        return replace(self, **changes)

    # ------------------------------------------------------------------ validation
    def problems(self) -> list[str]:
        """Sentences describing every reason this request cannot be planned (empty if none).

        Returns
        -------
        list of str
        """
        out: list[str] = []

        def number(name: str, label: str, unit: str) -> float | None:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                out.append(f"The {label} must be a number, got {value!r}.")
                return None
            if not math.isfinite(value):
                out.append(f"The {label} must be a finite number, got {value!r} {unit}.")
                return None
            return float(value)

        l0 = number("initial_length_m", "initial tether length", "m")
        lf = number("final_length_m", "final tether length", "m")
        tf = number("duration_s", "deployment duration", "s")
        tmin = number("tension_min_n", "minimum tension", "N")
        tmax = number("tension_max_n", "maximum tension", "N")
        vmax = number("initial_velocity_max_m_s", "largest initial pay-out velocity", "m/s")
        mass = number("reduced_mass_kg", "reduced mass", "kg")
        rate = number("orbit_rate_rad_s", "orbit rate", "rad/s")
        band = number("final_angle_band_rad", "final angle band", "rad")
        tol = number("tolerance_m", "final-state tolerance", "m")
        fs = number("sample_rate_hz", "profile sample rate", "Hz")
        number("initial_angle_rad", "initial in-plane angle", "rad")
        number("initial_angle_rate_rad_s", "initial in-plane rate", "rad/s")
        number("start_time_s", "start time", "s")
        v0 = (None if self.initial_velocity_m_s is None else
              number("initial_velocity_m_s", "initial pay-out velocity", "m/s"))
        th0 = self.initial_angle_rad
        if isinstance(th0, (int, float)) and not isinstance(th0, bool) and abs(th0) >= math.pi / 2:
            out.append(f"The initial in-plane angle must lie within +-90 deg of the local "
                       f"vertical, got {th0} rad.")
        if (v0 is not None and l0 is not None and lf is not None and self.monotone
                and self.direction * v0 < 0.0):
            out.append(f"A monotone {'deployment' if self.direction > 0 else 'retrieval'} "
                       f"cannot start with a pay-out velocity of {v0} m/s (its sign is "
                       f"the other way); set monotone false or correct the velocity.")
        if l0 is not None and l0 <= 0.0:
            out.append(f"The initial tether length must be positive (the dumbbell is singular "
                       f"at zero length), got {l0} m.")
        if lf is not None and lf <= 0.0:
            out.append(f"The final tether length must be positive, got {lf} m.")
        if tf is not None and tf <= 0.0:
            out.append(f"The deployment duration must be positive, got {tf} s.")
        if tmin is not None and tmin < 0.0:
            out.append(f"The minimum tension must not be negative (a tether cannot push), "
                       f"got {tmin} N.")
        if tmax is not None and tmax <= 0.0:
            out.append(f"The maximum tension must be positive, got {tmax} N.")
        if tmin is not None and tmax is not None and tmin > tmax:
            out.append(f"The minimum tension {tmin} N exceeds the maximum tension {tmax} N.")
        if vmax is not None and vmax < 0.0:
            out.append(f"The largest initial pay-out velocity must not be negative, got {vmax} m/s.")
        if mass is not None and mass <= 0.0:
            out.append(f"The reduced mass must be positive, got {mass} kg.")
        if rate is not None and rate <= 0.0:
            out.append(f"The orbit rate must be positive, got {rate} rad/s.")
        if band is not None and band < 0.0:
            out.append(f"The final angle band must not be negative, got {band} rad.")
        if tol is not None and tol <= 0.0:
            out.append(f"The final-state tolerance must be positive, got {tol} m.")
        if fs is not None and fs <= 0.0:
            out.append(f"The profile sample rate must be positive, got {fs} Hz.")
        if self.objective not in OBJECTIVES:
            out.append(f"The objective must be one of {', '.join(OBJECTIVES)}, got {self.objective!r}.")
        for name in ("angle", "rate", "acceleration"):
            v = getattr(self.weights, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
                out.append(f"The {name} weight must be a finite number >= 0, got {v!r}.")
        m = self.mesh
        for name, low in (("intervals", 1), ("points_per_interval", 2), ("max_refinements", 0),
                          ("max_points_per_interval", 2)):
            v = getattr(m, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < low:
                out.append(f"The mesh setting {name} must be an integer >= {low}, got {v!r}.")
        r = m.clustering_ratio
        if isinstance(r, bool) or not isinstance(r, (int, float)) or not math.isfinite(r) or r < 1.0:
            out.append(f"The mesh clustering ratio must be a number >= 1, got {r!r}.")
        if m.refinement not in REFINEMENTS:
            out.append(f"The mesh refinement must be one of {', '.join(REFINEMENTS)}, "
                       f"got {m.refinement!r}.")
        if not isinstance(self.strict, bool):
            out.append(f"The strict option must be true or false, got {self.strict!r}.")
        if m.control_bounds not in CONTROL_BOUNDS:
            out.append(f"The control bounds must be one of {', '.join(CONTROL_BOUNDS)}, "
                       f"got {m.control_bounds!r}.")
        return out

    def validate(self) -> "DeploymentProblem":
        """Raise :class:`ValueError` listing every problem; return ``self`` if none."""
        issues = self.problems()
        if issues:
            raise ValueError(" ".join(issues))
        return self

    def minimum_deployment_time_s(self) -> float:
        """Rigorous lower bound on the duration of a monotone deployment [s].

        With ``T >= 0`` and ``L' >= 0`` the Jacobi integral of the relative motion,
        ``C = |v|^2 / 2 - 3 w^2 z^2 / 2`` (physics.md §1: Coriolis does no work), can
        only decrease, ``dC/dt = -T L' / m``.  With ``|v|^2 = L'^2 + L^2 theta'^2`` and
        ``z = L cos theta`` this gives ``L'^2 <= |v|^2 <= a^2 + b^2 L^2``, ``b = sqrt(3) w``,
        ``a^2 = 2 C(0) = L'(0)^2 + L0^2 theta0'^2 - b^2 L0^2 cos^2 theta0`` (``L'(0)`` at
        its largest allowed value), and so

            tf >= (1 / b) ln[ (b Lf + sqrt(a^2 + b^2 Lf^2)) / (b L0 + sqrt(a^2 + b^2 L0^2)) ],

        which for a start at rest on the vertical (``a^2 = v0^2 - b^2 L0^2``) is the
        bound with ``b L0 + v0`` in the denominator.

        Returns
        -------
        float
            The bound [s]; 0 unless this is a monotone deployment with ``Tmin >= 0``.
        """
        if not (self.monotone and self.direction > 0 and self.tension_min_n >= 0.0):
            return 0.0
        b = math.sqrt(3.0) * self.orbit_rate_rad_s
        v = (self.initial_velocity_max_m_s if self.initial_velocity_m_s is None
             else self.initial_velocity_m_s)
        l0, lf = self.initial_length_m, self.final_length_m
        a2 = (v * v + (l0 * self.initial_angle_rate_rad_s) ** 2
              - (b * l0 * math.cos(self.initial_angle_rad)) ** 2)
        top = b * lf + math.sqrt(max(a2 + b * b * lf * lf, 0.0))
        bottom = b * l0 + math.sqrt(max(a2 + b * b * l0 * l0, 0.0))
        return math.log(top / bottom) / b

    def feasibility_problems(self) -> list[str]:
        """Sentences for requests provably infeasible before any solve (valid input assumed).

        Returns
        -------
        list of str
        """
        out = []
        t_min = self.minimum_deployment_time_s()
        if self.duration_s < t_min:
            out.append(
                f"The final length {self.final_length_m:g} m cannot be reached in "
                f"{self.duration_s:g} s: even with no tension at all, a monotone pay-out that "
                f"starts at {self._start_velocity_text()} needs at least {t_min:.4g} s "
                f"(Jacobi-integral bound); lengthen the duration or raise the initial "
                f"velocity limit.")
        return out

    def _start_velocity_text(self) -> str:
        if self.initial_velocity_m_s is None:
            return f"{self.initial_velocity_max_m_s:g} m/s"
        return f"{self.initial_velocity_m_s:g} m/s (fixed)"

    # ------------------------------------------------------------------ scaling
    @property
    def direction(self) -> int:
        """+1 for deployment (Lf > L0), -1 for retrieval (Lf < L0), 0 for station keeping."""
        if self.final_length_m > self.initial_length_m:
            return 1
        if self.final_length_m < self.initial_length_m:
            return -1
        return 0

    @property
    def tau_final(self) -> float:
        """Scaled duration ``w tf`` [rad]."""
        return self.orbit_rate_rad_s * self.duration_s

    @property
    def lambda_initial(self) -> float:
        """Scaled initial length ``L0 / Lf`` [-]."""
        return self.initial_length_m / self.final_length_m

    @property
    def tension_scale_n(self) -> float:
        """Tension unit ``m w^2 Lf`` of the scaled control u [N]."""
        return self.reduced_mass_kg * self.orbit_rate_rad_s ** 2 * self.final_length_m

    @property
    def velocity_scale_m_s(self) -> float:
        """Velocity unit ``w Lf`` of ``d Lambda / d tau`` [m/s]."""
        return self.orbit_rate_rad_s * self.final_length_m

    @property
    def station_keeping_tension_n(self) -> float:
        """``3 m w^2 Lf``, the tension holding the final length on the vertical [N] (§2)."""
        return station_keeping_tension(self.reduced_mass_kg, self.orbit_rate_rad_s, self.final_length_m)

    def initial_velocity_bounds(self) -> tuple[float, float]:
        """Bounds of the scaled initial pay-out velocity ``d Lambda / d tau (0)`` [-]."""
        if self.initial_velocity_m_s is not None:
            v0 = self.initial_velocity_m_s / self.velocity_scale_m_s
            return v0, v0
        v = self.initial_velocity_max_m_s / self.velocity_scale_m_s
        if self.direction > 0:
            return 0.0, v
        if self.direction < 0:
            return -v, 0.0
        return -v, v

    def initial_state_bounds(self) -> tuple[list, list]:
        """Lower and upper bounds of the scaled initial state ``X(0)``.

        ``(Lambda, Lambda', theta, d theta / d tau)``: ``L0 / Lf``, the velocity bounds of
        :meth:`initial_velocity_bounds`, ``theta0`` and ``theta0' / w``.
        """
        lo_v, hi_v = self.initial_velocity_bounds()
        th, dth = self.initial_angle_rad, self.initial_angle_rate_rad_s / self.orbit_rate_rad_s
        return ([self.lambda_initial, lo_v, th, dth], [self.lambda_initial, hi_v, th, dth])

    def lambda_floor(self) -> float:
        """Lower bound on Lambda during the solve (see :data:`LAMBDA_FLOOR`) [-]."""
        return LAMBDA_FLOOR * min(self.lambda_initial, 1.0)


def scaled_dynamics(x, u, sin, cos):
    """Right-hand side of the scaled planar dumbbell (physics.md §2, module docstring):
    :func:`tss_common.planar_dumbbell.rhs` with ``w = 1``.

    Works on CasADi symbols and on NumPy arrays alike: the caller passes the
    matching ``sin`` and ``cos``.

    Parameters
    ----------
    x : sequence of 4
        ``(Lambda, Lambda', theta, theta')`` [-, -, rad, -].
    u : scalar
        Scaled tension ``T / (m w^2 Lf)`` [-].
    sin, cos : callable
        Trigonometric functions for the type of ``x``.

    Returns
    -------
    list of 4
        ``(Lambda', Lambda'', theta', theta'')``.
    """
    return planar_dumbbell.rhs(x, u, 1.0, sin, cos)


def running_cost(x, u, objective: str, weights, sin, cos):
    """Running cost of the objective in scaled time (paper Eq. 47; physics.md §7).

    ``optimal``: ``a theta^2 + r theta'^2``; ``improved`` adds ``c Lambda''^2``.

    Parameters
    ----------
    x, u, sin, cos
        As for :func:`scaled_dynamics`.
    objective : {"optimal", "improved"}
    weights : sequence of 3
        ``(a, r, c)`` as in :class:`ObjectiveWeights` (numbers or CasADi symbols).

    Returns
    -------
    scalar
        Integrand of the cost per unit scaled time [-].
    """
    a, r, c = weights[0], weights[1], weights[2]
    g = a * x[2] ** 2 + r * x[3] ** 2
    if objective == "improved":
        g = g + c * scaled_dynamics(x, u, sin, cos)[1] ** 2
    return g
