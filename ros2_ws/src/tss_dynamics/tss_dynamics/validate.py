"""Convergence of the ANCF-ALE model in time step and in elements: ``python -m tss_dynamics.validate``.

Case: paper Sec. 5.1.2 (600 m constant length, theta0 = 9.7 deg).  Each table row is
one run; the error is measured against the finest run of its table:

* in time: ``--steps`` with 10 elements, started unstretched so that the axial
  oscillation (period ~3.6 s) carries the error; HHT-alpha is second order, so the
  errors of the subsatellite position and of its end tension fall about fourfold per
  halving of ``h``;
* in elements: ``--elements`` at ``h = 0.05 s``, pre-tensioned start; the error is the
  subsatellite position and the mean tension difference to the finest mesh.

Newton's tolerance is 1e-10 here so that it does not mask the discretisation error.

``--seconds`` sets the simulated time (default 500 s).
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from tss_common.scenario import load_scenario
from tss_dynamics.ancf import AncfModel

LENGTH_M = 600.0
NEWTON_TOLERANCE = 1e-10
"""Tight, so that the tables show discretisation error, not Newton's."""


def _scenario(step: float, elements: int, pretension: bool):
    el = LENGTH_M / elements
    return load_scenario("paper-5.1.2", {
        "integrator": {"step_s": step, "newton_tolerance": NEWTON_TOLERANCE},
        "initial": {"static_pretension": pretension},
        "tether": {"element_length_m": el, "insert_length_m": 1.5 * el,
                   "merge_length_m": min(1.0, 0.5 * el)}})


def run(step: float, elements: int, seconds: float, pretension: bool, sample_s: float = 10.0) -> dict:
    """One constant-length run.

    Returns
    -------
    dict
        ``position`` of the subsatellite at the end [m], ``tension`` at its end then [N],
        ``mean_tension`` over the samples (mean axial force of all elements) [N],
        ``wall`` [s], ``steps``.
    """
    model = AncfModel(_scenario(step, elements, pretension))
    tensions = []
    t0 = time.perf_counter()
    n = int(round(seconds / sample_s))
    for k in range(1, n + 1):
        model.advance(k * sample_s, 0.0)
        tensions.append(float(model.snapshot().axial_force.mean()))
    wall = time.perf_counter() - t0
    lay = model.layout
    return {"position": model.q[lay.sub:lay.sub + 3].copy(), "mean_tension": float(np.mean(tensions)),
            "tension": float(model.snapshot().tension_subsatellite), "wall": wall,
            "steps": model.steps}


def step_table(steps=(0.2, 0.1, 0.05, 0.025, 0.0125), elements: int = 10, seconds: float = 500.0):
    """Rows ``(h, |position error| [m], final tension [N], its error [N], wall [s])``
    against the run with the smallest step; unstretched start, so that the axial
    oscillation (period ~3.6 s) carries the time-discretisation error."""
    runs = {h: run(h, elements, seconds, pretension=False) for h in steps}
    ref = runs[min(steps)]
    return [(h, float(np.linalg.norm(r["position"] - ref["position"])), r["tension"],
             abs(r["tension"] - ref["tension"]), r["wall"]) for h, r in runs.items()]


def element_table(elements=(5, 10, 20, 40), step: float = 0.05, seconds: float = 500.0):
    """Rows ``(elements, |position error| [m], mean tension [N], tension error [N],
    wall [s])`` against the finest mesh."""
    runs = {ne: run(step, ne, seconds, pretension=True) for ne in elements}
    ref = runs[max(elements)]
    return [(ne, float(np.linalg.norm(r["position"] - ref["position"])), r["mean_tension"],
             abs(r["mean_tension"] - ref["mean_tension"]), r["wall"]) for ne, r in runs.items()]


def format_table(title: str, key: str, rows, tension: str = "T [N]") -> str:
    lines = [title, f"{key:>10} {'pos. err [m]':>14} {tension:>12} {'T err [N]':>11} {'wall [s]':>9}"]
    for k, e, t, te, w in rows:
        lines.append(f"{k:>10g} {e:14.3e} {t:12.6f} {te:11.2e} {w:9.2f}")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tss_dynamics.validate",
                                     description=__doc__.split("\n")[0])
    parser.add_argument("--seconds", type=float, default=500.0)
    parser.add_argument("--steps", type=float, nargs="+", default=[0.2, 0.1, 0.05, 0.025, 0.0125])
    parser.add_argument("--elements", type=int, nargs="+", default=[5, 10, 20, 40])
    args = parser.parse_args(argv)
    print(format_table(f"time step ({args.seconds:g} s, 10 elements, unstretched start)",
                       "h [s]", step_table(tuple(args.steps), 10, args.seconds), "final T [N]"))
    print(format_table(f"elements ({args.seconds:g} s, h = 0.05 s, pre-tensioned start)",
                       "elements", element_table(tuple(args.elements), 0.05, args.seconds),
                       "mean T [N]"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
