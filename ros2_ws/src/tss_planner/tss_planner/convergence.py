"""Convergence table: ``python -m tss_planner.convergence [--out FILE]``.

The default scenario's deployment (physics.md §7) planned by the Gauss pseudospectral
planner, pass by pass and with the verified-error refinement alone, against the
independent Hermite–Simpson reference (:mod:`tss_planner.reference`) on refined
uniform grids.  Each row: cost, its distance to the finest reference, the largest
difference of L(t) from it (1 s samples), IPOPT's status, points and time.  Writes
the Markdown of ``docs/planner-convergence.md``; progress goes to stderr.  About 3 min.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

REFERENCE_GRIDS = (250, 500, 1000, 2000)
"""Hermite–Simpson cells of the reference rows; the last is the reference [-]."""
SWITCH_ROWS = 3
"""Planner rows with 0 .. SWITCH_ROWS - 1 refinement passes allowed."""


def _say(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


def rows_for(objective: str) -> tuple[list, float]:
    """Table rows of one objective and the reference cost."""
    from tss_planner import verify
    from tss_planner.planner import plan, resolve_scenario
    from tss_planner.problem import DeploymentProblem
    from tss_planner.reference import solve_reference
    from tss_planner.transcription import clear_solver_cache
    problem = DeploymentProblem.from_scenario(resolve_scenario("default"), objective=objective)
    t = np.arange(0.0, problem.duration_s + 0.5, 1.0)
    refs = []
    for m in REFERENCE_GRIDS:
        _say(f"[{objective}] Hermite-Simpson reference, {m} cells ...")
        cpu = time.process_time()
        ref = solve_reference(problem, m)
        cpu = time.process_time() - cpu
        err = verify.integrate(ref).final_state_error_m
        refs.append((m, ref, err, cpu))
    best = refs[-1][1]
    length = best.length(t)
    rows = []
    for m, ref, err, cpu in refs:
        rows.append((f"Hermite–Simpson, {m} uniform cells", ref.cost,
                     np.max(np.abs(ref.length(t) - length)), ref.status, f"{2 * m + 1}",
                     (np.nan, ref.solve_time_s, cpu), err))
    cases = [("GPM 8 x 12, verified-error refinement only (`refinement: error`)",
              {"mesh": {"refinement": "error"}})]
    if objective == "optimal":
        cases += [(f"GPM, switch-resolving, at most {k} refinement pass{'es' if k != 1 else ''}"
                   + (" (lg probe + arc mesh)" if k else ""),
                   {"mesh": {"max_refinements": k}}) for k in range(SWITCH_ROWS)]
        cases += [("GPM, switch-resolving, default (`max_refinements: 5`)", {})]
    else:
        cases += [("GPM 8 x 12 (default; no switches to resolve)", {})]
    for label, changes in cases:
        _say(f"[{objective}] {label} ...")
        clear_solver_cache()
        cpu = time.process_time()
        r = plan(problem.with_changes(**changes))
        cpu = time.process_time() - cpu
        gap = np.max(np.abs(r.profile.length - length)) if r.profile is not None else np.nan
        rows.append((label, r.cost, gap, " ".join(r.solver_statuses),
                     str(r.collocation_points),
                     (r.build_time_s, r.solve_time_s - r.build_time_s, cpu),
                     r.final_state_error_m))
    return rows, best.cost


def markdown(tables: dict) -> str:
    """The document: one table per objective."""
    out = ["# Planner convergence: cost against mesh",
           "",
           "Written by `python -m tss_planner.convergence --out docs/planner-convergence.md`",
           "(issue 17).  The default scenario (10 m -> 600 m in 3000 s, 0 <= T <= 0.4 N, 1 deg",
           "final band; physics.md §5, §7), each objective solved by the planner and by an",
           "independent transcription of the same problem: Hermite–Simpson direct",
           "collocation on a uniform grid (`tss_planner.reference`, IPOPT tol 1e-10, every",
           "plan verified by forward integration).  *Relative* is the cost's distance to the",
           "finest reference; *max |dL|* the largest difference of L(t) from it (1 s",
           "samples); *points* the collocation points of the last mesh (Hermite–Simpson:",
           "grid points and midpoints); *IPOPT status* that of every solve in order (the",
           "switch-resolving planner: an `lg` probe on the 8 x 12 mesh, whose arcs read at",
           "its LG points give the arc mesh with the switch times as variables, then the",
           "arc pass, which stops when its collocation residual is below 1 m); *build* and",
           "*solve* wall times of every NLP of the plan, from a cold solver cache; *CPU* the",
           "process time of the whole call (verification by integration included).  Wall",
           "times come from this project's shared 2-core machine, loaded by other jobs",
           "while this ran (wall about twice CPU): take them as upper bounds.",
           ""]
    for objective, (rows, ref_cost) in tables.items():
        out += [f"## `{objective}`", "",
                "| transcription | cost | relative | max \\|dL\\| [m] | IPOPT status | points "
                "| build [s] | solve [s] | CPU [s] | verified error [m] |",
                "|---|---|---|---|---|---|---|---|---|---|"]
        for label, cost, gap, status, points, (build, secs, cpu), err in rows:
            b = "–" if np.isnan(build) else f"{build:.2f}"
            out.append(f"| {label} | {cost:.7f} | {(cost - ref_cost) / ref_cost:+.2e} | "
                       f"{gap:.3f} | {status} | {points} | {b} | {secs:.2f} | {cpu:.2f} | "
                       f"{err:.1e} |")
        out.append("")
    return "\n".join(out)


def main(argv=None) -> int:
    """Compute the tables and print or write the Markdown."""
    ap = argparse.ArgumentParser(prog="python -m tss_planner.convergence",
                                 description=__doc__.split("\n")[0])
    ap.add_argument("--out", type=Path, help="write the Markdown here")
    args = ap.parse_args(argv)
    start = time.perf_counter()
    tables = {obj: rows_for(obj) for obj in ("optimal", "improved")}
    text = markdown(tables)
    if args.out:
        args.out.write_text(text + "\n")
        _say(f"wrote {args.out} in {time.perf_counter() - start:.0f} s")
    else:
        print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
