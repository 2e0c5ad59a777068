"""The scenario settings tree: every parameter of a mission, with SI units and defaults.

A scenario is one YAML document (see ``scenarios/default.yaml`` in this package for a
copy with every key commented).  It may start with ``base: NAME`` to inherit another
shipped scenario and override only what differs.  :func:`load_scenario` finds shipped
scenarios by name (``share/tss_common/scenarios/NAME.yaml`` of the install, or the
source tree) or reads a file path, merges the ``base`` chain and validates the result
into a :class:`Scenario`.

Frames: the orbital frame ``Oxyz`` of ``physics.md`` §1 (x flight direction, z nadir,
y = z × x).  Quaternions are ``[x, y, z, w]`` as in ``geometry_msgs``; angles in rad.
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import List, Optional

import yaml

from tss_common.dispersion_settings import DispersionSettings
from tss_common.settings import SettingsError, as_dict, build, deep_merge


class ScenarioLoader(yaml.SafeLoader):
    """PyYAML's safe loader with YAML 1.2's float rule.

    PyYAML follows YAML 1.1, where a float needs a dot and a signed exponent
    (``1.0e+9``): ``1e9`` and ``1.0e9`` would load as strings.  Users write them that
    way, so numbers with an unsigned or dot-less exponent are floats here too.
    """


ScenarioLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."))

PACKAGE = "tss_common"


def _vec(default, **meta):
    return field(default_factory=lambda: list(default), metadata={"length": 3, **meta})


@dataclass
class OrbitSettings:
    """Reference circular orbit and the force field felt in the orbital frame."""

    altitude_m: float = field(default=500e3, metadata={"gt": 0.0})
    """Altitude of the reference orbit above the mean Earth radius 6 371 km [m]."""
    field: str = field(default="hill", metadata={"choices": ("hill", "two_body", "uniform")})
    """``hill``: linearised CW forces (default, the paper's); ``two_body``: exact
    differential gravity in the rotating frame; ``uniform``: a constant acceleration
    field and no frame rotation (ground rigs, laboratory checks)."""
    uniform_acceleration_m_s2: List[float] = _vec([0.0, 0.0, 9.81])
    """Acceleration of the ``uniform`` field in the orbital frame [m/s^2]."""


@dataclass
class BodySettings:
    """An end body (master satellite with the winch, or the subsatellite)."""

    mass_kg: float = field(default=500.0, metadata={"gt": 0.0})
    inertia_kg_m2: List[float] = _vec([100.0, 100.0, 100.0], min=0.0)
    """Principal moments of inertia about body axes x, y, z [kg m^2]."""
    attachment_offset_m: List[float] = _vec([0.0, 0.0, 0.0])
    """Tether attachment point in body axes, from the centre of mass [m]."""
    attitude_xyzw: List[float] = field(
        default_factory=lambda: [0.0, 0.0, 0.0, 1.0], metadata={"length": 4})
    """Initial attitude quaternion of the body relative to the orbital frame."""
    angular_velocity_rad_s: List[float] = _vec([0.0, 0.0, 0.0])
    """Initial angular velocity relative to the orbital frame, orbital axes [rad/s]."""
    rigid: bool = False
    """Integrate the attitude (rigid body) instead of treating the body as a point mass."""

    def validate(self):
        q = self.attitude_xyzw
        if abs(math.sqrt(sum(c * c for c in q)) - 1.0) > 1e-6:
            raise ValueError(f"attitude_xyzw must be a unit quaternion, got {q}")


def _master():
    """Master S1: 500 kg as a uniform box 1.0 x 0.9 x 1.1 m (body x, y, z), so
    ``J = m (b^2 + c^2) / 12`` = [84.2, 92.1, 75.4] kg m^2; Jy > Jx > Jz is the
    gravity-gradient stable ordering with body z along the nadir (docs/attitude.md;
    the paper's Table 1 with the real values is lost)."""
    return BodySettings(mass_kg=500.0, inertia_kg_m2=[84.2, 92.1, 75.4])


def _subsatellite():
    """Subsatellite S2: 43.5 kg as a uniform box 0.36 x 0.32 x 0.40 m, so
    ``J`` = [0.951, 1.05, 0.841] kg m^2 (the paper's [0, 0, -0.2] m attachment is then
    the centre of its zenith face; docs/attitude.md)."""
    return BodySettings(mass_kg=43.5, inertia_kg_m2=[0.951, 1.05, 0.841])


@dataclass
class TetherSettings:
    """Tether material, cross-section and discretisation."""

    diameter_m: float = field(default=1.0e-3, metadata={"gt": 0.0})
    density_kg_m3: float = field(default=970.0, metadata={"gt": 0.0})
    youngs_modulus_pa: float = field(default=3.0e10, metadata={"min": 0.0})
    """Young's modulus E of the solid section [Pa] (3e10: the effective modulus of a
    braided UHMWPE tether, about 30 % of the fibre's; docs/calibration.md)."""
    damping_n_s: float = field(default=2000.0, metadata={"min": 0.0})
    """Kelvin–Voigt coefficient c of the axial force ``N = EA eps + c eps_dot`` [N s]
    (2000 N s: a damping ratio of about 4 % on the 600 m station-keeping axial mode,
    see docs/calibration.md)."""
    bending: bool = True
    """Include the bending term ``EJ kappa`` (J of a solid circular section)."""
    material_law: str = field(default="tension_only_gated",
                              metadata={"choices": ("tension_only_gated", "tension_only", "symmetric")})
    """``tension_only_gated`` (the default): ``N = G(eps) max(0, EA eps + c eps_dot)``
    with ``G`` a C1 step in the strain, so a tether with ``eps <= 0`` carries no force,
    damping included (physics.md §3: a slack tether carries no force at all);
    ``tension_only``: ``N = max(0, EA eps + c eps_dot)``, under which a compressed
    tether being straightened pulls with ``c eps_dot``; ``symmetric``: the tether may
    push."""
    slack_smoothing_strain: float = field(default=1e-7, metadata={"min": 0.0})
    """Half-width of the strain band over which the tension-only kink is smoothed [-]."""
    tension_ignored: bool = False
    """Switch the tether's elastic and damping forces off (paper Sec. 5.1.1)."""
    element_length_m: float = field(default=30.0, metadata={"gt": 0.0})
    """Nominal length of every element but the winch element [m]."""
    insert_length_m: float = field(default=45.0, metadata={"gt": 0.0})
    """The winch element is split when it grows longer than this [m]."""
    merge_length_m: float = field(default=1.0, metadata={"gt": 0.0})
    """On retrieval the winch element is merged with its neighbour below this [m]."""
    gauss_points: int = field(default=5, metadata={"min": 2, "max": 10})
    """Gauss–Legendre points per element for mass, forces and reported tension."""

    @property
    def area_m2(self) -> float:
        """Cross-section ``A = pi d^2 / 4`` of the solid circular section [m^2]."""
        return math.pi * self.diameter_m ** 2 / 4.0

    @property
    def axial_stiffness_n(self) -> float:
        """``EA`` [N]."""
        return self.youngs_modulus_pa * self.area_m2

    @property
    def bending_stiffness_n_m2(self) -> float:
        """``EJ`` with ``J = pi d^4 / 64`` of the solid circular section [N m^2]."""
        return self.youngs_modulus_pa * math.pi * self.diameter_m ** 4 / 64.0

    @property
    def mass_per_length_kg_m(self) -> float:
        """``rho A`` [kg/m]."""
        return self.density_kg_m3 * self.area_m2

    def validate(self):
        if self.insert_length_m <= self.element_length_m:
            raise ValueError("insert_length_m must exceed element_length_m")
        if self.merge_length_m >= self.element_length_m:
            raise ValueError("merge_length_m must be below element_length_m")


@dataclass
class InitialSettings:
    """Initial configuration: the tether straight between the attachment points."""

    length_m: float = field(default=10.0, metadata={"min": 0.0})
    """Initial deployed (unstretched) tether length L0 [m]."""
    in_plane_angle_rad: float = 0.0
    """theta0, from the local vertical (z), positive ahead in flight direction [rad]."""
    in_plane_rate_rad_s: float = 0.0
    """theta0' relative to the orbital frame [rad/s]."""
    out_of_plane_angle_rad: float = 0.0
    out_of_plane_rate_rad_s: float = 0.0
    separation_rate_m_s: Optional[float] = None
    """Initial rate of change of the distance; ``null`` = the deployment velocity at t=0."""
    origin: str = field(default="center_of_mass", metadata={"choices": ("center_of_mass", "master")})
    """Where the orbital-frame origin O sits at t=0: the system's centre of mass (which
    then stays at O under the Hill field) or the master's centre of mass."""
    static_pretension: bool = False
    """ANCF model only: start the tether stretched to the quasi-static tension of the
    initial motion (the dumbbell's ``T = m L (3 w^2 u_z^2 - w^2 u_y^2 - 2 w theta'
    cos^2 phi + |u'|^2)`` plus the tether's own share) instead of at zero strain, so
    a station-keeping start does not begin with a tension transient."""


@dataclass
class DeploymentSettings:
    """The winch pay-out velocity v(t) = -x1_dot (positive deploys)."""

    kind: str = field(default="plan", metadata={"choices": ("constant", "table", "profile", "plan")})
    """``constant``: ``velocity_m_s``; ``table``: piecewise linear in ``table``;
    ``profile``: a CSV written by ``./tss plan``; ``plan``: solve the ``planner``
    section at start."""
    velocity_m_s: float = 0.0
    table: List[List[float]] = field(default_factory=list)
    """Rows ``[t_s, v_m_s]``, times increasing; held constant after the last row."""
    profile_file: str = ""
    """Path of a planner profile CSV (relative paths: to the scenario file)."""

    def validate(self):
        if self.kind == "table":
            if len(self.table) < 1 or any(len(r) != 2 for r in self.table):
                raise ValueError("table needs rows [t_s, v_m_s]")
            ts = [r[0] for r in self.table]
            if any(b <= a for a, b in zip(ts, ts[1:])):
                raise ValueError("table times must increase")
        if self.kind == "profile" and not self.profile_file:
            raise ValueError("kind 'profile' needs profile_file")


@dataclass
class PlannerWeights:
    """Weights of the planner objective (scaled time tau = w t, Lambda = L / Lf)."""

    angle: float = field(default=1.0, metadata={"min": 0.0})
    """Weight of theta^2 (the in-plane angle)."""
    rate: float = field(default=1.0, metadata={"min": 0.0})
    """Weight of (d theta / d tau)^2."""
    acceleration: float = field(default=0.1, metadata={"min": 0.0})
    """Weight of (d^2 Lambda / d tau^2)^2; used by the ``improved`` objective only."""


@dataclass
class PlannerSettings:
    """Optimal deployment problem solved by the Gauss pseudospectral planner."""

    objective: str = field(default="improved", metadata={"choices": ("optimal", "improved")})
    final_length_m: float = field(default=600.0, metadata={"gt": 0.0})
    duration_s: float = field(default=3000.0, metadata={"gt": 0.0})
    tension_min_n: float = 0.0
    tension_max_n: float = 0.4
    initial_velocity_max_m_s: float = field(default=10.0, metadata={"min": 0.0})
    monotone: bool = True
    """Require L' >= 0 during deployment (L' <= 0 during retrieval)."""
    final_angle_band_rad: float = field(default=math.radians(1.0), metadata={"min": 0.0})
    """``|theta(tf)|`` and ``|d theta / d tau (tf)|`` may be up to this instead of 0 [rad]
    (1 deg: the dumbbell then librates by ~1.15 deg in station keeping, the paper's
    1.16 deg, see docs/calibration.md)."""
    weights: PlannerWeights = field(default_factory=PlannerWeights)
    intervals: int = field(default=8, metadata={"min": 1})
    points_per_interval: int = field(default=12, metadata={"min": 2})
    clustering_ratio: float = field(default=2.0, metadata={"min": 1.0})
    """Geometric growth of interval lengths from the start of the mesh."""
    control_bounds: str = field(default="bernstein",
                                metadata={"choices": ("bernstein", "dense", "lg")})
    """Where the tension bounds hold: ``bernstein`` everywhere (on the Bernstein
    coefficients of the tension polynomial), ``dense`` at extra points between the
    collocation points, ``lg`` at the collocation points only (the classical GPM, the
    paper's; between the points the flown tension may leave the bounds)."""
    max_refinements: int = field(default=5, metadata={"min": 0})
    """Mesh refinements allowed when the verified error exceeds the tolerance."""
    refinement: str = field(default="switches", metadata={"choices": ("switches", "error")})
    """``switches``: for the optimal objective, meshes with breaks at the detected
    switch times (as NLP variables) and ph refinement on the collocation residual, then
    on the verified error; ``error``: ph refinement on the verified error only (the
    planner before switch resolution).  ``control_bounds: lg`` always uses ``error``."""
    strict: bool = False
    """Treat IPOPT's ``Solved_To_Acceptable_Level`` as a failure."""
    tolerance_m: float = field(default=0.1, metadata={"gt": 0.0})
    """Largest accepted final-state error of the verified plan [m]."""
    sample_rate_hz: float = field(default=1.0, metadata={"gt": 0.0})

    def validate(self):
        if self.tension_min_n > self.tension_max_n:
            raise ValueError("tension_min_n must not exceed tension_max_n")


@dataclass
class FeedbackSettings:
    """Time-varying LQR tracking of the plan (``winch.mode: feedback``, docs/closed-loop.md).

    Bryson's rule: the state weights are ``1 / tolerance^2`` of the length [m], velocity
    [m/s], angle [rad] and angle rate [rad/s] errors, the control weight
    ``1 / tolerance^2`` of the acceleration correction [m/s^2]."""

    rate_hz: float = field(default=1.0, metadata={"gt": 0.0})
    """How often the state is sampled and the correction updated [Hz of simulation time];
    at most the control rate ``1 / control_period_s``."""
    length_tolerance_m: float = field(default=1.0, metadata={"gt": 0.0})
    angle_tolerance_rad: float = field(default=math.radians(1.0), metadata={"gt": 0.0})
    rate_tolerance_rad_s: float = field(default=1.0e-3, metadata={"gt": 0.0})
    velocity_tolerance_m_s: float = field(default=0.05, metadata={"gt": 0.0})
    acceleration_tolerance_m_s2: float = field(default=1.0e-3, metadata={"gt": 0.0})
    """Weight of the acceleration correction, the control (1 mm/s^2: ~0.04 N of tension
    on the default 40 kg reduced mass) [m/s^2]."""
    state_timeout_s: float = field(default=5.0, metadata={"gt": 0.0})
    """No state for longer than this [s of simulation time]: fall back to the open-loop plan."""
    replan_threshold_rad: float = field(default=0.0, metadata={"min": 0.0})
    """An angle error from the plan above this asks the planner once for a new plan from
    the measured state to the same end state and time [rad]; 0: never."""
    slack_guard_fraction: float = field(default=0.5, metadata={"min": 0.0, "max": 1.0})
    """Tension guard (docs/closed-loop.md): below this fraction of the planned tension, with
    the tether no more stretched than that tension would stretch it, the pay-out is held
    at the measured separation rate or below; 0 switches the lower guard off [-]."""
    slack_gain_1_s: float = field(default=0.2, metadata={"min": 0.0})
    """Rate at which the tension guard takes up a stretch shortfall (slack) or excess
    [1/s]; its loop factor per feedback sample, slack_gain_1_s / rate_hz, must be below 2."""
    start_velocity: str = field(default="plan", metadata={"choices": ("plan", "measured")})
    """Where the first command starts: ``plan``, the planned velocity at t = 0 (the winch
    drive has been following the plan); ``measured``, the winch velocity of the state at
    t = 0 (a reel running free until the controller takes over, e.g. drawn off by the
    ejection, ``dispersion.ejection_draws_tether``); without a state there, the plan's."""
    tension_ripple_n: float = field(default=0.0, metadata={"min": 0.0})
    """Rate limit of the LQR correction matched to the tether's axial mode: the correction
    of the pay-out acceleration changes by at most ``pi dT / (m T_ax)`` per second, ``m``
    the reduced mass, ``T_ax = 2 pi (m L / EA)^1/2`` the axial period at the measured
    length, so that it excites an axial tension oscillation of at most this amplitude
    (docs/closed-loop.md) [N]; 0: no limit."""


@dataclass
class WinchSettings:
    """Winch controller: command stream and actuator limits."""

    control_period_s: float = field(default=0.1, metadata={"gt": 0.0})
    velocity_max_m_s: float = field(default=10.0, metadata={"min": 0.0})
    velocity_min_m_s: float = -10.0
    acceleration_max_m_s2: float = field(default=1.0, metadata={"min": 0.0})
    mode: str = field(default="open_loop", metadata={"choices": ("open_loop", "feedback")})
    """``open_loop``: stream the planned velocity; ``feedback``: the plan's velocity plus a
    time-varying LQR correction from the measured state (:mod:`tss_dynamics.feedback`)."""
    feedback: FeedbackSettings = field(default_factory=FeedbackSettings)
    horizon_s: float = field(default=1.0, metadata={"gt": 0.0})
    """Simulation time one winch command message covers, rounded to whole control
    periods, at least one (tss_msgs/WinchCommand.msg, tss_dynamics/horizon.py) [s]."""

    def validate(self):
        if self.mode == "feedback" and self.feedback.rate_hz * self.control_period_s > 1.0 + 1e-9:
            raise ValueError(f"feedback.rate_hz = {self.feedback.rate_hz:g} Hz exceeds the control "
                             f"rate 1 / control_period_s = {1.0 / self.control_period_s:g} Hz")
        if self.mode == "feedback" and self.feedback.slack_gain_1_s >= 2.0 * self.feedback.rate_hz:
            raise ValueError(f"feedback.slack_gain_1_s = {self.feedback.slack_gain_1_s:g} 1/s is not "
                             f"below 2 rate_hz = {2.0 * self.feedback.rate_hz:g} 1/s: the tension "
                             f"guard's sampled slack take-up would diverge")
        if self.velocity_min_m_s > self.velocity_max_m_s:
            raise ValueError(f"velocity_min_m_s = {self.velocity_min_m_s:g} exceeds "
                             f"velocity_max_m_s = {self.velocity_max_m_s:g}")


@dataclass
class IntegratorSettings:
    """HHT-alpha for the index-3 DAE (physics.md §4)."""

    step_s: float = field(default=0.05, metadata={"gt": 0.0})
    alpha: float = field(default=-0.1, metadata={"min": -1.0 / 3.0, "max": 0.0})
    newton_tolerance: float = field(default=1e-6, metadata={"gt": 0.0})
    """Relative tolerance of Newton's iteration (the ANCF model applies it to the force
    residual relative to the largest force of the iterate, see ``integrator.py``)."""
    max_newton_iterations: int = field(default=15, metadata={"min": 1})
    min_step_s: float = field(default=1e-5, metadata={"gt": 0.0})
    """A step that fails to converge is halved down to this, then the run fails."""
    jacobian_reuse_steps: int = field(default=50, metadata={"min": 0})
    """ANCF model: the factorised (exact) Newton Jacobian is kept for up to this many
    steps while every correction cuts the residual at least threefold, and re-evaluated
    otherwise (as Negrut et al. 2007 keep the iteration matrix); 0 = full Newton, a
    fresh Jacobian at every iteration.  Accuracy is set by ``newton_tolerance`` on the
    true residual either way; this only trades Jacobians for iterations."""
    max_tension_change_n: float = field(default=0.02, metadata={"min": 0.0})
    """ANCF model: a step in which the axial force at a Gauss point changes by more than
    this plus 25 % is rejected and retried with half the step, down to ``step_s / 64``
    [N].  A slack tether snapping taut is a stiff impact that large steps integrate
    with a spurious energy gain; 0 switches the limit off."""

    def validate(self):
        if self.min_step_s > self.step_s:
            raise ValueError(f"min_step_s = {self.min_step_s:g} s exceeds step_s = {self.step_s:g} s")


@dataclass
class LumpedSettings:
    """Lumped-mass tether (``model: lumped``, :mod:`tss_dynamics.lumped`).

    The segment lengths, insertion and merging follow ``tether.element_length_m``,
    ``insert_length_m`` and ``merge_length_m``; these are the integrator's settings
    (TR-BDF2 with error control and slack/taut event location)."""

    rtol: float = field(default=1e-6, metadata={"gt": 0.0})
    """Relative error tolerance on bead positions and velocities [-]."""
    atol_position_m: float = field(default=1e-4, metadata={"gt": 0.0})
    """Absolute error tolerance on bead positions [m]."""
    atol_velocity_m_s: float = field(default=1e-5, metadata={"gt": 0.0})
    """Absolute error tolerance on bead velocities [m/s]."""
    strain_tolerance: float = field(default=1e-8, metadata={"gt": 0.0})
    """Error tolerance on every segment's strain [-] (1e-8: 0.2 mN of EA eps at the
    default EA = 2.4e4 N)."""
    max_step_s: float = field(default=1.0, metadata={"gt": 0.0})
    """Largest integration step [s]."""
    min_step_s: float = field(default=1e-10, metadata={"gt": 0.0})
    """The run fails when error control asks for a step below this [s]."""
    max_events_per_advance: int = field(default=200000, metadata={"min": 1})
    """Most slack/taut transitions in one winch period before the run fails."""


@dataclass
class OutputSettings:
    rate_hz: float = field(default=1.0, metadata={"gt": 0.0})
    """Rate of the state topics in the bag / on the graph [Hz of simulation time]."""


@dataclass
class Scenario:
    """A complete mission: the root of the settings tree."""

    name: str = "unnamed"
    description: str = ""
    base: str = ""
    """Name of a shipped scenario this one overrides (already merged when loaded)."""
    model: str = field(default="ancf", metadata={"choices": ("ancf", "dumbbell", "analytic", "lumped")})
    end_time_s: float = field(default=10000.0, metadata={"gt": 0.0})
    orbit: OrbitSettings = field(default_factory=OrbitSettings)
    master: BodySettings = field(default_factory=_master)
    subsatellite: BodySettings = field(default_factory=_subsatellite)
    tether: TetherSettings = field(default_factory=TetherSettings)
    initial: InitialSettings = field(default_factory=InitialSettings)
    deployment: DeploymentSettings = field(default_factory=DeploymentSettings)
    planner: PlannerSettings = field(default_factory=PlannerSettings)
    winch: WinchSettings = field(default_factory=WinchSettings)
    integrator: IntegratorSettings = field(default_factory=IntegratorSettings)
    lumped: LumpedSettings = field(default_factory=LumpedSettings)
    output: OutputSettings = field(default_factory=OutputSettings)
    dispersion: DispersionSettings = field(default_factory=DispersionSettings)
    """How the flown system differs from this nominal one (:mod:`tss_dynamics.dispersion`)."""
    source: str = ""
    """File the scenario was read from (set by the loader)."""

    def validate(self):
        fb = self.winch.feedback
        if self.winch.mode == "feedback" and fb.state_timeout_s <= 1.0 / self.output.rate_hz:
            raise ValueError(f"winch.feedback.state_timeout_s = {fb.state_timeout_s:g} s must exceed "
                             f"the state's output interval 1 / output.rate_hz = "
                             f"{1.0 / self.output.rate_hz:g} s, or the feedback falls back "
                             f"between every two states")

    def to_dict(self) -> dict:
        return as_dict(self)

    def resolve_path(self, path: str) -> Path:
        """A path written in the scenario, relative to the scenario file."""
        p = Path(path).expanduser()
        if not p.is_absolute() and self.source:
            p = Path(self.source).parent / p
        return p


def scenario_dirs() -> list[Path]:
    """Directories searched for scenarios by name, first match wins."""
    dirs = []
    extra = os.environ.get("TSS_SCENARIO_PATH")
    if extra:
        dirs += [Path(p) for p in extra.split(os.pathsep) if p]
    try:
        from ament_index_python.packages import get_package_share_directory
        dirs.append(Path(get_package_share_directory(PACKAGE)) / "scenarios")
    except Exception:  # not installed through colcon: fall back to the source tree
        pass
    dirs.append(Path(__file__).resolve().parent.parent / "scenarios")
    return dirs


def available_scenarios() -> list[str]:
    names = set()
    for d in scenario_dirs():
        if d.is_dir():
            names.update(p.stem for p in d.glob("*.yaml"))
    return sorted(names)


def find_scenario(name_or_path: str) -> Path:
    """The file of a scenario given by name or path; :class:`SettingsError` if none."""
    p = Path(name_or_path).expanduser()
    if p.suffix in (".yaml", ".yml") or os.sep in name_or_path:
        if not p.is_file():
            raise SettingsError(f"scenario file not found: {p}")
        return p.resolve()
    for d in scenario_dirs():
        cand = d / f"{name_or_path}.yaml"
        if cand.is_file():
            return cand
    raise SettingsError(
        f"no scenario named {name_or_path!r}; available: {', '.join(available_scenarios())}")


def find_base(base: str, child: Path) -> Path:
    """The file of ``base:`` written in the scenario ``child``: a shipped name, or a
    path, which is relative to ``child``'s directory (as ``profile_file`` is)."""
    p = Path(base).expanduser()
    if not p.is_absolute() and (p.suffix in (".yaml", ".yml") or os.sep in base):
        p = child.parent / p
        if not p.is_file():
            raise SettingsError(f"{child}: base scenario file not found: {p}")
        return p.resolve()
    return find_scenario(base)


def _read_chain(path: Path, seen: tuple = ()) -> dict:
    if path in seen:
        raise SettingsError(f"scenario base chain loops: {' -> '.join(map(str, seen + (path,)))}")
    try:
        doc = yaml.load(path.read_text(), Loader=ScenarioLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        what = " ".join(f"{getattr(exc, 'context', '') or ''} {getattr(exc, 'problem', '') or exc}".split())
        raise SettingsError(f"{path}: not valid YAML{where}: {what}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SettingsError(f"{path}: cannot be read: {exc}") from None
    if doc is None:
        raise SettingsError(f"{path}: the scenario file is empty (write `base: default` to "
                            f"start from the defaults)")
    if not isinstance(doc, dict):
        raise SettingsError(f"{path}: a scenario must be a mapping")
    base = doc.get("base")
    if base:
        if not isinstance(base, str):
            raise SettingsError(f"{path}: base: expected a scenario name or file, got {base!r}")
        parent = _read_chain(find_base(base, path), seen + (path,))
        doc = deep_merge(parent, doc)
    return doc


def load_scenario(name_or_path: str = "default", overrides: dict | None = None) -> Scenario:
    """Load, merge and validate a scenario.

    Parameters
    ----------
    name_or_path : str
        A shipped scenario's name (``default``, ``smoke``, ...) or a YAML file path.
    overrides : dict, optional
        Nested values applied last (e.g. ``{"model": "dumbbell"}``).

    Returns
    -------
    Scenario
    """
    path = find_scenario(name_or_path)
    doc = _read_chain(path)
    if overrides:
        doc = deep_merge(doc, overrides)
    doc["source"] = str(path)
    doc.setdefault("name", path.stem)
    return build(Scenario, doc)


def scenario_from_dict(doc: dict) -> Scenario:
    """Validate an in-memory scenario document (no ``base`` resolution unless given)."""
    doc = dict(doc)
    if doc.get("base"):
        doc = deep_merge(_read_chain(find_scenario(doc["base"])), doc)
    return build(Scenario, doc)
