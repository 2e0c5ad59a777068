"""``./tss reproduce``: every paper scenario with every model, reports and the paper-vs-ours table.

Runs the shipped ``paper-*`` scenarios (Zhang et al. 2022, Sec. 5; physics.md §6) with
the ANCF-ALE tether and the dumbbell (Sec. 5.1.1 also with the analytic CW model;
Sec. 5.3 with ANCF-ALE only) into bags under ``bags/reproduce/``, writes one
``./tss report`` per paper section under ``docs/reproduction/<section>/`` and the table
``docs/reproduction/paper-vs-ours.md`` (with ``claims.json``): each number or
phenomenon the paper reports, ours beside it, and a verdict from a stated criterion.

Every figure of the table is computed here from the bags (the same arrays that
``./tss report`` reads); nothing is copied from an earlier run.  The paper's values
are quoted from its text (its figures, Table 1 and Table 2 are lost; physics.md §6).
A run that cannot be made (e.g. rigid satellites before the rigid-body model exists)
is listed as *not run* with the model's own sentence instead of failing the rest.

This module runs the simulations, loads the bags and writes the reports and the table;
the rows of the table, each with its criterion, are
:mod:`tss_bringup.analysis.reproduce_claims`.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from tss_bringup.analysis.bagdata import bag_metrics, load_bag
from tss_bringup.analysis.figures import new_figure, save_figure
from tss_bringup.analysis.libration import libration_balance
from tss_bringup.analysis.report import report
from tss_bringup.analysis.reproduce_claims import Row, all_claims
from tss_bringup.progress import Progress
from tss_bringup.simulate import simulate
from tss_common.physics import orbital_rate
from tss_common.planar_dumbbell import reduced_mass
from tss_common.scenario import load_scenario

SECTIONS = {
    "5.1.1": [("paper-5.1.1", "ancf"), ("paper-5.1.1", "analytic"),
              ("paper-5.1.1-dumbbell-L0-0.01", "dumbbell"), ("paper-5.1.1-dumbbell-L0-1", "dumbbell")],
    "5.1.2": [("paper-5.1.2", "ancf"), ("paper-5.1.2", "dumbbell")],
    "5.2.1": [("paper-5.2.1-optimal", "ancf"), ("paper-5.2.1-optimal", "dumbbell"),
              ("paper-5.2.1-optimal-bounded", "ancf")],
    "5.2.2": [("paper-5.2.2-improved", "ancf"), ("paper-5.2.2-improved", "dumbbell")],
    "5.3": [("paper-5.3-optimal", "ancf"), ("paper-5.3-improved", "ancf")],
}
"""Runs per paper section: (shipped scenario, model)."""


@dataclass
class Run:
    """One simulation of the reproduction."""

    section: str
    scenario: str
    model: str
    bag: str
    ok: bool = False
    message: str = ""
    wall_time_s: float = 0.0
    slack_events: int | None = None
    """Taut→slack transitions sampled at every winch control period (RunSummary)."""


# ----------------------------------------------------------------------------- figure

def fig_libration_balance(balance: dict, out: Path) -> str:
    """The rebound's effect on the libration (Sec. 5.2.1): the ANCF-ALE angle with the
    balance driven by d(t) over it, and the libration without the bounce."""
    fig, axes = new_figure()
    ax = axes[0, 0]
    t = balance["t"]
    ax.plot(t, np.degrees(balance["measured"]), color="C0", linewidth=2.0, label="ANCF-ALE (bag)")
    ax.plot(t, np.degrees(balance["with_distance"]), color="C1", linestyle="--", linewidth=1.2,
            label="angular-momentum balance driven by the distance d(t)")
    ax.plot(t, np.degrees(balance["with_length"]), color="0.4", linestyle=":", linewidth=1.4,
            label="the same from the stop, driven by L(t): no bounce")
    ax.set(xlabel="time t [s]", ylabel="in-plane angle θ [deg]",
           title="Station keeping, optimal profile: the bounce moves the libration")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return save_figure(fig, out, "libration_balance.png")



# ----------------------------------------------------------------------------- running

def run_all(sections, bags_dir: Path, reuse: bool = False, end_time: float | None = None,
            log=sys.stderr) -> dict:
    """Simulate every (scenario, model) of ``sections`` into ``bags_dir``.

    Parameters
    ----------
    sections : list of str
        Keys of :data:`SECTIONS`.
    bags_dir : Path
        Directory of the bags (``<scenario>-<model>``) and their summaries.
    reuse : bool
        Keep a bag that exists with a summary of a successful run instead of re-running.
    end_time : float, optional
        Shorten every run to this simulated time [s] (quick checks; the table says so).
    log : file
        Where the progress lines go.

    Returns
    -------
    dict
        ``{(scenario, model): Run}``.
    """
    todo = [(s, sc, m) for s in sections for sc, m in SECTIONS[s]]
    out = {}
    bags_dir.mkdir(parents=True, exist_ok=True)
    for k, (section, name, model) in enumerate(todo, 1):
        bag = bags_dir / f"{name}-{model}"
        summary_file = bags_dir / f"{name}-{model}.summary.json"
        if reuse and bag.is_dir() and summary_file.is_file():
            run = Run(**json.loads(summary_file.read_text()))
            if run.ok:
                print(f"[{k}/{len(todo)}] {name} ({model}): reusing {bag}", file=log, flush=True)
                out[(name, model)] = run
                continue
        if bag.exists():
            shutil.rmtree(bag)
        run = Run(section, name, model, str(bag))
        print(f"[{k}/{len(todo)}] {name} ({model}) ...", file=log, flush=True)
        t0 = time.monotonic()
        try:
            scenario = load_scenario(name)
            res = simulate(scenario, bag, model, end_time, progress=Progress(f"  {name} ({model})", stream=log))
            run.ok, run.message = not res.get("failure"), res.get("failure") or ""
            run.slack_events = int(res.get("slack_events", 0))
        except (ValueError, RuntimeError) as exc:  # SettingsError, PlanFailed, models refusing a scenario
            run.ok, run.message = False, str(exc).split("\n")[0]
            shutil.rmtree(bag, ignore_errors=True)
        run.wall_time_s = time.monotonic() - t0
        status = "done" if run.ok else f"NOT RUN: {run.message}"
        print(f"[{k}/{len(todo)}] {name} ({model}) {status} ({run.wall_time_s:.0f} s)", file=log, flush=True)
        summary_file.write_text(json.dumps(asdict(run)))
        out[(name, model)] = run
    return out


def load_bags(runs: dict) -> dict:
    """Loaded bags with their metrics, for every run that left a bag."""
    out = {}
    for key, run in runs.items():
        if Path(run.bag).is_dir():
            try:
                bag = load_bag(run.bag)
            except Exception:  # a run that failed before its first state message
                continue
            bag.label = run.model
            bag.metrics = bag_metrics(bag)
            out[key] = bag
    return out


def _parameter_lines() -> list[str]:
    s = load_scenario("default")
    m1, m2 = s.master.mass_kg, s.subsatellite.mass_kg
    t = s.tether
    w = orbital_rate(s.orbit.altitude_m)
    p = s.planner
    return [f"- orbit: {s.orbit.altitude_m / 1e3:g} km, `{s.orbit.field}` field, period {2 * math.pi / w:.0f} s",
            f"- masses: master {m1:g} kg, subsatellite {m2:g} kg (reduced mass {reduced_mass(m1, m2):.1f} kg)",
            f"- tether: d = {t.diameter_m * 1e3:g} mm, ρ = {t.density_kg_m3:g} kg/m³, "
            f"E = {t.youngs_modulus_pa:.3g} Pa "
            f"(EA = {t.axial_stiffness_n:.4g} N), c = {t.damping_n_s:g} N s, {t.material_law}, "
            f"elements {t.element_length_m:g} m",
            f"- deployment: {s.initial.length_m:g} m → {p.final_length_m:g} m in {p.duration_s:g} s, "
            f"{p.tension_min_n:g} ≤ T ≤ {p.tension_max_n:g} N, "
            f"final angle band {math.degrees(p.final_angle_band_rad):g} deg, "
            f"weights θ {p.weights.angle:g}, θ' {p.weights.rate:g}, Λ'' {p.weights.acceleration:g} (improved)",
            "- choice and reasoning: [docs/calibration.md](../calibration.md)"]


def write_table(rows: list[Row], runs: dict, out: Path, sections, end_time: float | None) -> Path:
    """Write ``paper-vs-ours.md`` and ``claims.json`` into ``out``; for a subset of the
    sections (``--only``) they get the suffix ``-<sections>`` so the full table stays."""
    lines = ["# Paper vs ours", "",
             "Zhang et al. 2022 (Defence Technology), Sec. 5, against this simulator. Written by `./tss reproduce` "
             "from the bags of the runs below; every number in the *ours* column is computed from those bags "
             "(`tss_bringup/analysis/reproduce_claims.py`, metrics of `tss_bringup/analysis/metrics.py`). The paper's values are quoted "
             "from its text (physics.md §6); its figures and Tables 1–2 are lost, so the verdict criterion of each "
             "row is stated beside it.", ""]
    if end_time is not None:
        lines += [f"**Shortened runs: every simulation ended at t = {end_time:g} s** "
                  "(not the scenarios' end times).", ""]
    lines += ["Parameter set (scenario `default`; the paper scenarios override only what their section changes):", ""]
    lines += _parameter_lines()
    lines += ["", "| section | claim | paper | ours | verdict | criterion |", "|---|---|---|---|---|---|"]
    cell = lambda x: str(x).replace("|", "\\|")  # noqa: E731
    for r in rows:
        lines.append("| " + " | ".join(cell(x) for x in (r.section, r.claim, r.paper, r.ours, f"**{r.verdict}**",
                                                          r.criterion)) + " |")
    counts = {v: sum(r.verdict == v for r in rows) for v in ("reproduced", "partly", "not reproduced", "not run")}
    lines += ["", "Verdicts: " + ", ".join(f"{n} {v}" for v, n in counts.items()), "",
              "## Runs", "", "| section | scenario | model | bag | result | wall [s] |", "|---|---|---|---|---|---|"]
    for run in runs.values():
        res = "ok" if run.ok else f"not run: {cell(run.message)}"
        lines.append(f"| {run.section} | `{run.scenario}` | {run.model} | `{run.bag}` | {res} "
                     f"| {run.wall_time_s:.0f} |")
    lines += ["", "## Reports", ""]
    lines += [f"- Sec. {s}: [{s}/report.md]({s}/report.md)" for s in sections if (out / s / "report.md").is_file()]
    if (out / "5.2.1" / "libration_balance.png").is_file() and "5.2.1" in sections:
        lines.append("- Sec. 5.2.1, why the rebound moves the libration: "
                     "[5.2.1/libration_balance.png](5.2.1/libration_balance.png)")
    lines.append("")
    suffix = "" if set(sections) == set(SECTIONS) else "-" + "-".join(sections)
    path = out / f"paper-vs-ours{suffix}.md"
    path.write_text("\n".join(lines))
    (out / f"claims{suffix}.json").write_text(json.dumps({"end_time_s": end_time, "rows": [asdict(r) for r in rows]},
                                                indent=1, default=float))
    return path


def reproduce(out: Path, bags_dir: Path, sections=None, reuse: bool = False, end_time: float | None = None,
              log=sys.stderr) -> list[Row]:
    """Run, report and tabulate the selected paper sections (default: all).

    Parameters
    ----------
    out : Path
        Output directory (``<section>/`` reports, ``paper-vs-ours.md``, ``claims.json``).
    bags_dir : Path
        Bag directory.
    sections : list of str, optional
        Keys of :data:`SECTIONS`.
    reuse : bool
        Reuse existing successful bags.
    end_time : float, optional
        Shorten every run [s].
    log : file
        Progress lines.

    Returns
    -------
    list of Row
    """
    sections = list(sections or SECTIONS)
    bad = [s for s in sections if s not in SECTIONS]
    if bad:
        raise ValueError(f"unknown section(s) {bad}; choose from {', '.join(SECTIONS)}")
    if end_time is not None and not end_time > 0.0:
        raise ValueError(f"--end-time must be positive, got {end_time} s")
    runs = run_all(sections, bags_dir, reuse, end_time, log)
    out.mkdir(parents=True, exist_ok=True)
    for s in sections:
        paths = [runs[(sc, m)].bag for sc, m in SECTIONS[s] if runs[(sc, m)].ok]
        if paths:
            print(f"report Sec. {s} -> {out / s}", file=log, flush=True)
            report(paths, out / s)
    bags = load_bags(runs)
    optimal = bags.get(("paper-5.2.1-optimal", "ancf"))
    if "5.2.1" in sections and optimal is not None:
        (out / "5.2.1").mkdir(parents=True, exist_ok=True)
        fig_libration_balance(libration_balance(optimal), out / "5.2.1")
    rows = all_claims(bags, runs, sections)
    path = write_table(rows, runs, out, sections, end_time)
    print(f"table: {path}", file=log, flush=True)
    return rows


# ----------------------------------------------------------------------------- CLI

def _rel(p: Path) -> Path:
    try:
        return p.resolve().relative_to(Path.cwd().resolve())
    except ValueError:
        return p


def main(argv=None) -> int:
    root = Path(os.environ.get("TSS_ROOT", "."))
    ap = argparse.ArgumentParser(prog="tss reproduce", description=__doc__.split("\n")[0],
                                 epilog="./tss reproduce --calibration-study [--out DIR] runs the parameter study of "
                                        "docs/calibration.md instead (tss_bringup.analysis.calibration_study).")
    ap.add_argument("--out", type=Path, default=root / "docs" / "reproduction", help="report directory")
    ap.add_argument("--bags", type=Path, default=root / "bags" / "reproduce", help="bag directory")
    ap.add_argument("--only", nargs="+", metavar="SECTION", choices=list(SECTIONS),
                    help=f"paper sections to run ({', '.join(SECTIONS)}; default all)")
    ap.add_argument("--reuse", action="store_true", help="reuse the bags of earlier successful runs")
    ap.add_argument("--end-time", type=float, metavar="S", help="shorten every run (quick check) [s]")
    args = ap.parse_args(argv)
    try:
        rows = reproduce(_rel(args.out), _rel(args.bags), args.only, args.reuse, args.end_time)
    except ValueError as exc:
        print(f"tss reproduce: {exc}", file=sys.stderr)
        return 1
    for r in rows:
        print(f"{r.section:6s} {r.verdict:15s} {r.claim}: {r.ours}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
