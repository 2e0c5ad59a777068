"""Benchmark: ``python -m tss_planner.bench [--json] [--scenario NAME]``.

For the default scenario (physics.md §7 calibration: 10 m -> 600 m in 3000 s, 500 km)
and both objectives it reports the cost, IPOPT's status (of the last solve, and of
every pass), the build + solve time of a cold call (solvers built from scratch) and of
a warm call (solvers reused from the cache), the build part of the cold time, the CPU
time of the cold call (process time: on a loaded machine wall time overstates the
work), the verified final-state error and the §7 comparison figures.  Target (issue 17): cold build plus solve, every refinement pass
included, under 2 s at a verified error under 0.1 m; the exit code is 1 if a target is
missed.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

TARGET_TIME_S = 2.0
TARGET_ERROR_M = 0.1


def run(scenario: str = "default") -> list[dict]:
    """Plan both objectives cold and warm; one dict of figures per objective."""
    from tss_planner.planner import plan, resolve_scenario
    from tss_planner.transcription import clear_solver_cache
    sc = resolve_scenario(scenario)
    rows = []
    for objective in ("optimal", "improved"):
        clear_solver_cache()
        cpu = time.process_time()
        cold = plan(sc, objective=objective)
        cpu = time.process_time() - cpu
        warm = plan(sc, objective=objective)
        row = {"objective": objective, "success": cold.success,
               "cold_solve_time_s": cold.solve_time_s, "warm_solve_time_s": warm.solve_time_s,
               "cold_build_time_s": cold.build_time_s, "cold_plan_cpu_time_s": cpu,
               "verify_time_s": cold.verify_time_s,
               "final_state_error_m": cold.final_state_error_m, "cost": cold.cost,
               "solver_status": cold.solver_status, "solver_statuses": cold.solver_statuses,
               "switches": len(cold.mesh.switches) if cold.mesh else 0,
               "iterations": cold.iterations, "collocation_points": cold.collocation_points,
               "refinements": cold.refinements, **cold.metrics}
        row["meets_target"] = bool(cold.success and cold.solve_time_s < TARGET_TIME_S
                                   and cold.final_state_error_m < TARGET_ERROR_M)
        rows.append(row)
    return rows


def main(argv=None) -> int:
    """Run the benchmark and print it; exit code 1 if a target is missed."""
    ap = argparse.ArgumentParser(prog="python -m tss_planner.bench", description=__doc__.split("\n")[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--scenario", default="default")
    args = ap.parse_args(argv)
    rows = run(args.scenario)
    ok = all(r["meets_target"] for r in rows)
    if args.json:
        print(json.dumps({"scenario": args.scenario, "target_time_s": TARGET_TIME_S,
                          "target_error_m": TARGET_ERROR_M, "meets_target": ok, "runs": rows}))
    else:
        print(f"scenario {args.scenario}: target build+solve < {TARGET_TIME_S} s, "
              f"verified error < {TARGET_ERROR_M} m")
        for r in rows:
            print(f"  {r['objective']:9s} cost {r['cost']:.7g}  status {r['solver_status']}  "
                  f"cold {r['cold_solve_time_s']:.3f} s  warm {r['warm_solve_time_s']:.3f} s  "
                  f"error {r['final_state_error_m']:.2e} m  "
                  f"{'OK' if r['meets_target'] else 'MISSED'}")
            print(f"            cold: build {r['cold_build_time_s']:.3f} s + solve "
                  f"{r['cold_solve_time_s'] - r['cold_build_time_s']:.3f} s wall; whole plan "
                  f"call (verification included) {r['cold_plan_cpu_time_s']:.3f} s CPU")
            print(f"            {len(r['solver_statuses'])} solves "
                  f"({', '.join(r['solver_statuses'])}), {r['iterations']} iterations, "
                  f"{r['collocation_points']} points, {r['switches']} free switch breaks")
            if "peak_swing_m" in r:
                print(f"            swing {r['peak_swing_m']:.1f} m  angle "
                      f"{r['peak_angle_deg']:.1f} deg  v0 {r['start_velocity_m_s']:.2f} m/s  "
                      f"T {r['tension_min_n']:.4f}..{r['tension_max_n']:.4f} N  final "
                      f"{r['final_tension_n']:.4f} N  max|L''| {r['peak_acceleration_m_s2']:.2e}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
