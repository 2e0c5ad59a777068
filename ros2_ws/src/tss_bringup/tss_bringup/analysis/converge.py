"""Convergence study of the slack and rebound metrics: ``./tss converge SCENARIO``.

Runs one scenario offline at the time steps ``h, h/2, h/4`` and at element lengths
``l`` and ``l/2`` (``h``, ``l``: the scenario's ``integrator.step_s`` and
``tether.element_length_m``; the winch element's insertion length scales with ``l``),
computes the metrics of :func:`tss_bringup.analysis.slack_metrics.snap_metrics` for each run,
and writes a table (``convergence.md``), the numbers (``convergence.json``) and a
figure (``convergence.png``) under the output folder.

The lumped model integrates with its own error control (TR-BDF2), so the HHT step
means nothing to it: for ``--model lumped`` a step factor ``f`` scales its error
tolerances (``lumped.rtol``, ``atol_position_m``, ``atol_velocity_m_s``,
``strain_tolerance``) by ``f^2`` instead, the error a second-order method's step
``f h`` would leave, and the runs are labelled ``tol x f^2``.

The criterion (issue 12): the scenario's own settings come within 5 % of the finest
run (smallest step, shortest elements) on every metric.  A metric that misses it is
reported with its spread over all the runs, so that a quantity without a practical
limit is shown as that spread, not as one number.  Differences below a metric's floor
(:data:`~tss_bringup.analysis.slack_metrics.FLOORS`: 1 cm, 1 s, 1 mN, 0.01 deg, one
episode) count as agreement, since they are below what the sampling resolves.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tss_bringup.analysis.figures import new_figure, save_figure
from tss_bringup.analysis.slack_metrics import LABELS, compare, snap_metrics, stop_time
from tss_bringup.analysis.text import fmt_quantity
from tss_bringup.simulate import record_states
from tss_common.scenario import load_scenario
from tss_common.settings import SettingsError

STEP_FACTORS = (1.0, 0.5, 0.25)
ELEMENT_FACTORS = (1.0, 0.5)
TOLERANCE = 0.05
"""The criterion: the scenario's own settings within this fraction of the finest run [-]."""
RATE_HZ = 10.0
"""Output rate of the study runs [Hz]: one sample per default control period, so that
slack episodes are timed to 0.1 s."""


LUMPED_TOLERANCES = ("rtol", "atol_position_m", "atol_velocity_m_s", "strain_tolerance")
"""The lumped model's error tolerances that its refinement scales (module docstring)."""


@dataclass(frozen=True)
class Refinement:
    """One run of the study: time step [s], nominal element length [m] and the factor
    on the lumped model's error tolerances [-] (``by_tolerance``: a study that refines
    the tolerances, not the step)."""

    step_s: float
    element_length_m: float
    tolerance_factor: float = 1.0
    by_tolerance: bool = False

    @property
    def label(self) -> str:
        if self.by_tolerance:
            return f"tol x{self.tolerance_factor:g} l={self.element_length_m:g}m"
        return f"h={self.step_s:g}s l={self.element_length_m:g}m"


def refinements(scenario, step_factors=STEP_FACTORS, element_factors=ELEMENT_FACTORS) -> list:
    """The study's runs, the scenario's own settings first and the finest last (for the
    lumped model the step factors refine its tolerances: module docstring)."""
    h, l = scenario.integrator.step_s, scenario.tether.element_length_m
    if scenario.model == "lumped":
        runs = [Refinement(h, l * fl, fs * fs, by_tolerance=True) for fl in sorted(element_factors, reverse=True)
                for fs in sorted(step_factors, reverse=True)]
    else:
        runs = [Refinement(h * fs, l * fl) for fl in sorted(element_factors, reverse=True)
                for fs in sorted(step_factors, reverse=True)]
    if (runs[0].step_s, runs[0].element_length_m, runs[0].tolerance_factor) != (h, l, 1.0):
        raise ValueError("the step and element factors must include 1 (the scenario's own settings)")
    return runs


def overrides(scenario, ref: Refinement, end_time: float | None) -> dict:
    """Scenario overrides of one run (insertion length scaled with the element)."""
    ratio = scenario.tether.insert_length_m / scenario.tether.element_length_m
    doc = {"integrator": {"step_s": ref.step_s,
                          "min_step_s": min(scenario.integrator.min_step_s, ref.step_s / 64.0)},
           "tether": {"element_length_m": ref.element_length_m,
                      "insert_length_m": ratio * ref.element_length_m},
           "output": {"rate_hz": RATE_HZ}}
    if ref.tolerance_factor != 1.0:
        doc["lumped"] = {k: getattr(scenario.lumped, k) * ref.tolerance_factor for k in LUMPED_TOLERANCES}
    if end_time is not None:
        doc["end_time_s"] = float(end_time)
    return doc


def record_run(source: str, doc: dict, model: str | None, log=None) -> tuple[dict, object]:
    """One offline run of ``source`` with the overrides ``doc``: state arrays and summary."""
    scenario = load_scenario(source, {**doc, **({"model": model} if model else {})})

    def progress(fraction, text):
        if log is not None:
            print(f"    {100 * fraction:5.1f} %  {text}", file=log, flush=True)

    return record_states(scenario, progress=progress)


