"""``./tss report BAG [BAG ...] --out DIR``: figures and rebound metrics from bags alone.

Reads ``/tss/tether/state``, ``/tss/master/state``, ``/tss/subsatellite/state`` and
(when present) ``/tss/plan`` of each bag, computes the metrics of
:mod:`tss_bringup.metrics` and writes into ``DIR``:

- PNG figures in the manner of the paper's Figs. 3-25 (Zhang et al. 2022), several
  bags overlaid with a legend from their model names: ``distance.png`` (relative
  distance), ``in_plane_angle.png``, ``tension.png`` (master end, subsatellite end,
  slack elements), ``path_xz.png`` (subsatellite relative to the master, x flight
  direction, z nadir drawn downward), ``configuration.png`` (tether node positions at
  several times, XZ), ``deployment.png`` (deployed length and pay-out velocity, with
  the plan) and ``attitude.png`` (quaternions and angular velocities of both
  satellites; written only when some bag has an attitude other than the identity or
  a non-zero angular velocity: point-mass runs would give flat lines);
- ``report.md`` with the figures embedded, a metrics table per bag and the slack
  intervals.

``--json`` prints the metrics as one JSON object on stdout, keyed by bag path (one
entry per bag).  Times are the messages' header stamps (simulation time).  A missing
or damaged bag is reported in one sentence with exit code 1.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from tss_bringup import metrics
from tss_bringup.bagio import BagError, read_messages
from tss_bringup.planning import flown_plan

TETHER, MASTER, SUB, PLAN = "/tss/tether/state", "/tss/master/state", "/tss/subsatellite/state", "/tss/plan"
_STYLES = ("-", "--", ":", "-.")
COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink",
          "tab:gray", "tab:olive", "tab:cyan")
"""Line colours of the report's figures, one per bag (also the sweep plots')."""


# ----------------------------------------------------------------------------- reading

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
    """:func:`tss_bringup.metrics.compute_metrics` of a loaded bag.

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


# ----------------------------------------------------------------------------- figures

