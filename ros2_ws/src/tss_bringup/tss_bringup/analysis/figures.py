"""The figures of ``./tss report`` (in the manner of the paper's Figs. 3-25, Zhang et al.
2022), several bags overlaid with a legend from their labels, and the figure helpers the
other analysis modules and the sweep plots draw with (:func:`new_figure`,
:func:`line_style`, :func:`save_figure`, :data:`COLORS`).

Each ``fig_*`` takes loaded bags with their metrics (:class:`~tss_bringup.analysis.bagdata.BagData`)
and writes one PNG into the output directory; :func:`make_figures` writes them all.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tss_bringup.analysis.bagdata import BagData

_STYLES = ("-", "--", ":", "-.")
COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink",
          "tab:gray", "tab:olive", "tab:cyan")
"""Line colours of the report's figures, one per bag (also the sweep plots')."""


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