def write_report(out: Path, source: str, model: str, runs: list, results: dict,
                 verdict: dict) -> Path:
    """``convergence.md``, ``convergence.json`` and ``convergence.png`` under ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    labels = [r.label for r in runs]
    lines = [f"# Convergence of the slack and rebound metrics: `{source}` ({model})", "",
             "Each column is one run (time step h, nominal element length l); the first is the "
             "scenario's own settings, the last the finest. Criterion: the default within "
             f"{100 * TOLERANCE:g} % of the finest (or within the metric's floor).", "",
             "| metric | " + " | ".join(labels) + " | default vs finest | converged | spread |",
             "|---|" + "---|" * (len(labels) + 3)]
    for key, lab in LABELS.items():
        v = verdict[key]
        cells = [fmt_quantity(results[x]["metrics"][key], sig=4) for x in labels]
        rel = "–" if not math.isfinite(v["relative"]) else f"{100 * v['relative']:.1f} %"
        spread = "–" if v["spread"] is None else f"{fmt_quantity(v['spread'][0], sig=4)} … {fmt_quantity(v['spread'][1], sig=4)}"
        lines.append(f"| {lab} | " + " | ".join(cells) + f" | {rel} | {'yes' if v['converged'] else 'no'} | {spread} |")
    lines += ["", "| run | wall [s] | status |", "|---|---|---|"]
    for x in labels:
        r = results[x]
        lines.append(f"| {x} | {r['wall_s']:.1f} | {'ok' if r['success'] else r['message']} |")
    lines += ["", "![convergence](convergence.png)", ""]
    md = out / "convergence.md"
    md.write_text("\n".join(lines))
    (out / "convergence.json").write_text(json.dumps(
        {"scenario": source, "model": model, "runs": [{"label": x, **{k: v for k, v in results[x].items()}}
                                                       for x in labels],
         "verdict": verdict}, indent=2, default=float))
    _figure(out / "convergence.png", runs, results)
    return md


def _figure(path: Path, runs: list, results: dict) -> None:
    keys = list(LABELS)
    fig, axes = new_figure(2, 4, (16, 7))
    lengths = sorted({r.element_length_m for r in runs}, reverse=True)
    by_tolerance = runs[0].by_tolerance
    for ax, key in zip(np.ravel(axes), keys):
        for l in lengths:
            sel = [r for r in runs if r.element_length_m == l]
            y = [results[r.label]["metrics"][key] for r in sel]
            y = [np.nan if v is None else v for v in y]
            x = [r.tolerance_factor if by_tolerance else r.step_s for r in sel]
            ax.plot(x, y, "o-", label=f"l = {l:g} m")
        ax.set_xscale("log")
        ax.set_xlabel("factor on the error tolerances [-]" if by_tolerance else "time step h [s]")
        ax.set_title(LABELS[key], fontsize=9)
        ax.grid(True, alpha=0.3)
    np.ravel(axes)[0].legend(fontsize=8)
    save_figure(fig, path.parent, path.name)


def converge(source: str, out: Path, model: str | None = None, end_time: float | None = None,
             step_factors=STEP_FACTORS, element_factors=ELEMENT_FACTORS, log=sys.stderr) -> dict:
    """Run the study and write its report; returns ``{results, verdict, report}``."""
    scenario = load_scenario(source, {"model": model} if model else None)
    runs = refinements(scenario, step_factors, element_factors)
    results = {}
    for i, ref in enumerate(runs, 1):
        if log is not None:
            print(f"[{i}/{len(runs)}] {ref.label}", file=log, flush=True)
        t0 = time.monotonic()
        rec, summary = record_run(source, overrides(scenario, ref, end_time), model, log)
        t_stop = stop_time(scenario, rec)
        m = snap_metrics(rec["t"], rec["deployed_length"], rec["distance"], rec["in_plane_angle"],
                         rec["tension_master"], rec["tension_subsatellite"], rec["slack_elements"],
                         t_stop)
        results[ref.label] = {"step_s": ref.step_s, "element_length_m": ref.element_length_m,
                              "tolerance_factor": ref.tolerance_factor,
                              "t_stop_s": t_stop, "metrics": m, "success": summary.success,
                              "message": summary.message, "wall_s": time.monotonic() - t0}
    verdict = compare(results, runs[0].label, runs[-1].label, TOLERANCE)
    report = write_report(out, source, model or scenario.model, runs, results, verdict)
    return {"results": results, "verdict": verdict, "report": report}


def _factors(text: str) -> tuple:
    try:
        vals = tuple(float(x) for x in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from None
    if not vals or any(not (v > 0.0 and math.isfinite(v)) for v in vals):
        raise argparse.ArgumentTypeError(f"factors must be positive, got {text!r}")
    return vals


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="tss converge", description=__doc__.split("\n\n")[0])
    p.add_argument("scenario", help="shipped scenario name or YAML file")
    p.add_argument("--model", help="tether model (default: the scenario's)")
    p.add_argument("--end-time", type=float, help="simulated duration of every run [s]")
    p.add_argument("--steps", type=_factors, default=STEP_FACTORS,
                   help="time-step factors (default 1,0.5,0.25)")
    p.add_argument("--elements", type=_factors, default=ELEMENT_FACTORS,
                   help="element-length factors (default 1,0.5)")
    p.add_argument("--out", type=Path, help="output folder (default bags/converge-SCENARIO)")
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    out = args.out or Path("bags") / f"converge-{Path(args.scenario).stem}"
    try:
        res = converge(args.scenario, out, args.model, args.end_time, args.steps, args.elements)
    except (SettingsError, ValueError, FileNotFoundError) as exc:
        print(f"tss converge: {exc}", file=sys.stderr)
        return 2
    print(res["report"].read_text())
    failed = [k for k, v in res["verdict"].items() if not v["converged"]]
    print(f"converged: {len(LABELS) - len(failed)} of {len(LABELS)} metrics"
          + (f"; not: {', '.join(failed)}" if failed else ""))
    runs_failed = [k for k, r in res["results"].items() if not r["success"]]
    return 1 if runs_failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
