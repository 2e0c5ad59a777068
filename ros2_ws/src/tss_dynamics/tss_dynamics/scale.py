"""``./tss bench --scale``: wall time per step against the number of elements.

The station-keeping case of :mod:`tss_dynamics.bench` (paper Sec. 5.1.2: constant
length, theta0 = 9.7 deg, h = 0.05 s, 30 m elements) at 20, 40, 80, 160, 320 and 640
elements and for a 20 km tether (667 elements of 30 m), each stepped
:data:`SIM_SECONDS` of simulation time after a warm-up.  The banded solve
(:mod:`tss_dynamics.banded`) makes a step cost linear in the elements, so the wall per
step per element is about constant down the table (the last column, relative to the
first row).  No ROS import.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

from tss_common.scenario import load_scenario
from tss_dynamics.bench import drive
from tss_dynamics.models import make_model

ELEMENT_LENGTH_M = 30.0
COUNTS = (20, 40, 80, 160, 320, 640)
LONG_TETHER_M = 20_000.0
SIM_SECONDS = 10.0
"""Simulated time of each timed run [s] (200 steps of 0.05 s)."""


def scale_case(length_m: float, sim_seconds: float = SIM_SECONDS) -> dict:
    """Time ``sim_seconds`` of station keeping of a ``length_m`` tether of 30 m elements.

    Returns
    -------
    dict
        ``length_m``, ``elements``, ``dof``, ``steps``, ``wall_s``, ``wall_per_step_s``,
        ``real_time_factor`` (simulated / wall).
    """
    sc = load_scenario("paper-5.1.2", {"integrator": {"step_s": 0.05},
                                        "tether": {"element_length_m": ELEMENT_LENGTH_M},
                                        "initial": {"length_m": float(length_m)}})
    period = sc.winch.control_period_s
    drive(make_model(sc, "ancf"), lambda t: 0.0, 2.0 * period, period)   # compile / warm up
    model = make_model(sc, "ancf")
    t0 = time.perf_counter()
    drive(model, lambda t: 0.0, sim_seconds, period)
    wall = time.perf_counter() - t0
    return {"length_m": float(length_m), "elements": model.layout.n_elements, "dof": model.dof,
            "steps": model.steps, "wall_s": wall, "wall_per_step_s": wall / model.steps,
            "real_time_factor": model.t / wall}


def scale(sim_seconds: float = SIM_SECONDS, counts=COUNTS, progress=None) -> list[dict]:
    """:func:`scale_case` for every count of :data:`COUNTS` and the 20 km tether."""
    lengths = [n * ELEMENT_LENGTH_M for n in counts] + [LONG_TETHER_M]
    rows = []
    for i, length in enumerate(lengths):
        if progress is not None:
            progress(f"[scale] {i + 1}/{len(lengths)}: {length:.0f} m ...")
        rows.append(scale_case(length, sim_seconds))
    base = rows[0]["wall_per_step_s"] / rows[0]["elements"]
    for r in rows:
        r["per_element_vs_first"] = r["wall_per_step_s"] / r["elements"] / base
    return rows


def table(rows: list[dict]) -> str:
    lines = [f"{'length [m]':>10s} {'elements':>8s} {'DOF':>6s} {'wall/step [ms]':>14s} "
             f"{'real time x':>11s} {'per element, x first':>20s}"]
    for r in rows:
        lines.append(f"{r['length_m']:10.0f} {r['elements']:8d} {r['dof']:6d} {1e3 * r['wall_per_step_s']:14.3f} "
                     f"{r['real_time_factor']:11.0f} {r['per_element_vs_first']:20.2f}")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="tss bench --scale", description=__doc__.split("\n")[0])
    ap.add_argument("--sim-seconds", type=float, default=SIM_SECONDS, help="simulated time per case [s]")
    ap.add_argument("--json", action="store_true", help="one JSON object per row")
    args = ap.parse_args(argv)
    rows = scale(args.sim_seconds, progress=lambda s: print(s, file=sys.stderr, flush=True))
    print("\n".join(json.dumps(r) for r in rows) if args.json else table(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