def new_figure(rows: int = 1, cols: int = 1, size=(9.0, 4.5), **kw):
    """A matplotlib Figure (no pyplot state) with a ``rows`` x ``cols`` array of axes;
    ``size`` in inches, ``kw`` for ``Figure.subplots``."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False, **kw)
    return fig, axes


def line_style(i: int) -> dict:
    """Colour, dash pattern and width of the ``i``-th bag's lines in the report's figures."""
    return {"color": COLORS[i % len(COLORS)], "linestyle": _STYLES[i % len(_STYLES)], "linewidth": 1.3}


def _mark_deployment_end(ax, bags) -> None:
    for i, b in enumerate(bags):
        ax.axvline(b.metrics["deployment_end_s"], color=COLORS[i % len(COLORS)], linestyle=":",
                   linewidth=0.8, alpha=0.7)


def save_figure(fig, out: Path, name: str) -> str:
    """Write ``fig`` as ``out / name`` (110 dpi, the report's resolution); returns ``name``."""
    fig.savefig(out / name, dpi=110)
    return name


def fig_distance(bags, out: Path) -> str:
    """Relative distance vs time (paper Figs. 3, 5, 10, 16).

    Parameters
    ----------
    bags : list of BagData
        Loaded bags with their metrics (overlaid in this order).
    out : Path
        Output directory.

    Returns
    -------
    str
        File name of the PNG written into ``out``.
    """
    fig, ax = new_figure()
    ax = ax[0, 0]
    for i, b in enumerate(bags):
        ax.plot(b.t, b.series["distance"], label=b.label, **line_style(i))
    b0 = bags[0]
    ax.plot(b0.t, b0.series["deployed_length"], color="0.4", linewidth=0.8, linestyle=(0, (1, 2)),
            label=f"deployed length ({b0.label})")
    _mark_deployment_end(ax, bags)
    ax.set(xlabel="time t [s]", ylabel="distance between the satellites [m]",
           title="Relative distance (dotted vertical: deployment end)")
    ax.grid(alpha=0.3)
    ax.legend()
    return save_figure(fig, out, "distance.png")


def fig_angles(bags, out: Path) -> str:
    """In-plane (and, when non-zero, out-of-plane) angle vs time (paper Figs. 4, 6, 7, 13, 19).

    Parameters
    ----------
    bags : list of BagData
        Loaded bags with their metrics (overlaid in this order).
    out : Path
        Output directory.

    Returns
    -------
    str
        File name of the PNG written into ``out``.
    """
    oop = any(np.any(np.abs(b.series["out_of_plane_angle"]) > 1e-9) for b in bags)
    fig, axes = new_figure(2 if oop else 1, 1, size=(9.0, 6.5 if oop else 4.5), sharex=True)
    for i, b in enumerate(bags):
        axes[0, 0].plot(b.t, np.degrees(b.series["in_plane_angle"]), label=b.label, **line_style(i))
        if oop:
            axes[1, 0].plot(b.t, np.degrees(b.series["out_of_plane_angle"]), label=b.label, **line_style(i))
    axes[0, 0].set(ylabel="in-plane angle θ [deg]",
                   title="In-plane angle from the local vertical (positive ahead; dotted: deployment end)")
    if oop:
        axes[1, 0].set(ylabel="out-of-plane angle φ [deg]")
    for ax in axes[:, 0]:
        _mark_deployment_end(ax, bags)
        ax.grid(alpha=0.3)
        ax.legend()
    axes[-1, 0].set(xlabel="time t [s]")
    return save_figure(fig, out, "in_plane_angle.png")


def fig_tension(bags, out: Path) -> str:
    """Tension at both ends, slack elements and slack intervals vs time (paper Figs. 8, 14, 20).

    Parameters
    ----------
    bags : list of BagData
        Loaded bags with their metrics (overlaid in this order).
    out : Path
        Output directory.

    Returns
    -------
    str
        File name of the PNG written into ``out``.
    """
    fig, axes = new_figure(4, 1, size=(9.0, 9.0), sharex=True, height_ratios=(3, 3, 1.3, 0.25 + 0.35 * len(bags)))
    for i, b in enumerate(bags):
        axes[0, 0].plot(b.t, b.series["tension_master"], label=b.label, **line_style(i))
        axes[1, 0].plot(b.t, b.series["tension_subsatellite"], label=b.label, **line_style(i))
        axes[2, 0].step(b.t, b.series["slack_elements"], where="post", label=b.label,
                        color=COLORS[i % len(COLORS)], linewidth=1.0)
        spans = [(a, max(c - a, 1e-9)) for a, c in b.metrics["slack"]["intervals"]]
        axes[3, 0].broken_barh(spans, (i - 0.35, 0.7), color=COLORS[i % len(COLORS)])
    axes[0, 0].set(ylabel="tension, master end [N]", title="Tether tension (dotted: deployment end)")
    axes[1, 0].set(ylabel="tension, subsat. end [N]")
    axes[2, 0].set(ylabel="slack elements [-]")
    axes[3, 0].set(xlabel="time t [s]", ylim=(-0.6, len(bags) - 0.4), yticks=range(len(bags)),
                   yticklabels=[b.label for b in bags])
    axes[3, 0].set_title("slack intervals", fontsize=9, loc="left")
    axes[3, 0].invert_yaxis()
    for ax in axes[:, 0]:
        _mark_deployment_end(ax, bags)
        ax.grid(alpha=0.3)
    axes[0, 0].legend()
    return save_figure(fig, out, "tension.png")


def _relative(bag: BagData) -> tuple[np.ndarray, np.ndarray]:
    """Stamps and subsatellite - master positions at the stamps both bodies share."""
    m, s = bag.master, bag.subsatellite
    common, im, isub = np.intersect1d(m.ns, s.ns, return_indices=True)
    return common, s.position[isub] - m.position[im]


def fig_path(bags, out: Path) -> str:
    """XZ motion of the subsatellite relative to the master (paper Figs. 11, 17, 25).

    Parameters
    ----------
    bags : list of BagData
        Loaded bags with their metrics (overlaid in this order).
    out : Path
        Output directory.

    Returns
    -------
    str
        File name of the PNG written into ``out``.
    """
    fig, ax = new_figure(size=(7.5, 7.5))
    ax = ax[0, 0]
    for i, b in enumerate(bags):
        ns, rel = _relative(b)
        if ns.size == 0:
            continue
        st = line_style(i)
        ax.plot(rel[:, 0], rel[:, 2], label=b.label, **st)
        k = int(np.argmin(np.abs(ns / 1e9 - b.metrics["deployment_end_s"])))
        ax.plot(rel[0, 0], rel[0, 2], "o", color=st["color"], markersize=5)
        ax.plot(rel[k, 0], rel[k, 2], "s", color=st["color"], markersize=6, markerfacecolor="none")
    ax.plot([], [], "ko", markersize=5, label="start")
    ax.plot([], [], "ks", markersize=6, markerfacecolor="none", label="deployment end")
    ax.set(xlabel="x (flight direction) [m]", ylabel="z (nadir, downward) [m]",
           title="Subsatellite relative to the master satellite")
    ax.set_aspect("equal", adjustable="datalim")
    ax.invert_yaxis()
    ax.grid(alpha=0.3)
    ax.legend()
    return save_figure(fig, out, "path_xz.png")


def snapshot_indices(t: np.ndarray, t_deploy_end: float, n: int) -> list[int]:
    """Sample indices of ``n`` evenly spaced times over the record plus the deployment end.

    Parameters
    ----------
    t : ndarray, shape (m,)
        Sample times [s].
    t_deploy_end : float
        Deployment end [s] (added when inside the record).
    n : int
        Evenly spaced times, at least 2.

    Returns
    -------
    list of int
        Sorted, unique sample indices nearest to those times.
    """
    wanted = list(np.linspace(t[0], t[-1], max(2, n)))
    if t[0] < t_deploy_end < t[-1]:
        wanted.append(t_deploy_end)
    return sorted({int(np.argmin(np.abs(t - w))) for w in wanted})


def fig_configuration(bags, out: Path, n: int = 8) -> str:
    """Tether node positions at several times, XZ, relative to the master (paper Figs. 12, 18).

    Parameters
    ----------
    bags : list of BagData
        Loaded bags with their metrics (one panel each).
    out : Path
        Output directory.
    n : int
        Evenly spaced snapshot times per bag (the deployment end is added).

    Returns
    -------
    str
        File name of the PNG written into ``out``.
    """
    from matplotlib import colormaps

    cols = len(bags)
    fig, axes = new_figure(1, cols, size=(max(6.5, 5.0 * cols), 6.5))
    cmap = colormaps["viridis"]
    for c, b in enumerate(bags):
        ax = axes[0, c]
        idx = snapshot_indices(b.t, b.metrics["deployment_end_s"], n)
        lookup = {int(k): j for j, k in enumerate(b.master.ns)}
        for r, i in enumerate(idx):
            p = np.array([(q.x, q.y, q.z) for q in b.nodes[i]], dtype=float).reshape(-1, 3)
            if p.size == 0:
                continue
            j = lookup.get(int(b.ns[i]))
            origin = b.master.position[j] if j is not None else p[0]
            p = p - origin
            ax.plot(p[:, 0], p[:, 2], ".-", color=cmap(r / max(1, len(idx) - 1)), markersize=3,
                    linewidth=1.0, label=f"t = {b.t[i]:.0f} s")
        ax.plot(0.0, 0.0, "k^", markersize=7, label="master")
        ax.set(xlabel="x (flight direction) [m]", ylabel="z (nadir, downward) [m]",
               title=f"Tether configuration: {b.label}")
        ax.set_aspect("equal", adjustable="datalim")
        ax.invert_yaxis()
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    return save_figure(fig, out, "configuration.png")


def fig_deployment(bags, out: Path) -> str:
    """Deployed length and pay-out velocity vs time, with the plan (paper Figs. 9, 15).

    Parameters
    ----------
    bags : list of BagData
        Loaded bags with their metrics (overlaid in this order).
    out : Path
        Output directory.

    Returns
    -------
    str
        File name of the PNG written into ``out``.
    """
    fig, axes = new_figure(2, 1, size=(9.0, 6.5), sharex=True)
    plans = {}
    for i, b in enumerate(bags):
        axes[0, 0].plot(b.t, b.series["deployed_length"], label=b.label, **line_style(i))
        axes[1, 0].plot(b.t, b.series["deployment_velocity"], label=b.label, **line_style(i))
        if b.plan is not None:
            plans.setdefault((b.plan["objective"], b.plan["time"].size, float(b.plan["length"][-1])), b.plan)
    for k, p in enumerate(plans.values()):
        t = p["stamp_s"] + p["time"]
        name = f"plan ({p['objective']})" if p["objective"] else "plan"
        axes[0, 0].plot(t, p["length"], color="k", linewidth=0.8, linestyle=(0, (4, 3)), alpha=0.7, label=name)
        axes[1, 0].plot(t, p["velocity"], color="k", linewidth=0.8, linestyle=(0, (4, 3)), alpha=0.7, label=name)
    axes[0, 0].set(ylabel="deployed length L [m]", title="Deployment (dotted: deployment end)")
    axes[1, 0].set(ylabel="deployment velocity L' [m/s]", xlabel="time t [s]")
    for ax in axes[:, 0]:
        _mark_deployment_end(ax, bags)
        ax.grid(alpha=0.3)
        ax.legend()
    return save_figure(fig, out, "deployment.png")


def fig_attitude(bags, out: Path) -> str:
    """Quaternions and angular velocities of both satellites (paper Figs. 21-24).

    Parameters
    ----------
    bags : list of BagData
        Loaded bags with their metrics (overlaid in this order).
    out : Path
        Output directory.

    Returns
    -------
    str
        File name of the PNG written into ``out``.
    """
    fig, axes = new_figure(2, 2, size=(12.0, 7.5), sharex=True)
    qc = ("tab:blue", "tab:orange", "tab:green", "tab:red")
    for i, b in enumerate(bags):
        ls = _STYLES[i % len(_STYLES)]
        for c, body in enumerate((b.master, b.subsatellite)):
            for k, name in enumerate("xyzw"):
                axes[0, c].plot(body.t, body.quaternion[:, k], color=qc[k], linestyle=ls, linewidth=1.0,
                                label=f"q{name} {b.label}")
            for k, name in enumerate("xyz"):
                axes[1, c].plot(body.t, body.angular_velocity[:, k], color=qc[k], linestyle=ls,
                                linewidth=1.0, label=f"ω{name} {b.label}")
    for c, who in enumerate(("master satellite", "subsatellite")):
        axes[0, c].set(title=f"Attitude quaternion of the {who} (rel. orbital frame)", ylabel="quaternion [-]")
        axes[1, c].set(title=f"Angular velocity of the {who} (orbital axes)", ylabel="ω [rad/s]",
                       xlabel="time t [s]")
    for ax in axes.ravel():
        _mark_deployment_end(ax, bags)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=2)
    return save_figure(fig, out, "attitude.png")


