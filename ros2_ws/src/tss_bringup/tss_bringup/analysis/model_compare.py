"""ANCF-ALE against the lumped-mass model on a slack case, read from bags:
``./tss compare SCENARIO``.

The two tether models share no code beyond the orbit field (cable elements with a
variable-length winch element against beads and tension-only springs with bead
insertion), so where they agree on a slack case the agreement is evidence for both.
Each model flies the scenario offline (:func:`tss_bringup.simulate.simulate`, one bag
each, sampled at 10 Hz so that slack episodes are timed to 0.1 s); the bags are read
back (:func:`tss_bringup.analysis.bagdata.load_bag`) and the rebound metrics of
:func:`tss_bringup.analysis.slack_metrics.snap_metrics` are compared (issue 12, item 4): the
first snap peak, the first slack episode after the stop, the largest shortfall
``L - d`` in the first 1000 s after the stop and the total slack time, within 10 %
of the lumped model's values (or within the metric's floor, :data:`~tss_bringup.analysis.slack_metrics.FLOORS`).
Long snap sequences are chaotic, so statistics are compared, not late time histories.

Writes ``compare.md`` (the table and verdict), ``compare.json`` and ``compare.png``
(length minus distance, end tension and slack against time, both models) under the
output folder, and keeps the bags there.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from tss_bringup.analysis.bagdata import load_bag
from tss_bringup.analysis.figures import new_figure, save_figure
from tss_bringup.analysis.slack_metrics import FLOORS, LABELS, compare, snap_metrics, stop_time
from tss_bringup.analysis.text import fmt_quantity
from tss_bringup.progress import Progress
from tss_bringup.simulate import simulate
from tss_common.scenario import load_scenario
from tss_common.settings import SettingsError
from tss_dynamics.models import MODELS as KNOWN_MODELS

MODELS = ("ancf", "lumped")
"""The compared models; the last is the reference of the relative deviations."""
METRICS = ("first_snap_peak_n", "first_slack_s", "shortfall_first_m", "slack_time_s")
"""The compared metrics (issue 12, item 4)."""
TOLERANCE = 0.10
"""Largest relative deviation counted as agreement."""
RATE_HZ = 10.0
"""Output rate of the compared runs [Hz]."""


def bag_snap_metrics(bag_path: Path, scenario) -> dict:
    """:func:`snap_metrics` of one bag of ``scenario``; the stop is the plan's duration
    or the winch stop detected in the bag (:func:`~tss_bringup.analysis.slack_metrics.stop_time`)."""
    bag = load_bag(bag_path)
    s = bag.series
    t_stop = stop_time(scenario, {"t": bag.t, "deployment_velocity": s["deployment_velocity"]})
    out = snap_metrics(bag.t, s["deployed_length"], s["distance"], s["in_plane_angle"], s["tension_master"],
                       s["tension_subsatellite"], s["slack_elements"], t_stop)
    return {"t_stop_s": float(t_stop), **out}


def fly(source: str, model: str, bag: Path, end_time: float | None, log=sys.stderr) -> dict:
    """One offline run of ``source`` with ``model`` into ``bag``; its summary and wall time."""
    scenario = load_scenario(source, {"model": model, "output": {"rate_hz": RATE_HZ}})
    prog = Progress(f"{model:7s}") if log is not None else None
    t0 = time.monotonic()
    out = simulate(scenario, bag, model, end_time=end_time,
                   progress=(lambda f, text: prog(f, text)) if prog else None)
    if prog is not None:
        prog.done()
    out["wall_s"] = time.monotonic() - t0
    return out


def compare_models(source: str, out: Path, models=MODELS, end_time: float | None = None,
                   log=sys.stderr) -> dict:
    """Fly ``source`` with each model, compare the bags; ``{results, verdict, report}``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    scenario = load_scenario(source)
    results = {}
    for model in models:
        bag = out / f"bag-{model}"
        run = fly(source, model, bag, end_time, log)
        results[model] = {"metrics": bag_snap_metrics(bag, scenario), "bag": str(bag), "success": not run.get("failure"),
                          "message": run.get("failure") or "", "wall_s": run["wall_s"]}
    verdict = compare(results, models[0], models[-1], TOLERANCE, METRICS)
    report = write_report(out, source, list(models), results, verdict)
    return {"results": results, "verdict": verdict, "report": report}


