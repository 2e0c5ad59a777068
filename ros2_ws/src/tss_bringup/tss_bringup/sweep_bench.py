"""``./tss sweep --bench``: the same small sweep on 1 and on 2 local Dask workers.

Eight ANCF-ALE runs of the ``smoke`` scenario (10 m -> 100 m, 300 s) with the
subsatellite mass drawn +-20 %, on a LocalCluster of one worker, then of two.  Each
cluster is warmed first (modules imported, Numba kernels loaded from the cache by one
short run per worker), so the figures are the campaign's own: wall time from the first
submission to the last row, the mean wall time of one run inside its worker, the
speed-up ``T1 / T2`` and the parallel efficiency ``T1 / (2 T2)``.  From those it prints
what a 1000-run campaign of such runs costs on N workers at the measured efficiency,
with the per-run cost as measured and as the run's CPU time (its cost on a dedicated
core, which a machine shared with other jobs does not give).
"""

from __future__ import annotations

import json
import sys
import tempfile
import time
from pathlib import Path

from tss_bringup.sweep import close_client, open_client, run_sweep
from tss_bringup.sweep_spec import load_sweep
from tss_common.scenario import load_scenario
from tss_dynamics.runner import run

BENCH_SWEEP = """
name: bench
description: "./tss sweep --bench: 8 short ANCF-ALE runs, subsatellite mass +-20 %"
base: smoke
model: ancf
monte_carlo:
  seed: 1
  samples: 8
  parameters:
    subsatellite.mass_kg: {distribution: uniform, low: 0.8, high: 1.2, mode: factor}
metrics: [tension_n.master.overall.max, run.final_time]
"""


def _warm() -> float:
    """One 5 s ANCF run of ``smoke`` in this worker (imports, Numba cache); its wall time [s]."""
    t0 = time.perf_counter()
    run(load_scenario("smoke", {"model": "ancf"}), end_time=5.0)
    return time.perf_counter() - t0


def bench(workers: int, spec_path: Path, out: Path) -> dict:
    """The bench sweep on a fresh LocalCluster of ``workers`` processes."""
    t0 = time.perf_counter()
    client = open_client(None, workers)
    try:
        client.wait_for_workers(workers, timeout=300)
        client.run(_warm)
        startup = time.perf_counter() - t0
        t1 = time.perf_counter()
        res = run_sweep(load_sweep(spec_path), out, client)
        wall = time.perf_counter() - t1
    finally:
        close_client(client)
    ok = [r for r in res["rows"] if r["status"] == "ok"]
    if len(ok) != len(res["rows"]):
        raise RuntimeError(f"bench: {len(res['rows']) - len(ok)} run(s) did not finish ok")
    return {"workers": workers, "runs": len(ok), "startup_s": startup, "wall_s": wall,
            "run_mean_s": sum(r["wall_time_s"] for r in ok) / len(ok),
            "run_cpu_mean_s": sum(r["cpu_time_s"] for r in ok) / len(ok)}


def main(out: Path | None = None) -> int:
    with tempfile.TemporaryDirectory(prefix="tss-sweep-bench-") as tmp:
        tmp = Path(tmp)
        spec_path = tmp / "bench.yaml"
        spec_path.write_text(BENCH_SWEEP)
        results = [bench(n, spec_path, (out or tmp) / f"bench-{n}-workers") for n in (1, 2)]
    one, two = results
    speedup = one["wall_s"] / two["wall_s"]
    eff = speedup / 2.0
    for r in results:
        print(f"{r['workers']} worker(s): {r['runs']} runs in {r['wall_s']:.1f} s wall "
              f"({r['run_mean_s']:.2f} s wall, {r['run_cpu_mean_s']:.2f} s CPU per run inside a worker; "
              f"cluster start + warm-up {r['startup_s']:.1f} s)")
    print(f"speed-up 1 -> 2 workers: {speedup:.2f}x (parallel efficiency {100 * eff:.0f} %)")
    per_run = one["wall_s"] / one["runs"]
    cpu = one["run_cpu_mean_s"]
    for label, cost in (("as measured here", per_run), ("on dedicated cores (CPU time per run)", cpu)):
        est = ", ".join(f"{n} workers {1000 * cost / (n * eff) / 60:.1f} min" for n in (2, 8, 32, 128))
        print(f"1000 runs of this kind, {label}: {cost:.2f} s per run at {100 * eff:.0f} % efficiency: {est}")
    print(json.dumps({"results": results, "speedup": speedup, "efficiency": eff}), file=sys.stderr)
    return 0