def make_figures(bags, out: Path, snapshots: int = 8) -> list[tuple[str, str]]:
    """Write every figure.

    Parameters
    ----------
    bags : list of BagData
        Loaded bags with their metrics.
    out : Path
        Output directory.
    snapshots : int
        Tether configuration snapshots per bag.

    Returns
    -------
    list of (str, str)
        ``(file name, caption)`` in report order.
    """
    figs = [(fig_distance(bags, out), "Relative distance between the satellites"),
            (fig_angles(bags, out), "In-plane angle"),
            (fig_tension(bags, out), "Tether tension at both ends and slack elements"),
            (fig_path(bags, out), "Motion path of the subsatellite relative to the master (XZ)"),
            (fig_configuration(bags, out, snapshots), "Tether configuration at several times (XZ)"),
            (fig_deployment(bags, out), "Deployed length and deployment velocity")]
    if not all(b.master.trivial() and b.subsatellite.trivial() for b in bags):
        figs.append((fig_attitude(bags, out), "Attitude quaternions and angular velocities"))
    return figs


# ----------------------------------------------------------------------------- markdown

def _fmt(x) -> str:
    """A number for the tables: 2 decimals from 1 up, 4 significant digits below."""
    if x is None:
        return "–"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int):
        return str(x)
    a = abs(x)
    if a == 0:
        return "0"
    if 1.0 <= a < 1e6:
        return f"{x:.2f}"
    if 1e-3 <= a < 1.0:
        return f"{x:.4g}"
    return f"{x:.3e}"