def write_report(out: Path, source: str, models: list, results: dict, verdict: dict) -> Path:
    """``compare.md``, ``compare.json`` and ``compare.png`` under ``out``."""
    ref = models[-1]
    lines = [f"# ANCF-ALE against lumped mass on `{source}`", "",
             f"Each model flew the scenario offline into its own bag ({RATE_HZ:g} Hz); the metrics are "
             f"read from the bags. Criterion: within {100 * TOLERANCE:g} % of `{ref}` "
             "(or within the metric's floor).", "",
             "| metric | " + " | ".join(models) + " | deviation | agree |", "|---|" + "---|" * (len(models) + 2)]
    for key in METRICS:
        v = verdict[key]
        rel = "–" if not math.isfinite(v["relative"]) else f"{100 * v['relative']:.1f} %"
        cells = [fmt_quantity(results[m]["metrics"][key], sig=4) for m in models]
        lines.append(f"| {LABELS[key]} | " + " | ".join(cells) + f" | {rel} | {'yes' if v['converged'] else 'no'} |")
    lines += ["", "| model | winch stop [s] | wall [s] | status | bag |", "|---|---|---|---|---|"]
    for m in models:
        r = results[m]
        lines.append(f"| {m} | {r['metrics']['t_stop_s']:.1f} | {r['wall_s']:.1f} | "
                     f"{'ok' if r['success'] else r['message']} | `{Path(r['bag']).name}` |")
    lines += ["", "![histories](compare.png)", ""]
    md = out / "compare.md"
    md.write_text("\n".join(lines))
    (out / "compare.json").write_text(json.dumps({"scenario": source, "models": models, "results": results,
                                                  "verdict": verdict, "floors": {k: FLOORS[k] for k in METRICS}},
                                                 indent=2, default=float))
    _figure(out, models, results)
    return md


def _figure(out: Path, models: list, results: dict) -> None:
    fig, axes = new_figure(3, 1, (10, 8), sharex=True)
    axes = np.ravel(axes)
    for m in models:
        bag = load_bag(results[m]["bag"])
        s, t = bag.series, bag.t
        axes[0].plot(t, s["deployed_length"] - s["distance"], lw=0.8, label=m)
        axes[1].plot(t, np.maximum(s["tension_master"], s["tension_subsatellite"]), lw=0.6, label=m)
        axes[2].plot(t, s["slack_elements"], lw=0.6, label=m)
    for ax, lab in zip(axes, ("L - d [m]", "largest end tension [N]", "slack elements [-]")):
        ax.set_ylabel(lab)
        ax.grid(True, alpha=0.3)
    axes[0].legend()
    axes[-1].set_xlabel("t [s]")
    save_figure(fig, out, "compare.png")


def _models(text: str) -> tuple:
    names = tuple(x.strip() for x in text.split(",") if x.strip())
    unknown = [n for n in names if n not in KNOWN_MODELS]
    if len(names) < 2 or unknown:
        raise argparse.ArgumentTypeError(f"expected two or more of {', '.join(KNOWN_MODELS)}, got {text!r}")
    return names


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="tss compare", description=__doc__.split("\n\n")[0])
    p.add_argument("scenario", help="shipped scenario name or YAML file")
    p.add_argument("--models", type=_models, default=MODELS, help="comma-separated (default ancf,lumped)")
    p.add_argument("--end-time", type=float, help="simulated duration of every run [s]")
    p.add_argument("--out", type=Path, help="output folder (default bags/compare-SCENARIO)")
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    out = args.out or Path("bags") / f"compare-{Path(args.scenario).stem}"
    try:
        res = compare_models(args.scenario, out, args.models, args.end_time)
    except (SettingsError, ValueError, FileNotFoundError) as exc:
        print(f"tss compare: {exc}", file=sys.stderr)
        return 2
    print(res["report"].read_text())
    failed = [m for m, r in res["results"].items() if not r["success"]]
    disagree = [k for k, v in res["verdict"].items() if not v["converged"]]
    print(f"agree on {len(METRICS) - len(disagree)} of {len(METRICS)} metrics"
          + (f"; not: {', '.join(disagree)}" if disagree else ""))
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
