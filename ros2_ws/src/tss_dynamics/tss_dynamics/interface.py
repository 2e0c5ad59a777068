"""What every tether model offers the runners: the common state snapshot and stepping API.

The ANCF-ALE model, the dumbbell and the analytic CW solution all implement
:class:`TetherModel`, so the offline simulator, the dynamics node and the benchmarks
drive them the same way: the winch command holds over one control period and the
model is advanced to the period's end with :meth:`TetherModel.advance`.

All quantities are SI and expressed in the orbital frame ``Oxyz`` (x flight
direction, z nadir, y = z × x) unless a field says otherwise.
"""

from __future__ import annotations

import abc
import math
from dataclasses import dataclass, field

import numpy as np


class SolverFailure(RuntimeError):
    """The integrator could not advance (Newton failed down to the minimum step)."""


@dataclass
class BodyState:
    """State of an end body.

    Attributes
    ----------
    name : str
        ``master`` or ``subsatellite``.
    position : ndarray, shape (3,)
        Centre of mass in the orbital frame [m].
    velocity : ndarray, shape (3,)
        Velocity relative to the orbital frame [m/s].
    orientation_xyzw : ndarray, shape (4,)
        Attitude of the body axes relative to the orbital frame, ``[x, y, z, w]``.
    angular_velocity : ndarray, shape (3,)
        Angular velocity of the body relative to the orbital frame, in orbital axes [rad/s].
    """

    name: str
    position: np.ndarray
    velocity: np.ndarray
    orientation_xyzw: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 0.0, 1.0]))
    angular_velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))


@dataclass
class Snapshot:
    """State of the whole system at one instant, as published on the ROS graph.

    Attributes
    ----------
    t : float
        Simulation time since the start of the scenario [s].
    model : str
        ``ancf``, ``dumbbell``, ``analytic`` or ``lumped``.
    deployed_length : float
        Unstretched tether length paid out [m].
    deployment_velocity : float
        Winch pay-out velocity, positive deploys [m/s].
    distance : float
        Distance between the satellites' centres of mass [m].
    in_plane_angle, out_of_plane_angle : float
        Angles of the master→subsatellite vector, see :func:`relative_angles` [rad].
    node_positions, node_velocities : ndarray, shape (n, 3)
        Tether nodes from the winch exit (index 0) to the subsatellite [m], [m/s].
    node_arc_length : ndarray, shape (n,)
        Unstretched arc length of each node from the winch exit [m].
    axial_force : ndarray, shape (n - 1,)
        Axial force of each element (segment), for ANCF-ALE the mean over its Gauss
        points [N].
    tension_master, tension_subsatellite : float
        Axial force of the first element (at the winch exit) and of the last one (at
        the subsatellite), as in ``axial_force`` [N].
    slack_elements : int
        Elements whose ``axial_force`` is zero or negative (:func:`slack_count`): an
        element counted here carries no force, and one that carries force is not
        counted.
    master, subsatellite : BodyState
    newton_iterations : int
        Newton iterations since the start of the run (0 for explicit models).
    constraint_residual : float
        Largest absolute constraint violation at this instant [m] (0 if none).
    """

    t: float
    model: str
    deployed_length: float
    deployment_velocity: float
    distance: float
    in_plane_angle: float
    out_of_plane_angle: float
    node_positions: np.ndarray
    node_velocities: np.ndarray
    node_arc_length: np.ndarray
    axial_force: np.ndarray
    tension_master: float
    tension_subsatellite: float
    slack_elements: int
    master: BodyState
    subsatellite: BodyState
    newton_iterations: int = 0
    constraint_residual: float = 0.0


def _packed_array(a) -> tuple:
    a = np.ascontiguousarray(a, dtype=float)
    return a.shape, a.tobytes()


def _unpacked_array(packed: tuple) -> np.ndarray:
    shape, data = packed
    return np.frombuffer(data, dtype=float).reshape(shape).copy()


def _packed_body(b: BodyState) -> tuple:
    return (b.name, _packed_array(b.position), _packed_array(b.velocity),
            _packed_array(b.orientation_xyzw), _packed_array(b.angular_velocity))


def pack_snapshot(s: Snapshot) -> tuple:
    """A :class:`Snapshot` as a tuple of scalars, strings and bytes (its arrays as float64
    bytes and shapes), which pickles about ten times faster than the dataclass and its
    arrays do; :func:`unpack_snapshot` gives the snapshot back, equal bit for bit."""
    return (s.t, s.model, s.deployed_length, s.deployment_velocity, s.distance,
            s.in_plane_angle, s.out_of_plane_angle, _packed_array(s.node_positions),
            _packed_array(s.node_velocities), _packed_array(s.node_arc_length),
            _packed_array(s.axial_force), s.tension_master, s.tension_subsatellite,
            s.slack_elements, _packed_body(s.master), _packed_body(s.subsatellite),
            s.newton_iterations, s.constraint_residual)


def unpack_snapshot(p: tuple) -> Snapshot:
    """The :class:`Snapshot` of a :func:`pack_snapshot` tuple."""
    bodies = [BodyState(b[0], *(_unpacked_array(a) for a in b[1:])) for b in p[14:16]]
    return Snapshot(*p[:7], *(_unpacked_array(a) for a in p[7:11]), *p[11:14], *bodies, *p[16:])


@dataclass(frozen=True)
class Probe:
    """The few figures of a state the runner samples at every control period.

    Attributes
    ----------
    t : float
        Simulation time [s].
    deployed_length : float
        Unstretched length paid out [m].
    distance : float
        Distance between the satellites' centres of mass [m].
    tension : float
        Largest of the end tensions and the element axial forces [N] (``-inf`` with no
        elements).
    slack_elements : int
        As :attr:`Snapshot.slack_elements`.
    """

    t: float
    deployed_length: float
    distance: float
    tension: float
    slack_elements: int


