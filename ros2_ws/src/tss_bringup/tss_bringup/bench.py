"""``./tss bench [--json] [--case NAME] [--model M] [--only dynamics|planner] | --pipeline | --scale``: benchmarks.

Runs the dynamics benchmarks (:mod:`tss_dynamics.bench`) and the planner benchmark
(:mod:`tss_planner.bench`) in turn, each in its own process so that one's JIT and
solver caches do not flatter the other, and passes ``--json`` / ``--case`` through.  ``--pipeline [--scenario NAME]`` compares the
core with ``simulate`` and ``mission`` instead (:mod:`tss_bringup.pipeline_bench`);
``--scale`` times a step against the elements (:mod:`tss_dynamics.scale`).
"""

import argparse
import subprocess
import sys

from tss_dynamics import scale


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if "--pipeline" in argv:
        from tss_bringup import pipeline_bench  # rclpy: the other cases run without it

        return pipeline_bench.main([a for a in argv if a != "--pipeline"])
    if "--scale" in argv:
        return scale.main([a for a in argv if a != "--scale"])
    ap = argparse.ArgumentParser(prog="tss bench", description=__doc__.split("\n")[0])
    ap.add_argument("--json", action="store_true", help="one JSON object per case")
    ap.add_argument("--case", help="run only this dynamics case")
    ap.add_argument("--only", choices=("dynamics", "planner"))
    ap.add_argument("--model", action="append", help="dynamics cases: run only this model (repeatable)")
    ap.add_argument("--scale", action="store_true",
                    help="wall per step for 20..640 elements and a 20 km tether (--sim-seconds T)")
    ap.add_argument("--pipeline", action="store_true",
                    help="core vs simulate vs mission on one scenario (--scenario NAME, --end-time T)")
    args = ap.parse_args(argv)
    code = 0
    suites = [("dynamics", "tss_dynamics.bench"), ("planner", "tss_planner.bench")]
    for name, module in suites:
        if args.only and args.only != name or (args.case and name == "planner"):
            continue
        cmd = [sys.executable, "-m", module] + (["--json"] if args.json else [])
        if args.case:
            cmd += ["--case", args.case]
        if name == "dynamics":
            for model in args.model or ():
                cmd += ["--model", model]
        code |= subprocess.call(cmd)
    return code


if __name__ == "__main__":
    sys.exit(main())
