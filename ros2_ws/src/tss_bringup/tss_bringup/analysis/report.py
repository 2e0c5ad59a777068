"""``./tss report BAG [BAG ...] --out DIR``: figures and rebound metrics from bags alone.

Reads ``/tss/tether/state``, ``/tss/master/state``, ``/tss/subsatellite/state`` and
(when present) ``/tss/plan`` of each bag, computes the metrics of
:mod:`tss_bringup.analysis.metrics` and writes into ``DIR``:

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

The bags are read by :mod:`tss_bringup.analysis.bagdata` and the figures drawn by
:mod:`tss_bringup.analysis.figures`; this module writes the markdown and is the command.

``--json`` prints the metrics as one JSON object on stdout, keyed by bag path (one
entry per bag).  Times are the messages' header stamps (simulation time).  A missing
or damaged bag is reported in one sentence with exit code 1.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from tss_bringup.analysis import metrics
from tss_bringup.analysis.bagdata import assign_labels, bag_metrics, load_bag
from tss_bringup.analysis.figures import make_figures
from tss_bringup.bagio import BagError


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
