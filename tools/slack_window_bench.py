"""Time the hardest slack window of the ANCF-ALE abrupt-stop case (issue 12, physics.md §4).

``python tools/slack_window_bench.py [--step-scale 0.5] [--cache FILE] [--json]``

Flies ``slack-abrupt-stop-1000m`` with the ANCF-ALE model to ``--t-cache`` (2600 s, the
state physics.md §4 quotes its figures from) once and pickles the model under
``.cache/`` (reused on later runs; the file is keyed by the step), then from that state:

* flies to ``--t0`` (2680 s, just after the winch stop) untimed,
* times ``--t0`` to ``--t1`` (2680-2900 s: the whole tether slack, then tightening),
  with the steps, Newton iterations, Jacobians, rejected steps, failed solves, wall
  and CPU seconds of that window,
* flies on to ``--t-end`` (2925 s) untimed so that the first snap peak is in the record,

sampling the state every control period, and prints the slack metrics of the record
2600-2925 s by the project's own :func:`tss_bringup.analysis.slack_metrics.snap_metrics`
(largest shortfall ``L - d``, first slack episode, slack time, first snap peak).
``--step-scale 0.5`` runs the scenario with the step halved (the accuracy spread).
The state is sampled at the control period (0.1 s), not at a bag's 1 Hz, so the snap
peak differs from figures taken from bags (it is compared between runs of this tool only).
Compilation is excluded: the kernels are warmed (and compiled if needed) before the clock
starts.  The cache holds the pickled model of whichever code flew it first: delete it
after a change of the physics before ``--t-cache``, or pass ``--cache`` to compare two
trees from one state.  Run with the environment of ``./tss shell``:
``TSS_VENV=/work/main/.venv ./tss shell -c "python tools/slack_window_bench.py"``.
"""

from __future__ import annotations

import argparse
import json
import os
import pickle
import sys
import time
from pathlib import Path

import numpy as np

from tss_bringup.analysis.metrics import detect_deployment_end
from tss_bringup.analysis.slack_metrics import LABELS, snap_metrics
from tss_common.scenario import load_scenario
from tss_dynamics.bench import drive
from tss_dynamics.deployment import make_law
from tss_dynamics.interface import SolverFailure
from tss_dynamics.models import make_model

SCENARIO = "slack-abrupt-stop-1000m"
KEYS = ("shortfall_first_m", "first_slack_s", "slack_time_s", "first_snap_peak_n")


def scenario(step_scale: float):
    """The bench scenario with its step scaled by ``step_scale`` and its velocity law."""
    sc = load_scenario(SCENARIO)
    if step_scale != 1.0:
        sc = load_scenario(SCENARIO, {"integrator": {"step_s": sc.integrator.step_s * step_scale}})
    return sc, make_law(sc).velocity


def cached_model(sc, law, t_cache: float, cache: Path):
    """The ANCF-ALE model at ``t_cache`` [s], flown once and pickled to ``cache``."""
    if cache.exists():
        with cache.open("rb") as fh:
            return pickle.load(fh)
    model = make_model(sc, "ancf", initial_velocity=float(law(0.0)))
    t0 = time.perf_counter()
    drive(model, law, t_cache, sc.winch.control_period_s)
    print(f"flew to {t_cache:.0f} s in {time.perf_counter() - t0:.1f} s; cached in {cache}",
          file=sys.stderr, flush=True)
    cache.parent.mkdir(parents=True, exist_ok=True)
    tmp = cache.with_suffix(".tmp")
    with tmp.open("wb") as fh:
        pickle.dump(model, fh)
    tmp.replace(cache)
    return model


def fly(model, law, t_end: float, period: float, rec: list) -> None:
    """Advance ``model`` one control period [s] at a time to ``t_end`` [s] (as
    :func:`tss_dynamics.bench.drive`), appending a snapshot to ``rec`` after each."""
    while model.t < t_end - 1e-9:
        k = round(model.t / period)
        t0, t1 = k * period, min((k + 1) * period, t_end)
        if t1 <= model.t + 1e-9:
            t1 = min(t1 + period, t_end)
        v0 = float(law(t0))
        model.advance(t1, v0, (float(law(t1)) - v0) / (t1 - t0))
        rec.append(model.snapshot())


