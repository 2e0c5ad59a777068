"""``python -m tss_dynamics.warm``: compile the Numba kernels into the cache, with progress.

Run by ``./tss setup`` (tools/setup.sh) once per kernel-source version
(:func:`tss_dynamics.jit.source_hash`), so that no later command spends its first
minute compiling in silence.  Each model path a mission can take is stepped a few
control periods (ANCF-ALE with point-mass and with rigid end bodies, the lumped
model), through a node insertion, with the runner's watch on, which makes
Numba compile and cache every kernel those paths call.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from tss_common.scenario import load_scenario
from tss_dynamics import cdr
from tss_dynamics.jit import cache_dir, is_cached, mark_cached
from tss_dynamics.models import make_model

PATHS = (
    ("ancf, point-mass bodies", "ancf", {}),
    ("ancf, rigid bodies", "ancf", {"master": {"rigid": True}, "subsatellite": {"rigid": True}}),
    ("lumped", "lumped", {}),
)
"""(label, model, scenario overrides of ``smoke``) of the paths compiled."""
WARM_SPEED_M_S = 0.72
"""Pay-out speed of the warm-up flights [m/s]."""
WARM_PERIOD_LIMIT = 20_000
"""Most control periods a warm-up flight spends waiting for a node insertion."""


def fly_to_first_insertion(model, period: float, velocity: float) -> None:
    """Advance ``model`` one control period of ``period`` [s] at a time at the constant
    winch ``velocity`` [m/s] until it inserts a node, at most :data:`WARM_PERIOD_LIMIT`
    periods."""
    start = model.insertions
    for _ in range(WARM_PERIOD_LIMIT):
        model.advance((round(model.t / period) + 1) * period, velocity, 0.0)
        if model.insertions != start:
            return


def encode_poses(model) -> None:
    """A snapshot of ``model`` with its node poses encoded as the output messages encode
    them (:func:`tss_dynamics.cdr.tangent_quaternions`, a kernel of its own)."""
    cdr.tangent_quaternions(np.asarray(model.snapshot().node_positions, dtype=float))


def warm_path(scenario, model_name: str):
    """Fly ``scenario`` with ``model_name`` through every kernel a mission, ``simulate``
    and the bench call: stepping with the runner's watch (:meth:`watch`, when the model
    keeps one), a pay-out to the first node insertion, a snapshot with its node poses
    encoded (:func:`encode_poses`) and a probe; the model flown.  (A retrieval's first
    merge still compiles its kernel, about a second, in the run that meets it.)"""
    m = make_model(scenario, model_name, initial_velocity=WARM_SPEED_M_S)
    if callable(getattr(m, "watch", None)):
        m.watch()
    fly_to_first_insertion(m, scenario.winch.control_period_s, WARM_SPEED_M_S)
    encode_poses(m)
    if callable(getattr(m, "probe", None)):
        m.probe()
    return m


def warm(stream=sys.stderr) -> float:
    """Compile (or load) every path of :data:`PATHS`; return the wall time [s]."""
    t_all = time.perf_counter()
    for label, model, overrides in PATHS:
        t0 = time.perf_counter()
        print(f"[numba] compiling the {label} kernels into {cache_dir()} ...", file=stream, flush=True)
        warm_path(load_scenario("smoke", overrides or None), model)
        print(f"[numba]   {label}: {time.perf_counter() - t0:.1f} s", file=stream, flush=True)
    mark_cached()
    return time.perf_counter() - t_all


def load_kernels(scenario, model: str) -> float:
    """Load the compiled kernels ``model`` flies ``scenario`` with (from the cache; about
    2 s in a fresh process) by building a throwaway model at rest and stepping it one
    control period and a snapshot, whose node poses it encodes; the wall time [s].

    The dynamics node calls it once it is wired, so that the loading overlaps discovery
    and the other nodes' start-up instead of following the first plan.  A scenario the
    model refuses raises here as it would in the real build."""
    t0 = time.perf_counter()
    m = make_model(scenario, model, initial_velocity=0.0)
    m.advance(m.t + scenario.winch.control_period_s, 0.0, 0.0)
    encode_poses(m)
    return time.perf_counter() - t0


def main(argv=None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if "--if-needed" in args and is_cached():
        return 0
    print(f"[numba] kernels compiled and cached in {warm():.1f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
