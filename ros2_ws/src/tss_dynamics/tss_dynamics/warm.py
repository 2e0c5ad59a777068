"""``python -m tss_dynamics.warm``: compile the Numba kernels into the cache, with progress.

Run by ``./tss setup`` (tools/setup.sh) once per kernel-source version
(:func:`tss_dynamics.jit.source_hash`), so that no later command spends its first
minute compiling in silence.  Each model path a mission can take is stepped a few
control periods (ANCF-ALE with point-mass and with rigid end bodies, the lumped
model), which makes Numba compile and cache every kernel those paths call.
"""

from __future__ import annotations

import sys
import time

from tss_common.scenario import load_scenario
from tss_dynamics.jit import cache_dir, is_cached, mark_cached
from tss_dynamics.models import make_model

PATHS = (
    ("ancf, point-mass bodies", "ancf", {}),
    ("ancf, rigid bodies", "ancf", {"master": {"rigid": True}, "subsatellite": {"rigid": True}}),
    ("lumped", "lumped", {}),
)
"""(label, model, scenario overrides of ``smoke``) of the paths compiled."""


def warm(stream=sys.stderr) -> float:
    """Compile (or load) every path of :data:`PATHS`; return the wall time [s]."""
    t_all = time.perf_counter()
    for label, model, overrides in PATHS:
        t0 = time.perf_counter()
        print(f"[numba] compiling the {label} kernels into {cache_dir()} ...", file=stream, flush=True)
        sc = load_scenario("smoke", overrides or None)
        m = make_model(sc, model, initial_velocity=0.72)
        for k in range(1, 4):
            m.advance(k * sc.winch.control_period_s, 0.72, -0.72 / 250.0)
        m.snapshot()
        print(f"[numba]   {label}: {time.perf_counter() - t0:.1f} s", file=stream, flush=True)
    mark_cached()
    return time.perf_counter() - t_all


def load_kernels(scenario, model: str) -> float:
    """Load the compiled kernels ``model`` flies ``scenario`` with (from the cache; about
    2 s in a fresh process) by building a throwaway model at rest and stepping it one
    control period and a snapshot; the wall time [s].

    The dynamics node calls it once it is wired, so that the loading overlaps discovery
    and the other nodes' start-up instead of following the first plan.  A scenario the
    model refuses raises here as it would in the real build."""
    t0 = time.perf_counter()
    m = make_model(scenario, model, initial_velocity=0.0)
    m.advance(m.t + scenario.winch.control_period_s, 0.0, 0.0)
    m.snapshot()
    return time.perf_counter() - t0


def main(argv=None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if "--if-needed" in args and is_cached():
        return 0
    print(f"[numba] kernels compiled and cached in {warm():.1f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