def count_failures(model) -> list:
    """Count the step controller's halvings (failed solves and rejected steps) in a list."""
    n = [0]
    failed = model._control.failed

    def counted(h):
        n[0] += 1
        return failed(h)
    model._control.failed = counted
    return n


def counters(model, failures: list) -> np.ndarray:
    return np.array([model.steps, model.newton_iterations, model.jacobian_evaluations,
                     model.rejected_steps, failures[0]], dtype=float)


def run(args) -> dict:
    sc, law = scenario(args.step_scale)
    period = sc.winch.control_period_s
    cache = Path(args.cache
                 or f".cache/slack_window/ancf_{sc.integrator.step_s:g}s_{args.t_cache:g}.pkl")
    model = cached_model(sc, law, args.t_cache, cache)
    warm = pickle.loads(pickle.dumps(model))      # compile / load the kernels off the clock
    tw = time.perf_counter()
    fly(warm, law, warm.t + 1.0, period, [])
    warmup = time.perf_counter() - tw
    rec = [model.snapshot()]
    fly(model, law, args.t0, period, rec)
    failures = count_failures(model)
    c0 = counters(model, failures)
    w0, p0 = time.perf_counter(), time.process_time()
    fly(model, law, args.t1, period, rec)
    wall, cpu = time.perf_counter() - w0, time.process_time() - p0
    c1 = counters(model, failures) - c0
    fly(model, law, args.t_end, period, rec)
    grid = np.arange(0.0, sc.end_time_s, period)
    t_stop = detect_deployment_end(grid, np.array([law(t) for t in grid]))
    metrics = snap_metrics([s.t for s in rec], [s.deployed_length for s in rec],
                           [s.distance for s in rec], [s.in_plane_angle for s in rec],
                           [s.tension_master for s in rec], [s.tension_subsatellite for s in rec],
                           [s.slack_elements for s in rec], t_stop)
    return {"step_s": sc.integrator.step_s, "window_s": [args.t0, args.t1],
            "wall_seconds": wall, "cpu_seconds": cpu,
            "real_time_factor": (args.t1 - args.t0) / wall,
            "steps": int(c1[0]), "newton_iterations": int(c1[1]), "jacobians": int(c1[2]),
            "rejected_steps": int(c1[3]),
            "failed_solves": int(c1[4] - c1[3]), "warmup_seconds": warmup, "t_stop_s": t_stop,
            "load_average": os.getloadavg(), "cache": str(cache),
            "metrics": {k: metrics[k] for k in KEYS}}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--step-scale", type=float, default=1.0, help="scale of integrator.step_s")
    p.add_argument("--t-cache", type=float, default=2600.0, help="cached start state [s]")
    p.add_argument("--t0", type=float, default=2680.0, help="timed window start [s]")
    p.add_argument("--t1", type=float, default=2900.0, help="timed window end [s]")
    p.add_argument("--t-end", type=float, default=2925.0, help="end of the metrics record [s]")
    p.add_argument("--cache", default=None, help="pickle of the model at --t-cache")
    p.add_argument("--json", action="store_true", help="one JSON object")
    args = p.parse_args(argv)
    if not args.t_cache <= args.t0 < args.t1 <= args.t_end:
        p.error("need --t-cache <= --t0 < --t1 <= --t-end")
    try:
        res = run(args)
    except SolverFailure as exc:
        print(f"slack window bench failed: {exc}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(res))
        return 0
    print(f"{SCENARIO} [ancf], h = {res['step_s']:g} s, window {args.t0:g}-{args.t1:g} s: "
          f"{res['wall_seconds']:.2f} s wall ({res['cpu_seconds']:.2f} s CPU) = "
          f"{res['real_time_factor']:.1f}x real time; {res['steps']} steps, "
          f"{res['newton_iterations']} Newton iterations, {res['jacobians']} Jacobians, "
          f"{res['rejected_steps']} rejected steps, {res['failed_solves']} failed Newton solves "
          f"(load {res['load_average'][0]:.2f}, warm-up {res['warmup_seconds']:.1f} s excluded)")
    for k in KEYS:
        print(f"  {LABELS[k]}: {res['metrics'][k]:.6g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
