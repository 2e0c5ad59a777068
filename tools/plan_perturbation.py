"""Spread of the ANCF-ALE deployment slack under round-off-sized changes of the plan.

The slack that ``paper-5.2.1-optimal`` gathers near the end of its deployment is a
sensitive quantity: two processes that solve the same plan may differ in its last digits
(before the planner pinned IPOPT's OpenBLAS to one thread, two threads gave a cost of
...392 instead of 1.1695613993218403), and that alone moves the slack time.  This tool solves the plan once, then flies it with every profile column
multiplied by ``1 + eps * N(0, 1)`` (seed 0: unperturbed) and prints, per run and as a
range, the slack time before 2000 s and between 2000 s and the stop at 3000 s, the
first slack sample after 2000 s (``tss_bringup.analysis.metrics`` slack intervals, 1 Hz
samples) and the share of the samples where the dumbbell flown with the same plan would
push at which the ANCF-ALE tether carries no tension.  ``tests/test_paper_claims.py`` asserts only what every member shares.

    ./tss shell -c "python tools/plan_perturbation.py --seeds 12 --eps 1e-12"
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from tss_bringup.analysis.bagdata import bag_metrics, load_bag
from tss_bringup.analysis.transients import no_tension_share, pushing_samples, slack_before
from tss_bringup.simulate import simulate
from tss_common.profile import ATTRIBUTES, read_profile_csv, write_profile_csv
from tss_common.scenario import load_scenario
from tss_planner.planner import plan


def perturb_csv(src: Path, dst: Path, eps: float, seed: int) -> None:
    """Copy a profile CSV with every column but time scaled by ``1 + eps N(0, 1)`` (drawn
    row by row), written with every digit so that the change survives."""
    profile = read_profile_csv(src)
    if seed:
        noise = np.random.default_rng(seed).standard_normal((len(profile), len(ATTRIBUTES) - 1))
        profile = dataclasses.replace(profile, **{
            a: getattr(profile, a) * (1.0 + eps * noise[:, j]) for j, a in enumerate(ATTRIBUTES[1:])})
    write_profile_csv(dst, profile, digits=17)


def fly(args) -> dict:
    """Fly one perturbed copy of the plan with ANCF-ALE; its slack figures."""
    scenario_name, csv, eps, seed, end, work = args
    profile = Path(work) / f"plan-{seed}.csv"
    perturb_csv(Path(csv), profile, eps, seed)
    sc = load_scenario(scenario_name)
    sc = dataclasses.replace(sc, deployment=dataclasses.replace(
        sc.deployment, kind="profile", profile_file=str(profile)))
    bag = Path(work) / f"bag-{seed}"
    summary = simulate(sc, bag, "ancf", end)
    ancf = load_bag(bag)
    m = bag_metrics(ancf)
    dumbbell_bag = Path(work) / f"bag-{seed}-dumbbell"
    summary_d = simulate(sc, dumbbell_bag, "dumbbell", end)
    dumbbell = load_bag(dumbbell_bag)
    late = [a for a, _ in m["slack"]["intervals"] if a >= 2000.0]
    return {"seed": seed, "eps": eps, "failure": summary["failure"] or summary_d["failure"],
            "slack_before_2000_s": slack_before(m, 2000.0),
            "slack_2000_3000_s": slack_before(m, 3000.0) - slack_before(m, 2000.0),
            "first_slack_after_2000_s": min(late) if late else None,
            "no_tension_where_pushing_pct": no_tension_where_pushing(ancf, dumbbell, m)}


def no_tension_where_pushing(ancf, dumbbell, m) -> float:
    """Per cent of the deployment samples where the dumbbell pushes at which the ANCF-ALE
    tether carries no tension (the paper-claims test's and the reproduction's figure)."""
    push = pushing_samples(ancf.t, dumbbell.series["tension_master"], m["deployment_end_s"])
    return 100.0 * no_tension_share(push, ancf.series["least_axial_force"])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenario", default="paper-5.2.1-optimal")
    ap.add_argument("--seeds", type=int, default=12, help="runs, seed 0 unperturbed")
    ap.add_argument("--eps", type=float, default=1e-12, help="relative perturbation")
    ap.add_argument("--end-time", type=float, default=3200.0, help="[s]")
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as work:
        result = plan(load_scenario(a.scenario))
        if not result.success:
            print(f"planner: {result.message}", file=sys.stderr)
            return 1
        csv = Path(work) / "plan.csv"
        write_profile_csv(csv, result)
        jobs = [(a.scenario, str(csv), a.eps, s, a.end_time, work) for s in range(a.seeds)]
        rows = []
        with ProcessPoolExecutor(a.workers) as pool:
            for row in pool.map(fly, jobs):
                print(json.dumps(row), flush=True)
                rows.append(row)
    for key in ("slack_before_2000_s", "slack_2000_3000_s", "first_slack_after_2000_s",
                "no_tension_where_pushing_pct"):
        vals = [r[key] for r in rows if r[key] is not None]
        if not vals:
            print(f"{key}: none in {len(rows)} runs (no slack after 2000 s before the end time)")
            continue
        print(f"{key}: {min(vals):.0f} .. {max(vals):.0f} (median {np.median(vals):.0f}) "
              f"over {len(vals)} runs, eps = {a.eps:g}")
    return 1 if any(r["failure"] for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