def slack_clause(probe: Probe) -> str:
    """What an ANCF-ALE Newton failure adds about the state it failed from: ``''`` for a
    taut tether, else how slack it was and the model that flies such phases (issue 12:
    not every slack phase is resolved yet)."""
    if probe.slack_elements <= 0:
        return ""
    return (f"; the tether was slack ({probe.slack_elements} element(s) at zero force, the "
            f"satellites {probe.distance:.4g} m apart for {probe.deployed_length:.4g} m paid out), "
            f"a phase ANCF-ALE does not always resolve yet: the lumped model (--model lumped) "
            f"flies it")


def make_probe(t: float, deployed_length: float, distance: float, tension_master: float,
               tension_subsatellite: float, axial_force: np.ndarray) -> Probe:
    """A :class:`Probe` from a state's figures (the one definition of its ``tension`` and,
    through :func:`slack_count`, of its slack count).

    Parameters
    ----------
    t, deployed_length, distance : float
        As :class:`Probe` [s, m, m].
    tension_master, tension_subsatellite : float
        End tensions [N].
    axial_force : ndarray, shape (n,)
        Element axial forces [N].
    """
    tension = max(float(tension_master), float(tension_subsatellite),
                  float(axial_force.max()) if axial_force.size else -math.inf)
    return Probe(t, deployed_length, distance, tension, slack_count(axial_force))


def probe_of(s: Snapshot) -> Probe:
    """The :class:`Probe` of a snapshot (:func:`make_probe` of its fields)."""
    return make_probe(s.t, s.deployed_length, s.distance, s.tension_master,
                      s.tension_subsatellite, s.axial_force)


def check_advance(t_now: float, t_end: float, velocity: float, acceleration: float,
                  eps: float = 1e-12) -> None:
    """Refuse an :meth:`TetherModel.advance` call that cannot be integrated.

    Parameters
    ----------
    t_now, t_end : float
        Model time and requested end time [s].
    velocity, acceleration : float
        Pay-out velocity [m/s] and its rate [m/s^2].
    eps : float
        Times closer than this are the same instant [s].

    Raises
    ------
    ValueError
        A non-finite command or end time, or ``t_end`` before ``t_now``.
    """
    if not (math.isfinite(t_end) and math.isfinite(velocity) and math.isfinite(acceleration)):
        raise ValueError("advance() needs finite t_end, velocity and acceleration")
    if t_end < t_now - eps:
        raise ValueError(f"t_end = {t_end} s is before the model time {t_now} s")


def slack_count(axial_force) -> int:
    """Number of slack elements: those whose axial force is ``<= 0`` [-].

    This is the one definition of slack used by every model, the messages
    (``TetherState.slack_elements``) and the report's slack events.

    Parameters
    ----------
    axial_force : array_like, shape (n,)
        Axial force of each element [N].
    """
    return int(np.count_nonzero(np.asarray(axial_force, dtype=float) <= 0.0))


def relative_angles(rel: np.ndarray) -> tuple[float, float]:
    """In-plane and out-of-plane angle of a master→subsatellite vector.

    ``theta = atan2(x, z)`` from the local vertical (nadir), positive ahead in the
    flight direction; ``phi = asin(y / |r|)`` out of the orbital plane (physics.md §2).

    Parameters
    ----------
    rel : ndarray, shape (3,)
        Relative position in the orbital frame [m].

    Returns
    -------
    (theta, phi) : tuple of float
        [rad]; both 0 for a zero vector.
    """
    x, y, z = np.asarray(rel, dtype=float).tolist()
    d = math.sqrt(x * x + y * y + z * z)
    if d == 0.0:
        return 0.0, 0.0
    return math.atan2(x, z), math.asin(max(-1.0, min(1.0, y / d)))


def in_plane_angle_rate(snapshot: "Snapshot") -> float:
    """Rate of the in-plane angle ``theta = atan2(x, z)`` of the master→subsatellite
    vector, ``theta' = (z x' - x z') / (x^2 + z^2)`` [rad/s] (0 when x = z = 0).

    Parameters
    ----------
    snapshot : Snapshot
        Uses the two bodies' positions [m] and velocities [m/s] (orbital frame).
    """
    rel = snapshot.subsatellite.position - snapshot.master.position
    vel = snapshot.subsatellite.velocity - snapshot.master.velocity
    den = float(rel[0] ** 2 + rel[2] ** 2)
    if den == 0.0:
        return 0.0
    return float((rel[2] * vel[0] - rel[0] * vel[2]) / den)


class TetherModel(abc.ABC):
    """A model of the tethered system that can be advanced under a winch command."""

    name: str = "abstract"

    @property
    @abc.abstractmethod
    def t(self) -> float:
        """Current simulation time [s]."""

    @abc.abstractmethod
    def advance(self, t_end: float, velocity: float, acceleration: float = 0.0) -> None:
        """Integrate from :attr:`t` to ``t_end``.

        Over the interval the pay-out velocity is ``velocity + acceleration (t - t0)``
        with ``t0`` the time at the call [m/s, m/s^2].  Raises :class:`SolverFailure`
        when the integration cannot proceed.
        """

    @abc.abstractmethod
    def snapshot(self) -> Snapshot:
        """The current state."""

    def probe(self) -> Probe:
        """The current state's :class:`Probe`, equal to ``probe_of(self.snapshot())``;
        models override it with a cheaper evaluation of the same arithmetic."""
        return probe_of(self.snapshot())