def _cell(text: str) -> str:
    """Escape the pipes of a markdown table cell."""
    return str(text).replace("|", "\\|")


def _metric_rows(m: dict) -> list[tuple[str, object]]:
    tn, rb, sw, sl = m["tension_n"], m["rebound"], m["swing"], m["slack"]
    rows = [("samples", m["samples"]), ("time span [s]", f"{_fmt(m['t_start_s'])} – {_fmt(m['t_end_s'])}"),
            ("deployment end [s]", f"{_fmt(m['deployment_end_s'])} ({m['deployment_end_source']})"),
            ("final deployed length [m]", m["final_length_m"]), ("final distance [m]", m["final_distance_m"]),
            ("slack intervals", sl["count"]), ("slack duration [s]", sl["total_duration_s"]),
            ("slack → taut transitions", sl["slack_to_taut"]),
            ("slack → taut transitions in station keeping", sl["station_keeping_slack_to_taut"]),
            ("rebound in station keeping", rb["detected"]),
            ("rebound amplitude, first window [m]", rb["amplitude_first_m"]),
            ("rebound amplitude, last window [m]", rb["amplitude_last_m"]),
            ("rebound amplitude, largest window [m]", rb["amplitude_max_m"]),
            ("rebound windows", f"{len(rb['windows'])} × {_fmt(rb['windows'][0][1] - rb['windows'][0][0])} s"
             if rb["windows"] else "none"),
            ("rebound decay last/first [-]", rb["decay_ratio"]),
            ("rebound decay rate [1/s]", rb["decay_rate_per_s"]),
            ("largest distance shortfall L − d in station keeping [m]", rb["max_shortfall_m"])]
    for end in ("master", "subsatellite"):
        for ph, name in (("overall", "overall"), ("deployment", "deployment"), ("station_keeping", "station keeping")):
            e = tn[end][ph]
            rows.append((f"tension {end} end, {name}: min / max [N]", f"{_fmt(e['min'])} / {_fmt(e['max'])}"))
    rows += [("max in-plane swing in deployment, max |d sin θ| [m]", sw["deployment_max_m"]),
             ("time of the max swing [s]", sw["deployment_max_time_s"]),
             ("in-plane amplitude in station keeping (½ peak-to-peak) [deg]",
              sw["station_keeping_in_plane_amplitude_deg"]),
             ("max |θ| in station keeping [deg]", sw["station_keeping_in_plane_max_abs_deg"])]
    return rows


