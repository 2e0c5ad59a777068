"""Planned against flown: the closed-loop evidence table and figure from bags.

For each bag that carries a plan on ``/tss/plan``: the final length error against the
plan's end length, the final in-plane angle, the slack time and the largest rebound
shortfall (:func:`tss_bringup.analysis.metrics.compute_metrics`, through the report's
:func:`~tss_bringup.analysis.bagdata.bag_metrics`), the peak tension, and the largest angle
error from the plan during it (wrapped to ±180°), and the slack time and peak tension after the first
2 s (:data:`START_S`); the winch mode and dispersions come from the bag's
``custom_data``.  The figure overlays the planned and flown ``theta(t)``, ``L(t)`` and
``T(t)`` (the tension at the winch).

Command: ``python -m tss_bringup.closed_loop BAG [BAG ...] --out DIR`` (``DIR/closed_loop.md``,
``closed_loop.json``, ``closed_loop.png``).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from tss_bringup.analysis.bagdata import bag_custom_data, bag_metrics, load_bag
from tss_bringup.analysis.figures import line_style, save_figure
from tss_bringup.analysis.metrics import slack_intervals, slack_mask
from tss_bringup.bagio import BagError, read_messages
from tss_bringup.planning import flown_plan
from tss_common import topics


START_S = 2.0
"""The table's "after 2 s" columns leave out the start: the hand-over at t = 0 (an ejection
that outruns the winch, or a winch velocity error no command can know before it has run
through the winch) can slacken or snap the 10 m tether, and its rebound lasts about two
axial periods of it (0.9 s each; docs/closed-loop.md)."""


def read_plan(path) -> dict | None:
    """The plan a bag flew (:func:`tss_bringup.planning.flown_plan` of its ``/tss/plan``
    messages: the first plan, replaced from each re-plan's start by that re-plan):
    ``time`` [s], ``length`` [m], ``tension`` [N], ``theta`` [rad] arrays and ``plans``
    (how many), or None when the bag has no plan with angles."""
    plan = flown_plan(m.msg for m in read_messages(path, [topics.PLAN]))
    if plan is None or plan["theta"].size != plan["time"].size:
        return None
    return plan


def row(path) -> dict:
    """The table row of one bag (module docstring); SI units, angles in deg."""
    bag = load_bag(path)
    plan = read_plan(path)
    if plan is None:
        raise BagError(f"{path}: no plan with angles on /tss/plan to compare against")
    met = bag_metrics(bag)
    s = bag.series
    inside = bag.t <= plan["time"][-1]
    ref = np.interp(bag.t[inside], plan["time"], plan["theta"])
    meta = bag_custom_data(Path(path))
    tension = met["tension_n"]["master"]["overall"]["max"]
    return {"bag": str(path), "scenario": bag.scenario, "model": bag.model,
            "winch_mode": meta.get("winch_mode", "open_loop"),
            "final_length_error_m": float(s["deployed_length"][-1] - plan["length"][-1]),
            "final_angle_deg": math.degrees(float(s["in_plane_angle"][-1])),
            "max_angle_error_deg": math.degrees(float(np.max(np.abs(
                np.angle(np.exp(1j * (s["in_plane_angle"][inside] - ref))))))),
            "slack_time_s": met["slack"]["total_duration_s"],
            "slack_after_start_s": float(sum(
                max(0.0, b - max(a, START_S)) for a, b in
                slack_intervals(bag.t, slack_mask(s["slack_elements"])))),
            "peak_tension_after_start_n": float(np.max(s["tension_master"][bag.t > START_S])),
            "max_shortfall_m": met["rebound"]["max_shortfall_m"],
            "peak_tension_n": tension,
            "dispersion": json.loads(meta["dispersion"]) if "dispersion" in meta else None}


def table(rows) -> str:
    """Markdown table of :func:`row` results."""
    head = ("| bag | winch | final L error [m] | final θ [deg] | largest θ error [deg] | "
            f"slack time [s] | slack after {START_S:g} s [s] | largest shortfall [m] | peak tension [N] | "
            f"peak after {START_S:g} s [N] |\n|---|---|---|---|---|---|---|---|---|---|\n")

    def num(x, fmt):
        return "—" if x is None else format(x, fmt)

    return head + "".join(
        f"| {r['scenario']} ({r['model']}) | {r['winch_mode']} | {num(r['final_length_error_m'], '.3f')} | "
        f"{num(r['final_angle_deg'], '.3f')} | {num(r['max_angle_error_deg'], '.2f')} | "
        f"{num(r['slack_time_s'], '.1f')} | {num(r['slack_after_start_s'], '.1f')} | "
        f"{num(r['max_shortfall_m'], '.3f')} | {num(r['peak_tension_n'], '.4g')} | "
        f"{num(r['peak_tension_after_start_n'], '.4g')} |\n" for r in rows)


def figure(paths, out: Path, tension_limit: float | None = None) -> str:
    """Planned and flown theta(t), L(t), T(t) of the bags in one figure; returns its name."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    planned = False
    for i, path in enumerate(paths):
        bag, plan = load_bag(path), read_plan(path)
        meta = bag_custom_data(Path(path))
        label = f"{bag.scenario}: {meta.get('winch_mode', 'open_loop')}"
        st = {**line_style(i + 1), "linestyle": "-"}
        axes[0].plot(bag.t, np.degrees(bag.series["in_plane_angle"]), label=label, **st)
        axes[1].plot(bag.t, bag.series["deployed_length"], **st)
        axes[2].plot(bag.t, bag.series["tension_master"], **st)
        if plan is not None and not planned:
            planned = True
            pst = {"color": "black", "linestyle": ":", "linewidth": 1.6}
            axes[0].plot(plan["time"], np.degrees(plan["theta"]), label="plan", **pst)
            axes[1].plot(plan["time"], plan["length"], **pst)
            axes[2].plot(plan["time"], plan["tension"], **pst)
    axes[0].set(ylabel="in-plane angle θ [deg]", title="Planned (dotted) and flown")
    axes[1].set(ylabel="deployed length L [m]")
    axes[2].set(ylabel="tension at the winch T [N]", xlabel="time [s]")
    if tension_limit is not None:
        axes[2].set_ylim(-0.05 * tension_limit, tension_limit)
    axes[0].legend(fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    name = save_figure(fig, out, "closed_loop.png")
    plt.close(fig)
    return name


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tss_bringup.closed_loop",
                                 description=__doc__.split("\n")[0])
    ap.add_argument("bags", nargs="+", type=Path)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--tension-limit", type=float, default=None,
                    help="upper limit of the tension axis [N] (default: automatic)")
    args = ap.parse_args(argv)
    try:
        rows = [row(p) for p in args.bags]
        args.out.mkdir(parents=True, exist_ok=True)
        figure(args.bags, args.out, args.tension_limit)
    except BagError as exc:
        print(f"closed_loop: {exc}", file=sys.stderr)
        return 1
    (args.out / "closed_loop.json").write_text(json.dumps(rows, indent=1))
    (args.out / "closed_loop.md").write_text(table(rows))
    print(table(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
