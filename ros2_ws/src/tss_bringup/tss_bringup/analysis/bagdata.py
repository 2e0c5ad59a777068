"""One bag read for analysis: the tether state, both satellites and the plan, and the
metrics of :mod:`tss_bringup.analysis.metrics` computed from them.

:func:`load_bag` reads ``/tss/tether/state``, ``/tss/master/state``,
``/tss/subsatellite/state`` and (when present) ``/tss/plan`` into a :class:`BagData`
(times are the messages' header stamps, simulation time); :func:`bag_metrics` is
:func:`~tss_bringup.analysis.metrics.compute_metrics` of it, the numbers ``./tss report``
prints.  Used by the report, the experiments, the sweeps and the tests.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from tss_bringup.analysis import metrics
from tss_bringup.bagio import BagError, read_messages
from tss_bringup.planning import flown_plan
from tss_common import topics

TETHER, MASTER, SUB, PLAN = topics.TETHER_STATE, topics.MASTER_STATE, topics.SUBSATELLITE_STATE, topics.PLAN


@dataclass
class Body:
    """Time series of one satellite (SatelliteState), orbital frame.

    Attributes
    ----------
    ns : ndarray of int, shape (n,)
        Header stamps [ns].
    position : ndarray, shape (n, 3)
        Centre of mass [m].
    quaternion : ndarray, shape (n, 4)
        Attitude relative to the orbital frame, ``[x, y, z, w]``.
    angular_velocity : ndarray, shape (n, 3)
        Relative to the orbital frame, orbital axes [rad/s].
    """

    ns: np.ndarray
    position: np.ndarray
    quaternion: np.ndarray
    angular_velocity: np.ndarray

    @property
    def t(self) -> np.ndarray:
        return self.ns / 1e9

    def trivial(self) -> bool:
        """Identity attitude and zero angular velocity throughout (point mass)."""
        if self.ns.size == 0:
            return True
        return bool(np.all(np.abs(np.abs(self.quaternion[:, 3]) - 1.0) < 1e-12)
                    and np.all(np.abs(self.angular_velocity) < 1e-12))


@dataclass
class BagData:
    """What the report needs from one bag.

    Attributes
    ----------
    path : Path
        Bag directory.
    model, scenario : str
        From the bag's ``custom_data`` (else TetherState.model; scenario may be '').
    ns : ndarray of int, shape (n,)
        TetherState header stamps [ns], strictly increasing.
    series : dict of ndarray, shape (n,)
        TetherState fields ``deployed_length`` [m], ``deployment_velocity`` [m/s],
        ``distance`` [m], ``in_plane_angle``, ``out_of_plane_angle`` [rad],
        ``tension_master``, ``tension_subsatellite`` [N], ``slack_elements`` [-], and
        ``least_axial_force``, the smallest element force of each sample [N].
    nodes : list
        TetherState.node_positions per sample (decoded Points, orbital frame [m]).
    master, subsatellite : Body
        Satellite states.
    plan : dict or None
        The plan flown (:func:`tss_bringup.planning.flown_plan` of ``/tss/plan``: a
        feedback re-plan replaces the plan from its start): ``stamp_s`` [s],
        ``objective``, ``time`` [s], ``length`` [m], ``velocity`` [m/s], ...
    label : str
        Legend label (:func:`assign_labels`).
    metrics : dict
        :func:`bag_metrics`.
    """

    path: Path
    model: str
    scenario: str
    ns: np.ndarray
    series: dict
    nodes: list
    master: Body
    subsatellite: Body
    plan: dict | None = None
    label: str = ""
    metrics: dict = field(default_factory=dict)

    @property
    def t(self) -> np.ndarray:
        return self.ns / 1e9


_FIELDS = ("deployed_length", "deployment_velocity", "distance", "in_plane_angle", "out_of_plane_angle",
           "tension_master", "tension_subsatellite", "slack_elements")


def _stamp_ns(msg) -> int:
    return int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)


def _unique_sorted(rows: list) -> list:
    """Rows ``(ns, ...)`` sorted by stamp, keeping the last of equal stamps."""
    rows.sort(key=lambda r: r[0])
    out = []
    for r in rows:
        if out and out[-1][0] == r[0]:
            out[-1] = r
        else:
            out.append(r)
    return out


def _body(rows: list) -> Body:
    rows = _unique_sorted(rows)
    if not rows:
        z = np.zeros((0, 3))
        return Body(np.zeros(0, dtype=np.int64), z, np.zeros((0, 4)), z)
    ns = np.array([r[0] for r in rows], dtype=np.int64)
    pos, quat, ang = (np.array([r[k] for r in rows], dtype=float) for k in (1, 2, 3))
    return Body(ns, pos, quat, ang)


def bag_custom_data(path: Path) -> dict:
    """A bag's ``custom_data`` (``metadata.yaml``), or ``{}`` when it has none or none can be read."""
    try:
        info = yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
        return dict(info.get("custom_data") or {})
    except Exception:  # read_messages reports an unreadable metadata.yaml itself
        return {}


