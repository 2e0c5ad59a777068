"""Fly user-like variants of ``slack-ramp-from-rest`` on ANCF-ALE at the default settings
and print whether each ran to its end (issue 12, deliverable 1: a slack run may stop only
when the physics leaves the model).

Run: ``./tss shell -c "python tools/slack_variants.py [CASE ...]"`` (all cases by
default; each prints one line when it ends, the 10 m case takes about 15 min).
"""

from __future__ import annotations

import sys
import time

from tss_common.scenario import load_scenario
from tss_dynamics.deployment import make_law
from tss_dynamics.models import make_model
from tss_dynamics.runner import run

RAMP_1000M = [[0.0, 0.0], [300.0, 0.2], [4800.0, 0.2], [5100.0, 0.0]]
CASES = {
    "undamped": ({"tether": {"damping_n_s": 0.0}}, 3500.0),
    "10m-elements": ({"tether": {"element_length_m": 10.0, "insert_length_m": 15.0}}, 3500.0),
    "stiff-E3e11": ({"tether": {"youngs_modulus_pa": 3.0e11}}, 3500.0),
    "ramp-0.4": ({"deployment": {"table": [[0.0, 0.0], [150.0, 0.4], [1350.0, 0.4],
                                           [1500.0, 0.0]]}}, 3500.0),
    "1000m": ({"deployment": {"table": RAMP_1000M}}, 5600.0),
    "tension-only-undamped": ({"tether": {"damping_n_s": 0.0, "material_law": "tension_only"}},
                              3500.0),
}
"""Case name: (overrides of ``slack-ramp-from-rest``, end time [s])."""


def fly(name: str) -> str:
    """One line: whether the case ran to its end, its slack events and its speed."""
    overrides, end = CASES[name]
    sc = load_scenario("slack-ramp-from-rest", {**overrides, "end_time_s": end})
    law = make_law(sc)
    model = make_model(sc, initial_velocity=float(law.velocity(0.0)),
                       initial_acceleration=float(law.acceleration(0.0)))
    t0 = time.perf_counter()
    s = run(sc, model=model, law=law)
    wall = time.perf_counter() - t0
    return (f"{name}: success={s.success} to t = {s.final_time:.1f} s, L = {s.final_length:.2f} m, "
            f"slack events {s.slack_events}, undamped steps {model.undamped_steps}, "
            f"rejected steps {model.rejected_steps}, {wall:.1f} s wall = {s.final_time / wall:.0f}x "
            f"real time{'; ' + s.message if s.message else ''}")


def main(argv: list[str]) -> int:
    names = argv or list(CASES)
    unknown = [n for n in names if n not in CASES]
    if unknown:
        print(f"unknown case(s) {unknown}; choose from {list(CASES)}", file=sys.stderr)
        return 2
    ok = True
    for name in names:
        line = fly(name)
        ok = ok and "success=True" in line
        print(line, flush=True)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