def write_markdown(bags, figures, out: Path, max_intervals: int = 30) -> Path:
    """Write ``report.md``: bags, metrics table (one column per bag), slack intervals, figures.

    Parameters
    ----------
    bags : list of BagData
        Loaded bags with their metrics.
    figures : list of (str, str)
        ``(file name, caption)`` from :func:`make_figures`.
    out : Path
        Output directory.
    max_intervals : int
        Slack intervals listed per bag before "... and N more".

    Returns
    -------
    Path
        The markdown file.
    """
    lines = ["# TSS report", "",
             f"Generated by `tss report` from {len(bags)} bag(s). Times are simulation times (message "
             "stamps); phases: deployment t ≤ t_d, station keeping t ≥ t_d.", "",
             "| label | bag | model | scenario |", "|---|---|---|---|"]
    lines += [f"| {b.label} | `{b.path}` | {b.model} | {b.scenario or '–'} |" for b in bags]
    lines += ["", "## Metrics", "", "| metric | " + " | ".join(b.label for b in bags) + " |",
              "|---|" + "---|" * len(bags)]
    table = [_metric_rows(b.metrics) for b in bags]
    for r, (name, _) in enumerate(table[0]):
        cells = [v if isinstance(v, str) else _fmt(v) for v in (tab[r][1] for tab in table)]
        lines.append(f"| {_cell(name)} | " + " | ".join(_cell(c) for c in cells) + " |")
    lines += ["", "## Slack intervals", ""]
    for b in bags:
        iv = b.metrics["slack"]["intervals"]
        shown = ", ".join(f"[{_fmt(a)}, {_fmt(c)}]" for a, c in iv[:max_intervals])
        more = f", … and {len(iv) - max_intervals} more" if len(iv) > max_intervals else ""
        lines.append(f"- **{b.label}**: " + (f"{len(iv)} interval(s) [s]: {shown}{more}" if iv else "none"))
    lines += ["", "## Figures", ""]
    for name, caption in figures:
        lines += [f"### {caption}", "", f"![{caption}]({name})", ""]
    if not any(name == "attitude.png" for name, _ in figures):
        lines += ["No attitude figure: every satellite keeps the identity attitude and zero angular "
                  "velocity throughout (point-mass satellites).", ""]
    lines += ["## Definitions", "",
              "- **slack**: a sample with `slack_elements > 0`, i.e. an element with zero axial force "
              "(the message's definition); an interval "
              "runs from the first slack sample to the first taut sample after it.",
              "- **rebound**: at least one slack → taut transition in station keeping (the tether "
              "alternating between slack and taut, paper Sec. 5.2.1) with a rebound amplitude above "
              f"{metrics.DEFAULT_AMPLITUDE_FLOOR_M * 100:g} cm.",
              "- **rebound amplitude**: half peak-to-peak of `distance − deployed_length` over equal "
              "windows (≥ the window length) from the deployment end; decay rate: least-squares fit of "
              "`ln a = c − λ t` over the windows with a > "
              f"{metrics.DEFAULT_AMPLITUDE_FLOOR_M * 100:g} cm.",
              "- **in-plane swing**: max `|distance · sin θ|` during the deployment; station-keeping "
              "amplitude: half peak-to-peak of θ after the deployment end.",
              "- **deployment end**: `--deployment-end`, else the plan's last sample, else the first "
              f"sample after the last one with |L'| > {metrics.DEFAULT_VELOCITY_THRESHOLD_M_S} m/s.", ""]
    path = out / "report.md"
    path.write_text("\n".join(lines))
    return path