def load_bag(path) -> BagData:
    """Read the tether state, both satellites and the plan of one bag.

    Parameters
    ----------
    path : str or Path
        Bag directory.

    Returns
    -------
    BagData

    Raises
    ------
    BagError
        The bag is missing, damaged, or holds no ``/tss/tether/state`` message.
    """
    path = Path(path)
    if not path.exists():
        raise BagError(f"no bag at {path}")
    tether, bodies, plans = [], {MASTER: [], SUB: []}, []
    model_seen = ""
    for m in read_messages(path, (TETHER, MASTER, SUB, PLAN)):
        msg = m.msg
        if m.topic == TETHER:
            tether.append((_stamp_ns(msg),) + tuple(float(getattr(msg, f)) for f in _FIELDS)
                          + (min(msg.axial_force, default=math.nan), msg.node_positions))
            model_seen = model_seen or str(msg.model)
        elif m.topic in bodies:
            p, q, w = msg.pose.position, msg.pose.orientation, msg.twist.angular
            bodies[m.topic].append((_stamp_ns(msg), (p.x, p.y, p.z), (q.x, q.y, q.z, q.w), (w.x, w.y, w.z)))
        elif m.topic == PLAN:
            plans.append(msg)
    if not tether:
        raise BagError(f"bag {path} holds no {TETHER} messages: it is not a recording of a TSS run")
    tether = _unique_sorted(tether)
    ns = np.array([r[0] for r in tether], dtype=np.int64)
    series = {f: np.array([r[1 + k] for r in tether], dtype=float) for k, f in enumerate(_FIELDS)}
    series["least_axial_force"] = np.array([r[-2] for r in tether], dtype=float)
    meta = bag_custom_data(path)
    return BagData(path=path, model=str(meta.get("model") or model_seen or "unknown"),
                   scenario=str(meta.get("scenario") or ""), ns=ns, series=series,
                   nodes=[r[-1] for r in tether], master=_body(bodies[MASTER]),
                   subsatellite=_body(bodies[SUB]), plan=flown_plan(plans))


def bag_metrics(bag: BagData, deployment_end: float | None = None,
                window_s: float = metrics.DEFAULT_WINDOW_S) -> dict:
    """:func:`tss_bringup.analysis.metrics.compute_metrics` of a loaded bag.

    Parameters
    ----------
    bag : BagData
        A loaded bag; its plan (if any) gives the deployment end unless
        ``deployment_end`` is given.
    deployment_end : float, optional
        Deployment end [s].
    window_s : float
        Rebound window [s].

    Returns
    -------
    dict
        ``bag``, ``model``, ``scenario``, ``label`` and every metric.
    """
    s = bag.series
    planned = metrics.plan_end(bag.plan["stamp_s"], bag.plan["time"]) if bag.plan else None
    out = metrics.compute_metrics(bag.t, s["deployed_length"], s["deployment_velocity"], s["distance"],
                                  s["in_plane_angle"], s["tension_master"], s["tension_subsatellite"],
                                  s["slack_elements"], deployment_end=deployment_end,
                                  planned_end=planned, window_s=window_s)
    return {"bag": str(bag.path), "model": bag.model, "scenario": bag.scenario, "label": bag.label, **out}


def assign_labels(bags: list[BagData]) -> None:
    """Set legend labels: the model name; where models repeat, the scenario name is added
    if that tells the bags apart, else the bag's directory name.

    Parameters
    ----------
    bags : list of BagData
        Changed in place (``label``).
    """
    models = [b.model for b in bags]
    pairs = [(b.model, b.scenario) for b in bags]
    for b in bags:
        if models.count(b.model) == 1:
            b.label = b.model
        elif b.scenario and pairs.count((b.model, b.scenario)) == 1:
            b.label = f"{b.model} ({b.scenario})"
        else:
            b.label = f"{b.model} ({b.path.name})"
    labels = [b.label for b in bags]
    for i, b in enumerate(bags):
        if labels.count(b.label) > 1:
            b.label = f"{b.label} #{i + 1}"
