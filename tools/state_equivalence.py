"""Same snapshots before and after a refactoring of the ANCF-ALE kernels.

Run the paper scenarios offline (``tss_dynamics.runner.run``, the graph's lockstep
sequence), keep every output snapshot (what the bags hold), and either save them
(``--save DIR``, from the code before the change; keep DIR outside the repository) or
compare them with saved ones (``--compare DIR``): per scenario the largest absolute and
relative difference of every snapshot field, and a non-zero exit when one exceeds
``--rtol`` (relative to the field's largest magnitude over the run).

    TSS_VENV=/work/main/.venv ./tss shell -c \
        "python tools/state_equivalence.py --save /tmp/ref"      # before
    ... --compare /tmp/ref                                        # after

Cases (name, scenario, end time [s]): see :data:`CASES`.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

CASES = (("smoke", "smoke", None),
         ("default-2000s", "default", 2000.0),
         ("paper-5.2.1-optimal-3500s", "paper-5.2.1-optimal", 3500.0),
         ("slack-abrupt-stop-3000s", "slack-abrupt-stop-1000m", 3000.0))


def run_case(scenario_name: str, end_time):
    """Snapshots of one offline run as a dict of stacked arrays (ragged ones per sample)."""
    from tss_common.scenario import load_scenario
    from tss_dynamics.runner import run

    scenario = load_scenario(scenario_name)
    law = None
    if scenario.deployment.kind == "plan":
        from tss_bringup.planning import make_law
        law = make_law(scenario)
    shots = []
    summary = run(scenario, on_snapshot=shots.append, end_time=end_time, law=law)
    if not summary.success:
        raise SystemExit(f"{scenario_name}: {summary.message}")
    out = {}
    for field in dataclasses.fields(shots[0]):
        values = [getattr(s, field.name) for s in shots]
        if isinstance(values[0], (int, float, np.floating, np.integer, bool)):
            out[field.name] = np.array(values, dtype=float)
        elif isinstance(values[0], np.ndarray) and values[0].dtype.kind in "fiu":
            for k, v in enumerate(values):
                out[f"{field.name}/{k}"] = np.asarray(v, dtype=float)
    return out, summary.wall_time_s


def prefix(ref: dict, new: dict) -> dict:
    """The part of ``ref`` covering the snapshots of the (shorter) run ``new``."""
    count = len(new["t"])
    out = {}
    for key, value in ref.items():
        name, _, index = key.partition("/")
        if index:
            if int(index) < count:
                out[key] = value
        else:
            out[key] = value[:count]
    return out


def compare(ref: dict, new: dict, rtol: float):
    """Largest absolute and relative (to the field's scale) difference per field."""
    worst = []
    if set(ref) != set(new):
        return [("keys differ", np.inf, np.inf)]
    fields = {}
    for key in ref:
        fields.setdefault(key.split("/")[0], []).append(key)
    for name, keys in sorted(fields.items()):
        dmax = 0.0
        scale = 0.0
        for key in keys:
            a, b = ref[key], new[key]
            if a.shape != b.shape:
                return [(f"{key}: shape {a.shape} != {b.shape}", np.inf, np.inf)]
            if a.size:
                dmax = max(dmax, float(np.max(np.abs(a - b))))
                scale = max(scale, float(np.max(np.abs(a))))
        worst.append((name, dmax, dmax / scale if scale > 0 else dmax))
    return worst


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--save", type=Path)
    g.add_argument("--compare", type=Path)
    p.add_argument("--rtol", type=float, default=1e-9)
    p.add_argument("--case", action="append", help="run only these case names")
    p.add_argument("--until", type=float, default=None,
                   help="--compare: end the runs at this time [s] and compare the saved "
                        "snapshots up to it (the runs are deterministic, so a shorter run "
                        "repeats the start of a longer one)")
    args = p.parse_args(argv)
    bad = False
    for name, scenario, end in CASES:
        if args.case and name not in args.case:
            continue
        t0 = time.perf_counter()
        data, wall = run_case(scenario, args.until if args.compare and args.until else end)
        if args.save:
            args.save.mkdir(parents=True, exist_ok=True)
            np.savez(args.save / f"{name}.npz", **data)
            print(f"{name}: saved {len(data)} arrays ({wall:.1f} s run, "
                  f"{time.perf_counter() - t0:.1f} s in all)", flush=True)
            continue
        ref = prefix(dict(np.load(args.compare / f"{name}.npz")), data)
        rows = compare(ref, data, args.rtol)
        top = max(rows, key=lambda r: r[2])
        print(f"{name}: largest relative difference {top[2]:.3g} ({top[0]}), run {wall:.1f} s")
        for field, dabs, drel in rows:
            flag = "  <-- over rtol" if drel > args.rtol else ""
            print(f"    {field:28s} abs {dabs:.3g}  rel {drel:.3g}{flag}")
            bad |= drel > args.rtol
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