# ----------------------------------------------------------------------------- CLI

def report(bag_paths, out, deployment_end: float | None = None, window_s: float = metrics.DEFAULT_WINDOW_S,
           snapshots: int = 8) -> dict:
    """Load the bags, compute their metrics, write the figures and ``report.md``.

    Parameters
    ----------
    bag_paths : list of str or Path
        Bag directories.
    out : str or Path
        Output directory (created).
    deployment_end : float, optional
        Deployment end for every bag [s].
    window_s : float
        Rebound window [s].
    snapshots : int
        Configuration snapshots per bag.

    Returns
    -------
    dict
        Metrics per bag, keyed by the bag path as given.
    """
    if not bag_paths:
        raise ValueError("give at least one bag")
    keys = [str(p) for p in bag_paths]
    if len(set(keys)) != len(keys):
        raise ValueError("the same bag is given twice")
    if deployment_end is not None and not math.isfinite(deployment_end):
        raise ValueError(f"--deployment-end must be a finite time in seconds, got {deployment_end}")
    if not window_s > 0:
        raise ValueError(f"--window must be positive, got {window_s} s")
    bags = [load_bag(p) for p in bag_paths]
    assign_labels(bags)
    for b in bags:
        b.metrics = bag_metrics(b, deployment_end, window_s)
    out = Path(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ValueError(f"cannot create the output directory {out}: {exc.strerror}") from None
    figures = make_figures(bags, out, snapshots)
    write_markdown(bags, figures, out)
    return {k: b.metrics for k, b in zip(keys, bags)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="tss report", description=__doc__.split("\n")[0])
    ap.add_argument("bags", nargs="+", metavar="BAG", help="bag directories (several are overlaid)")
    ap.add_argument("--out", required=True, type=Path, help="directory for the figures and report.md")
    ap.add_argument("--json", action="store_true", help="print the metrics as one JSON object (keyed by bag)")
    ap.add_argument("--deployment-end", type=float, metavar="S",
                    help="deployment end [s] (default: the plan's end, else detected from the velocity)")
    ap.add_argument("--window", type=float, default=metrics.DEFAULT_WINDOW_S, metavar="S",
                    help=f"rebound amplitude window [s] (default {metrics.DEFAULT_WINDOW_S:g})")
    ap.add_argument("--snapshots", type=int, default=8, help="tether configuration snapshots (default 8)")
    args = ap.parse_args(argv)
    try:
        result = report(args.bags, args.out, args.deployment_end, args.window, args.snapshots)
    except (BagError, ValueError) as exc:
        print(f"tss report: {exc}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(result))
    else:
        for key, m in result.items():
            sl, rb, sw = m["slack"], m["rebound"], m["swing"]
            print(f"{m['label']}: {key}")
            print(f"  deployment end {m['deployment_end_s']:.1f} s ({m['deployment_end_source']}), "
                  f"final length {m['final_length_m']:.2f} m")
            print(f"  slack intervals {sl['count']} ({sl['total_duration_s']:.1f} s), "
                  f"slack->taut {sl['slack_to_taut']}, rebound {'yes' if rb['detected'] else 'no'}, "
                  f"amplitude first/last {_fmt(rb['amplitude_first_m'])} / {_fmt(rb['amplitude_last_m'])} m")
            print(f"  swing in deployment {_fmt(sw['deployment_max_m'])} m, in-plane amplitude in station "
                  f"keeping {_fmt(sw['station_keeping_in_plane_amplitude_deg'])} deg")
        print(f"report: {Path(args.out) / 'report.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
