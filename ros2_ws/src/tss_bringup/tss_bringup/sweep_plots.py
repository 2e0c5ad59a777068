"""Figures of a sweep's table (``./tss sweep``), written under ``DIR/plots``.

- ``line``: a metric against one parameter (``x``), one line per value of ``by``; with
  several samples per point, the median with the 5-95 % range as a band;
- ``heatmap``: a metric (median over samples) against two parameters ``x`` and ``y``;
- ``probability``: the fraction of runs in which a yes/no metric holds, per grid
  point, with its 95 % Wilson interval;
- for Monte Carlo sweeps (drawn automatically): the distribution of each numeric
  metric kept (histogram per grid point) and the 5-95 %, 25-75 % and median bands of
  theta(t), L(t) with d(t), and T(t) across the samples of each grid point.

Without a ``plots`` list, a sweep with one grid axis gets a line of each metric, one
with two axes a heat map of each, and any Monte Carlo sweep the distributions and bands
(plus the probability of each yes/no metric).  Figures use the report's style
(:func:`tss_bringup.analysis.figures.new_figure`, :func:`~tss_bringup.analysis.figures.save_figure`).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from tss_bringup.analysis.figures import COLORS, new_figure, save_figure
from tss_bringup.sweep_results import metrics_to_keep, point_label, wilson
from tss_bringup.sweep_spec import BASE_AXIS

BAND_SERIES = (("in_plane_angle", "in-plane angle θ [deg]", np.degrees),
               ("deployed_length", "deployed length L, distance d [m]", None),
               ("tension_master", "tension at the master end T [N]", None))


def _done(rows: list) -> list:
    return [r for r in rows if r["status"] in ("ok", "failed")]


def _values(rows: list, name: str) -> list:
    return [r.get(name) for r in rows]


def _ordered(values) -> list:
    out = []
    for v in values:
        if v not in out:
            out.append(v)
    try:
        return sorted(out)
    except TypeError:
        return out


def _groups(rows: list, spec) -> dict:

    g: dict = {}
    for r in rows:
        g.setdefault(point_label(r, spec), []).append(r)
    return g


def _numeric(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def plot_line(rows: list, x: str, metric: str, out: Path, by: str | None = None,
              scatter: bool = False) -> str:
    """Metric against parameter ``x`` (median, 5-95 % band over samples), a line per ``by``;
    ``scatter``: one marker per run (``x`` drawn by the Monte Carlo, a value per run)."""
    fig, ax = new_figure()
    ax = ax[0, 0]
    rows = _done(rows)
    label = x
    if any(f"{x} (flown)" in r for r in rows):  # factors and offsets: plot the value flown
        x = label = f"{x} (flown)"
    lines = _ordered(_values(rows, by)) if by else [None]
    xs = _ordered(_values(rows, x))
    categorical = not all(_numeric(v) for v in xs)
    for i, b in enumerate(lines):
        sel = [r for r in rows if by is None or r.get(by) == b]
        px, med, lo, hi = [], [], [], []
        for j, xv in enumerate(xs):
            vals = [float(r[metric]) for r in sel if r.get(x) == xv and _numeric(r.get(metric))
                    or (r.get(x) == xv and isinstance(r.get(metric), bool))]
            if not vals:
                continue
            q = np.percentile(vals, [5, 50, 95])
            px.append(j if categorical else xv)
            lo.append(q[0]), med.append(q[1]), hi.append(q[2])
        color = COLORS[i % len(COLORS)]
        ax.plot(px, med, "o" if scatter else "o-", color=color, label=f"{by} = {b}" if by else None)
        if not scatter and any(h > lw for h, lw in zip(hi, lo)):
            ax.fill_between(px, lo, hi, color=color, alpha=0.2, linewidth=0)
    if categorical:
        ax.set_xticks(range(len(xs)), [str(v) for v in xs])
    ax.set_xlabel(label)
    ax.set_ylabel(metric)
    ax.grid(alpha=0.3)
    if by:
        ax.legend()
    return save_figure(fig, out, f"line-{metric}-vs-{x.split(' ')[0]}.png")


def plot_heatmap(rows: list, x: str, y: str, metric: str, out: Path) -> str:
    """Median of a metric over the samples of each (x, y) cell, as a heat map."""
    rows = _done(rows)
    xs, ys = _ordered(_values(rows, x)), _ordered(_values(rows, y))
    z = np.full((len(ys), len(xs)), np.nan)
    for i, yv in enumerate(ys):
        for j, xv in enumerate(xs):
            vals = [float(r[metric]) for r in rows if r.get(x) == xv and r.get(y) == yv
                    and (_numeric(r.get(metric)) or isinstance(r.get(metric), bool))]
            if vals:
                z[i, j] = np.median(vals)
    fig, ax = new_figure(size=(7.0, 5.0))
    ax = ax[0, 0]
    im = ax.imshow(z, origin="lower", aspect="auto", cmap="viridis")
    ax.set_xticks(range(len(xs)), [f"{v:g}" if _numeric(v) else str(v) for v in xs])
    ax.set_yticks(range(len(ys)), [f"{v:g}" if _numeric(v) else str(v) for v in ys])
    for i in range(len(ys)):
        for j in range(len(xs)):
            if np.isfinite(z[i, j]):
                ax.text(j, i, f"{z[i, j]:.3g}", ha="center", va="center", color="w", fontsize=8)
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    fig.colorbar(im, ax=ax, label=metric)
    return save_figure(fig, out, f"heatmap-{metric}-{x}-{y}.png")


def plot_probability(rows: list, metric: str, spec, out: Path) -> str:
    """Fraction of runs with ``metric`` true per grid point, 95 % Wilson interval."""

    groups = _groups(_done(rows), spec)
    fig, ax = new_figure(size=(max(5.0, 1.6 * len(groups) + 2), 4.0))
    ax = ax[0, 0]
    for i, (label, rs) in enumerate(groups.items()):
        vals = [r[metric] for r in rs if isinstance(r.get(metric), bool)]
        if not vals:
            continue
        k, n = sum(vals), len(vals)
        lo, hi = wilson(k, n)
        p = k / n
        ax.bar(i, p, color=COLORS[i % len(COLORS)], alpha=0.8)
        ax.errorbar(i, p, yerr=[[max(0.0, p - lo)], [max(0.0, hi - p)]], color="k", capsize=6)
        ax.text(i, min(hi + 0.03, 1.02), f"{k}/{n}", ha="center")
    ax.set_xticks(range(len(groups)), [lb.replace(", ", "\n") for lb in groups], fontsize=8)
    ax.set_ylim(0, 1.1)
    ax.set_ylabel(f"P({metric}) with 95 % CI")
    ax.grid(alpha=0.3, axis="y")
    return save_figure(fig, out, f"probability-{metric}.png")


def plot_distributions(rows: list, metrics: list, spec, out: Path) -> str | None:
    """Histogram of each numeric metric, one overlaid per grid point."""
    rows = _done(rows)
    names = [m for m in metrics if any(_numeric(r.get(m)) for r in rows)
             and len({r.get(m) for r in rows}) > 1]
    if not names:
        return None
    cols = min(3, len(names))
    nrow = math.ceil(len(names) / cols)
    fig, axes = new_figure(nrow, cols, size=(4.0 * cols, 3.0 * nrow))
    groups = _groups(rows, spec)
    for k, name in enumerate(names):
        ax = axes[k // cols, k % cols]
        allv = [float(r[name]) for r in rows if _numeric(r.get(name))]
        bins = np.histogram_bin_edges(allv, bins=min(20, max(5, len(allv) // 3)))
        for i, (label, rs) in enumerate(groups.items()):
            v = [float(r[name]) for r in rs if _numeric(r.get(name))]
            ax.hist(v, bins=bins, alpha=0.5, color=COLORS[i % len(COLORS)], label=label)
        ax.set_xlabel(name, fontsize=8)
        ax.set_ylabel("runs")
    for k in range(len(names), nrow * cols):
        axes[k // cols, k % cols].set_visible(False)
    axes[0, 0].legend(fontsize=7)
    return save_figure(fig, out, "distributions.png")


def plot_bands(rows: list, journal, spec, out: Path) -> str | None:
    """Percentile bands (5-95, 25-75, median) of theta, L and d, and T per grid point."""
    groups = _groups(_done(rows), spec)
    fig, axes = new_figure(3, 1, size=(9.0, 8.0), sharex=True)
    drawn, tops = False, []
    for i, (label, rs) in enumerate(groups.items()):
        series = [s for s in (journal.series(r["key"]) for r in rs) if s is not None]
        if not series:
            continue
        drawn = True
        t = series[0]["t"]
        color = COLORS[i % len(COLORS)]
        for ax, (name, ylabel, conv) in zip(axes[:, 0], BAND_SERIES):
            keys = [name] + (["distance"] if name == "deployed_length" else [])
            for k, key in enumerate(keys):
                y = np.array([s[key] for s in series if s[key].shape == t.shape])
                y = conv(y) if conv else y
                q = np.nanpercentile(y, [5, 25, 50, 75, 95], axis=0)
                style = "-" if k == 0 else "--"
                ax.plot(t, q[2], style, color=color, linewidth=1.1, label=label if k == 0 else f"{label} (d)")
                if k == 1 or name != "deployed_length":
                    ax.fill_between(t, q[0], q[4], color=color, alpha=0.15, linewidth=0)
                    ax.fill_between(t, q[1], q[3], color=color, alpha=0.3, linewidth=0)
                if name == "tension_master" and np.any(np.isfinite(q[3])):
                    tops.append(3.0 * float(np.nanpercentile(q[3], 99)))
            ax.set_ylabel(ylabel, fontsize=8)
            ax.grid(alpha=0.3)
    if not drawn:
        return None
    if tops and max(tops) > 0:  # snap peaks would flatten the bands: clip at 3x the 75 % line's 99 % point
        axes[2, 0].set_ylim(-0.05 * max(tops), max(tops))
    axes[0, 0].set_title(f"{spec.name}: median, 25–75 % and 5–95 % of the samples per grid point "
                         "(snap peaks of T clipped)", fontsize=9)
    axes[1, 0].legend(fontsize=7)
    axes[-1, 0].set_xlabel("time [s]")
    return save_figure(fig, out, "bands.png")


def _default_plots(spec, keep: list, rows: list) -> list:
    axes = [a.paths[0] for a in spec.axes]
    bools = [m for m in keep if any(isinstance(r.get(m), bool) for r in rows)]
    nums = [m for m in keep if m not in bools and any(_numeric(r.get(m)) for r in rows)]
    plots = []
    if len(axes) == 1 or (len(axes) == 2 and BASE_AXIS in axes):
        x = [a for a in axes if a != BASE_AXIS][0] if len(axes) == 2 else axes[0]
        by = BASE_AXIS if len(axes) == 2 else None
        plots += [{"kind": "line", "x": x, "metric": m, "by": by} for m in nums]
    elif len(axes) == 2:
        plots += [{"kind": "heatmap", "x": axes[0], "y": axes[1], "metric": m} for m in nums]
    if spec.samples > 1:
        plots += [{"kind": "probability", "metric": m} for m in bools]
    return plots


def make_plots(spec, rows: list, tasks: list, journal, out: Path) -> list[Path]:
    """Every figure of the sweep (its ``plots`` list, or the defaults); the paths written."""

    out.mkdir(parents=True, exist_ok=True)
    keep = metrics_to_keep(spec)
    names = []
    for p in spec.plots or _default_plots(spec, keep, rows):
        if p["kind"] == "line":
            drawn = p["x"] in [q.path for q in spec.parameters]
            names.append(plot_line(rows, p["x"], p["metric"], out, p.get("by"), scatter=drawn))
        elif p["kind"] == "heatmap":
            names.append(plot_heatmap(rows, p["x"], p["y"], p["metric"], out))
        else:
            names.append(plot_probability(rows, p["metric"], spec, out))
    if spec.samples > 1:
        names += [plot_distributions(rows, keep, spec, out), plot_bands(rows, journal, spec, out)]
    return [out / n for n in names if n]
