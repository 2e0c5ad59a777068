"""The parameter study behind docs/calibration.md (``./tss reproduce --calibration-study``).

Planner sweeps (final angle band, acceleration weight), ANCF-ALE runs over tether
stiffness and damping against the spring-mass bounce :func:`rebound_height`, and the
classical-GPM sweep over the number of Legendre-Gauss points that shows where the
paper's rebound comes from.  Writes ``calibration-study.md``; every number in it is
computed by the runs here.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from tss_bringup.analysis import metrics
from tss_bringup.analysis.libration import libration_from_distance
from tss_bringup.analysis.text import fmt_quantity
from tss_bringup.analysis.transients import (SETTLE_FRACTION, SMALLER, match_score, rebound_height, settle_time,
                                             shortfalls, slack_before)
from tss_bringup.planning import resolve_deployment
from tss_bringup.simulate import record_states
from tss_common.physics import orbital_rate, station_keeping_tension
from tss_common.planar_dumbbell import reduced_mass
from tss_common.scenario import load_scenario
from tss_dynamics.runner import run
from tss_planner.planner import plan

STUDY_TETHERS = ((1e11, 100.0), (1e11, 2000.0), (1e11, 10000.0), (3e10, 2000.0),
                 (1e10, 100.0), (1e10, 2000.0), (1e10, 10000.0))
"""(Young's modulus [Pa], damping c [N s]) pairs of the tether study."""
STUDY_CLASSICAL_POINTS = tuple(range(24, 41))
"""LG points of the classical-GPM study (``paper-5.2.1-optimal`` uses 36, the best match) [-]."""
STUDY_END_S = 4500.0
"""End of the study's ANCF-ALE runs [s]: the deployment plus 1500 s of station keeping."""
STUDY_STARTUP_MESHES = ((30.0, 45.0, 5), (30.0, 45.0, 3), (5.0, 7.5, 5), (2.5, 3.75, 5))
"""(element length [m], insert length [m], Gauss points) of the start-up study: the
default, fewer Gauss points, and two refinements of the 10 m start tether."""
STUDY_STARTUP_END_S = 20.0
"""End of the start-up study's runs [s]."""
STUDY_STEPS_S = (0.05, 0.025, 0.0125, 0.00625)
"""HHT steps of the rebound's time-step study (scenario default 0.05 s) [s]."""
STUDY_BANDS_DEG = (0.0, 0.5, 1.0, 2.0)
"""Final angle bands of the planner study [deg]."""
STUDY_WEIGHTS = (0.01, 0.03, 0.1, 0.3)
"""Weights of (d^2 Lambda / d tau^2)^2 of the improved-objective study [-]."""


def _record(scenario, end_time: float) -> dict:
    """Tether-state arrays of one offline run without a bag (study runs)."""
    out, summary = record_states(scenario, end_time)
    if summary.failure:
        raise RuntimeError(f"{scenario.name}: {summary.failure}")
    out["slack_events"] = summary.slack_events
    return out


def _flown(scenario, end_time: float) -> tuple[dict, dict, np.ndarray, float]:
    """One study run with its metrics: ``(record, metrics, after-the-stop mask, largest
    shortfall L - d after the stop [m])``."""
    r = _record(scenario, end_time)
    mt = metrics.compute_metrics(r["t"], r["deployed_length"], r["deployment_velocity"], r["distance"],
                                 r["in_plane_angle"], r["tension_master"], r["tension_subsatellite"],
                                 r["slack_elements"], planned_end=scenario.planner.duration_s)
    after = r["t"] >= mt["deployment_end_s"]
    return r, mt, after, float(np.max((r["deployed_length"] - r["distance"])[after]))


def calibration_study(out: Path, log=sys.stderr) -> Path:
    """The parameter study behind docs/calibration.md, written to ``calibration-study.md``.

    Planner: the final angle band against the station-keeping libration it leaves
    (linear libration at ``sqrt(3) w``: amplitude ``sqrt(theta_f^2 + (theta_f'/w)^2 / 3)``),
    and the improved objective's acceleration weight against swing and final tension.
    Tether: ANCF-ALE runs of both default profiles to :data:`STUDY_END_S` for each
    (E, c) of :data:`STUDY_TETHERS`, against :func:`rebound_height`.  Transcription: the
    classical GPM over :data:`STUDY_CLASSICAL_POINTS` (:func:`_classical_points_study`).

    Parameters
    ----------
    out : Path
        Output directory.
    log : file
        Progress lines.

    Returns
    -------
    Path
        The markdown file.
    """
    base = load_scenario("default")
    w = orbital_rate(base.orbit.altitude_m)
    m1, m2 = base.master.mass_kg, base.subsatellite.mass_kg
    m = reduced_mass(m1, m2)
    lf = base.planner.final_length_m
    t_eq = station_keeping_tension(m, w, lf)
    lines = ["# Calibration study", "",
             "Written by `./tss reproduce --calibration-study` (tss_bringup/analysis/calibration_study.py); "
             "read with [docs/calibration.md](../calibration.md). Scenario `default` except where a column says "
             f"otherwise; reduced mass {m:.1f} kg, Lf = {lf:g} m, 3 m w² Lf = {t_eq:.4f} N.", "",
             "## Planner: final angle band", "",
             "| band [deg] | profile | θ(tf) [deg] | (dθ/dτ)(tf) [deg] | station-keeping libration [deg] | "
             "swing [m] | T(tf) [N] |", "|---|---|---|---|---|---|---|"]
    for band in STUDY_BANDS_DEG:
        for obj in ("optimal", "improved"):
            print(f"study: plan {obj}, band {band:g} deg", file=log, flush=True)
            sc = load_scenario("default", {"planner": {"objective": obj, "final_angle_band_rad": math.radians(band)}})
            p = plan(sc).profile
            thf, rate = float(p.theta[-1]), float(p.theta_dot[-1]) / w
            amp = math.degrees(math.sqrt(thf ** 2 + rate ** 2 / 3.0))
            lines.append(f"| {band:g} | {obj} | {math.degrees(thf):.3f} | {math.degrees(rate):.3f} | {amp:.3f} | "
                         f"{np.max(np.abs(p.length * np.sin(p.theta))):.1f} | {p.tension[-1]:.4f} |")
    lines += ["", "## Improved objective: weight of the tether acceleration", "",
              "| weight | swing [m] | start velocity [m/s] | T(tf) [N] | max T [N] |", "|---|---|---|---|---|"]
    for wt in STUDY_WEIGHTS:
        print(f"study: plan improved, acceleration weight {wt:g}", file=log, flush=True)
        p = plan(load_scenario("default", {"planner": {"weights": {"acceleration": wt}}})).profile
        lines.append(f"| {wt:g} | {np.max(np.abs(p.length * np.sin(p.theta))):.1f} | {p.velocity[0]:.3f} | "
                     f"{p.tension[-1]:.4f} | {np.max(p.tension):.4f} |")
    lines += ["", f"## Tether stiffness and damping (ANCF-ALE, runs to {STUDY_END_S:g} s)", "",
              "ζ: damping ratio of the 600 m axial mode, c / (2 sqrt(EA m Lf)); h: spring-mass bounce "
              "(`rebound_height`, undamped upper bound); shortfall: largest L − d after the stop; settle: last "
              f"time after the stop with |T − 3 m w² Lf| > {SETTLE_FRACTION:.0%}.", "",
              "| E [Pa] | c [N s] | EA [N] | ζ | profile | T(tf) [N] | h [m] | shortfall [m] | slack intervals "
              "after stop | slack events (0.1 s) | min T after stop [N] | settle [s] |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    area = base.tether.area_m2
    with tempfile.TemporaryDirectory() as tmp:
        flown = {}
        for obj in ("optimal", "improved"):
            sc = load_scenario("default", {"planner": {"objective": obj}})
            flown[obj], msg = resolve_deployment(sc, Path(tmp) / f"{obj}.csv")
            flown[obj] = (flown[obj], float(msg.tension[-1]))
        for e_mod, c in STUDY_TETHERS:
            ea = e_mod * area
            zeta = c / (2.0 * math.sqrt(ea * m * lf))
            for obj in ("optimal", "improved"):
                print(f"study: ANCF-ALE {obj}, E = {e_mod:.3g} Pa, c = {c:g} N s", file=log, flush=True)
                sc, t_f = flown[obj]
                sc = dataclasses.replace(sc, model="ancf", tether=dataclasses.replace(
                    sc.tether, youngs_modulus_pa=e_mod, damping_n_s=c))
                r, mt, after, short = _flown(sc, STUDY_END_S)
                td = mt["deployment_end_s"]
                n_iv = sum(1 for a, _ in mt["slack"]["intervals"] if a >= td)
                t_low = float(np.min(r["tension_master"][after & (r["t"] <= td + 100.0)]))
                t_set = settle_time(r["t"], r["tension_master"], np.full_like(r["t"], t_eq), td)
                lines.append(f"| {e_mod:.3g} | {c:g} | {ea:.4g} | {zeta:.4f} | {obj} | {t_f:.4f} | "
                             f"{fmt_quantity(rebound_height(t_f, t_eq, lf, ea), '', 3)} | {fmt_quantity(short, '', 3)} | {n_iv} | "
                             f"{r['slack_events']} | {t_low:.4f} | {t_set:.0f} |")
    lines += _startup_study(log)
    lines += _step_study(log)
    lines += _classical_points_study(log)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "calibration-study.md"
    path.write_text("\n".join(lines) + "\n")
    return path


def _startup_study(log) -> list[str]:
    """Rows of the start-up study: the two end tensions of the improved deployment in
    its first :data:`STUDY_STARTUP_END_S` s (output at 20 Hz) for each mesh of
    :data:`STUDY_STARTUP_MESHES`.  Physically they differ by the tether's mass times its
    acceleration plus the momentum flux at the exit, micro-newtons here; a larger
    difference is discretisation error, which must shrink as the elements do."""
    lines = ["", f"## Start-up: end tensions of the first {STUDY_STARTUP_END_S:g} s (ANCF-ALE, improved, 20 Hz)",
             "", "Half the largest difference of the two end tensions after 1 s; the 10 m start tether is one winch "
             "element at the default 30 m element length.", "",
             "| element [m] | insert [m] | Gauss points | elements at the start | mean end tension [mN] | "
             "max \\|T_master − T_sub\\| / 2 [mN] |", "|---|---|---|---|---|---|"]
    with tempfile.TemporaryDirectory() as tmp:
        for elem, insert, gauss in STUDY_STARTUP_MESHES:
            print(f"study: start-up, {elem:g} m elements, {gauss} Gauss points", file=log, flush=True)
            sc = load_scenario("default", {"output": {"rate_hz": 20.0}, "tether": {
                "element_length_m": elem, "insert_length_m": insert, "gauss_points": gauss}})
            sc, _ = resolve_deployment(sc, Path(tmp) / "improved.csv")
            rec = []
            run(sc, end_time=STUDY_STARTUP_END_S,
                on_snapshot=lambda sn: rec.append((sn.t, sn.tension_master, sn.tension_subsatellite,
                                                   len(sn.axial_force))))
            t, t1, t2, n_el = (np.asarray(c, dtype=float) for c in zip(*rec))
            sel = t >= 1.0
            lines.append(f"| {elem:g} | {insert:g} | {gauss} | {int(n_el[0])} | "
                         f"{1e3 * np.mean(0.5 * (t1 + t2)[sel]):.3f} | "
                         f"{1e3 * 0.5 * np.max(np.abs(t1 - t2)[sel]):.3f} |")
    return lines


def _step_study(log) -> list[str]:
    """Rows of the time-step study: ``paper-5.2.1-optimal`` flown by ANCF-ALE to its end
    with each HHT step of :data:`STUDY_STEPS_S` (the step limiter of the snaps active
    throughout): which rebound numbers the default step has converged."""
    lines = ["", "## Rebound against the time step (`paper-5.2.1-optimal`, ANCF-ALE, full runs)", "",
             "| HHT step [s] | shortfall first 1000 s [m] | shortfall 7500–8500 s [m] | swing [deg] | "
             "slack→taut after the stop | wall [s] |", "|---|---|---|---|---|---|"]
    with tempfile.TemporaryDirectory() as tmp:
        base = load_scenario("paper-5.2.1-optimal")
        base, _ = resolve_deployment(base, Path(tmp) / "optimal.csv")
        for h in STUDY_STEPS_S:
            print(f"study: rebound with a {h:g} s step", file=log, flush=True)
            sc = dataclasses.replace(base, integrator=dataclasses.replace(base.integrator, step_s=h))
            t0 = time.perf_counter()
            r, mt, _, _ = _flown(sc, base.end_time_s)
            first, late = shortfalls(r["t"], r["deployed_length"], r["distance"], mt["deployment_end_s"])
            lines.append(f"| {h:g} | {fmt_quantity(first, '', 3)} | {fmt_quantity(late, '', 3)} | "
                         f"{mt['swing']['station_keeping_in_plane_amplitude_deg']:.2f} | "
                         f"{mt['slack']['station_keeping_slack_to_taut']} | {time.perf_counter() - t0:.0f} |")
    return lines


def _classical_points_study(log) -> list[str]:
    """Rows of the classical-GPM study: ``paper-5.2.1-optimal`` planned on one interval
    of N LG points (bounds at the points only), flown by ANCF-ALE and the dumbbell to
    10 000 s, and the improved objective on the same transcription flown by ANCF-ALE to
    :data:`STUDY_END_S`; each N scored against
    :data:`~tss_bringup.analysis.transients.PAPER_STATION_KEEPING`."""
    base = load_scenario("paper-5.2.1-optimal")
    end, w = base.end_time_s, orbital_rate(base.orbit.altitude_m)
    rows, scores = [], {}
    with tempfile.TemporaryDirectory() as tmp:
        sc = load_scenario("paper-5.2.2-improved", {"model": "ancf"})
        print("study: paper-5.2.2-improved, ANCF-ALE (the swing to beat)", file=log, flush=True)
        sc, _ = resolve_deployment(sc, Path(tmp) / "improved.csv")
        _, mt_imp, _, _ = _flown(sc, end)
        imp_amp = mt_imp["swing"]["station_keeping_in_plane_amplitude_deg"]
        for n in STUDY_CLASSICAL_POINTS:
            print(f"study: classical GPM, {n} points, optimal, ANCF-ALE and dumbbell", file=log, flush=True)
            sc = load_scenario("paper-5.2.1-optimal", {"planner": {"points_per_interval": n, "tolerance_m": 1e3}})
            try:
                sc, msg = resolve_deployment(sc, Path(tmp) / f"optimal-{n}.csv")
            except Exception as exc:  # a failed plan is a result of the study too
                rows.append((f"| {n} | plan failed: {exc} |" + " |" * 11, False))
                continue
            r, mt, _, _ = _flown(dataclasses.replace(sc, model="ancf"), end)
            _, mt_db, _, _ = _flown(dataclasses.replace(sc, model="dumbbell"), end)
            t, td = r["t"], mt["deployment_end_s"]
            first, late = shortfalls(t, r["deployed_length"], r["distance"], td)
            amp = mt["swing"]["station_keeping_in_plane_amplitude_deg"]
            calm = libration_from_distance(t, r["deployed_length"], r["in_plane_angle"], td, w)
            before = slack_before(mt, td)
            scores[n] = match_score((first, late, amp))
            print(f"study: classical GPM, {n} points, improved, ANCF-ALE", file=log, flush=True)
            sci = load_scenario("paper-5.2.1-optimal", {"planner": {
                "objective": "improved", "points_per_interval": n, "tolerance_m": 1e3}})
            sci, msgi = resolve_deployment(sci, Path(tmp) / f"improved-{n}.csv")
            _, mti, _, _ = _flown(dataclasses.replace(sci, model="ancf"), STUDY_END_S)
            before_i = slack_before(mti, mti["deployment_end_s"])
            smaller = imp_amp < SMALLER * amp
            rows.append((f"| {n} | {fmt_quantity(msg.final_state_error, '', 3)} | {min(msg.tension):.3f} / "
                            f"{max(msg.tension):.3f} | {before:.0f} | {mt['slack']['station_keeping_slack_to_taut']} | "
                            f"{fmt_quantity(first, '', 3)} | {fmt_quantity(late, '', 3)} | {amp:.2f} | "
                            f"{mt_db['swing']['station_keeping_in_plane_amplitude_deg']:.2f} | "
                            f"{math.degrees(np.ptp(calm)) / 2.0:.2f} | {'yes' if smaller else 'no'} | "
                            f"{scores[n]:.2f} | {min(msgi.tension):.3f} / {before_i:.0f} |", smaller))
    best = min(scores, key=scores.get) if scores else None
    held = sum(1 for _, smaller in rows if smaller)
    lines = ["", f"## Classical GPM: number of LG points (runs to {end:g} s)", "",
             "`paper-5.2.1-optimal` (one interval, tension bounds at the N points only, no refinement) with N "
             "changed. Flown T: the dumbbell tension of the flown (interpolated) profile; slack: samples with a "
             "slack element or zero end tension; shortfall: largest L − d; swing: half peak-to-peak of θ after "
             "the stop, ANCF-ALE and dumbbell; no bounce: the angular-momentum balance "
             "(`libration.libration_from_distance`) from the ANCF-ALE state at the stop driven by L(t) instead of the "
             f"measured distance; improved < optimal: the `paper-5.2.2-improved` ANCF-ALE swing ({imp_amp:.2f} deg) "
             f"is below {SMALLER:g} × this one; score: `match_score` against the paper's 28 m, 15 m and 1.83 deg (sum of "
             "squared log ratios); improved twin: the improved objective on the same transcription, its flown "
             f"T min and its slack before the stop (ANCF-ALE to {STUDY_END_S:g} s).", "",
             "| N | verified error [m] | flown T min / max [N] | slack before the stop [s] | slack→taut after the "
             "stop | shortfall first 1000 s [m] | shortfall 7500–8500 s [m] | swing ANCF-ALE [deg] | swing "
             "dumbbell [deg] | swing, no bounce [deg] | improved < optimal | score | improved twin: T min [N] / "
             "slack [s] |", "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    lines += [line for line, _ in rows]
    lines += ["", f"Best match: N = {best} (score {scores[best]:.2f}). The improved profile's swing is the "
              f"smaller at {held} of {len(rows)} N." if best is not None else "No plan succeeded."]
    return lines


def main(argv=None) -> int:
    """``./tss reproduce --calibration-study [--out DIR]`` (the ``./tss`` script sends any
    ``reproduce`` command line with ``--calibration-study`` here)."""
    root = Path(os.environ.get("TSS_ROOT", "."))
    ap = argparse.ArgumentParser(prog="tss reproduce --calibration-study", description=__doc__.split("\n")[0])
    ap.add_argument("--calibration-study", action="store_true", help="run this study (implied here)")
    ap.add_argument("--out", type=Path, default=root / "docs" / "reproduction",
                    help="directory of calibration-study.md (default docs/reproduction)")
    args = ap.parse_args(argv)
    print(f"study: {calibration_study(args.out)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
