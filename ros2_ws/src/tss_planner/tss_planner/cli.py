"""Command line planner: ``python -m tss_planner.cli --scenario NAME|FILE``.

Prints a summary of the verified plan (or one JSON object with ``--json``), writes
the profile CSV with ``--out FILE`` and a PNG plot next to it.  The exit code is 0 for
a successful plan, 1 when planning failed, 2 for unusable arguments.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from tss_planner.problem import OBJECTIVES


def build_parser() -> argparse.ArgumentParser:
    """Argument parser of the command line (see the module docstring)."""
    ap = argparse.ArgumentParser(
        prog="python -m tss_planner.cli",
        description="Plan a tether deployment profile with the Gauss pseudospectral method "
                    "and verify it on the dumbbell model.")
    ap.add_argument("--scenario", default="default",
                    help="shipped scenario name or YAML path (default: %(default)s)")
    ap.add_argument("--objective", choices=OBJECTIVES,
                    help="override the scenario's planner objective")
    ap.add_argument("--out", type=Path, help="write the profile CSV here (and a PNG beside it)")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--strict", action="store_true",
                    help="treat IPOPT's Solved_To_Acceptable_Level as a failure")
    return ap


def _human(result) -> str:
    s = result.summary()
    lines = [("OK  " if result.success else "FAIL ") + result.message,
             f"  objective            {s['objective']}",
             f"  cost                 {s['cost']}",
             f"  final-state error    {s['final_state_error_m']} m",
             f"  build + solve time   {s['solve_time_s']:.3f} s "
             f"(build {s['build_time_s']:.3f} s)",
             f"  IPOPT iterations     {s['iterations']} (status {result.solver_status}; "
             f"passes: {', '.join(result.solver_statuses) or 'none'})",
             f"  collocation points   {s['collocation_points']} in {result.intervals} intervals"
             f" ({result.refinements} refinements)"]
    m = result.metrics
    if m:
        lines += [f"  peak swing |L sin th| {m['peak_swing_m']:.1f} m",
                  f"  peak in-plane angle  {m['peak_angle_deg']:.1f} deg",
                  f"  start velocity       {m['start_velocity_m_s']:.3f} m/s",
                  f"  tension range        {m['tension_min_n']:.4g} .. {m['tension_max_n']:.4g} N"
                  f" (final {m['final_tension_n']:.4g} N)"]
    return "\n".join(lines)


def main(argv=None) -> int:
    """Run the command line; returns the exit code."""
    args = build_parser().parse_args(argv)
    from tss_planner.planner import plan, resolve_scenario
    try:
        scenario = resolve_scenario(args.scenario)
    except Exception as exc:  # missing file, bad YAML, invalid settings
        msg = f"Cannot load scenario {args.scenario!r}: {exc}"
        if args.json:
            print(json.dumps({"success": False, "message": msg, "objective": args.objective,
                              "cost": None, "final_state_error_m": None, "solve_time_s": None,
                              "build_time_s": None,
                              "iterations": 0, "collocation_points": 0,
                              "solver_status": "invalid_input", "solver_statuses": [],
                              "start_time_s": 0.0}))
        else:
            print(msg, file=sys.stderr)
        return 2
    extra = {"strict": True} if args.strict else {}
    result = plan(scenario, objective=args.objective, **extra)
    written = []
    if args.out is not None and result.profile is not None and result.success:
        from tss_common.profile import write_profile_csv
        from tss_planner.plot import plot_profile
        written.append(write_profile_csv(args.out, result))
        written.append(plot_profile(result, args.out.with_suffix(".png")))
    if args.json:
        print(json.dumps(result.summary()))
    else:
        print(_human(result))
        for path in written:
            print(f"  wrote {path}")
        if args.out is not None and not written:
            print(f"  nothing written to {args.out}: the plan failed")
    return 0 if result.success else 1


if __name__ == "__main__":
    sys.exit(main())
