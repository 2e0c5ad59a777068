"""``./tss sweep SWEEP.yaml [--scheduler ADDRESS] [--workers N] [--out DIR]`` and
``./tss sweep --bench``: the command line of :mod:`tss_bringup.sweep`."""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

from tss_bringup.sweep import close_client, open_client, run_sweep
from tss_bringup.sweep_bench import main as bench_main
from tss_bringup.sweep_results import metrics_to_keep
from tss_bringup.sweep_spec import SweepError, expand, load_sweep


def check(spec) -> tuple[list, list]:
    """Everything a sweep file can get wrong, before any cluster starts: ``(tasks, metrics)``."""
    tasks, keep = expand(spec), metrics_to_keep(spec)
    params = [p for a in spec.axes for p in a.paths] + [p.path for p in spec.parameters]
    need = {"line": ("x", "metric"), "heatmap": ("x", "y", "metric"), "probability": ("metric",)}
    for i, p in enumerate(spec.plots):
        for field in need[p["kind"]]:
            if field not in p:
                raise SweepError(f"{spec.source.name}: plots[{i}] ({p['kind']}) needs {field}")
        for field in ("x", "y", "by"):
            if p.get(field) is not None and p[field] not in params:
                raise SweepError(f"{spec.source.name}: plots[{i}].{field} {p[field]!r} is not a grid axis or "
                                 f"Monte Carlo parameter of the sweep")
        if p["metric"] not in keep:
            raise SweepError(f"{spec.source.name}: plots[{i}].metric {p['metric']!r} is not among the "
                             "metrics kept (metrics:)")
    return tasks, keep


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="tss sweep", description="Parameter sweeps and Monte Carlo campaigns on Dask.")
    ap.add_argument("sweep", nargs="?", type=Path, help="sweep file (see sweeps/README.md)")
    ap.add_argument("--scheduler", help="address of a running Dask scheduler, e.g. tcp://host:8786 "
                                        "(default: a LocalCluster started here)")
    ap.add_argument("--workers", type=int, default=max(1, (os.cpu_count() or 2)),
                    help="worker processes of the LocalCluster (default: the CPU count)")
    ap.add_argument("--out", type=Path, help="output directory (default bags/sweep-<name>)")
    ap.add_argument("--connect-timeout", type=float, default=10.0,
                    help="seconds to wait for the --scheduler before giving up (default 10)")
    ap.add_argument("--samples", type=int, help="Monte Carlo samples instead of the file's (the first N "
                                                "draws of the same streams)")
    ap.add_argument("--retry-errors", action="store_true", help="rerun rows recorded with status error")
    ap.add_argument("--no-plots", action="store_true", help="write the table only")
    ap.add_argument("--bench", action="store_true", help="time a small sweep on 1 and 2 local workers")
    args = ap.parse_args(argv)
    if args.bench:
        return bench_main(args.out)
    if args.sweep is None:
        ap.error("give a sweep file (or --bench)")
    try:
        spec = load_sweep(args.sweep)
        if args.samples is not None:
            if not spec.parameters or args.samples < 1:
                raise SweepError(f"--samples {args.samples}: needs a positive count and a sweep with "
                                 "Monte Carlo parameters")
            spec.samples = args.samples
        tasks, _ = check(spec)
        client = open_client(args.scheduler, args.workers, args.connect_timeout)
    except SweepError as exc:
        print(f"tss sweep: {exc}", file=sys.stderr)
        return 2
    out = args.out or Path(os.environ.get("TSS_ROOT", ".")) / "bags" / f"sweep-{spec.name}"
    where = args.scheduler or f"a LocalCluster of {args.workers} worker(s)"
    print(f"sweep {spec.name}: {len(tasks)} runs on {where}, output {out}", file=sys.stderr)
    t0 = time.perf_counter()
    try:
        res = run_sweep(spec, out, client, retry_errors=args.retry_errors)
    except KeyboardInterrupt:  # outside the run loop (submission, table): the journal is whole
        print(f"tss sweep: interrupted; every finished row is in {out}: rerun the same command to resume",
              file=sys.stderr)
        return 130
    finally:
        close_client(client)
    if not args.no_plots and res["rows"]:
        from tss_bringup.sweep_plots import make_plots  # matplotlib and rclpy: --no-plots runs without
        for path in make_plots(spec, res["rows"], res["tasks"], res["journal"], out / "plots"):
            print(f"plot: {path}", file=sys.stderr)
    print(res["summary"])
    c = res["counts"]
    print(f"{res['skipped']} run(s) already done, {res['written']} written in {time.perf_counter() - t0:.1f} s; "
          f"table {res['table']}; ok {c['ok']}, failed {c['failed']}, error {c['error']}, lost {c['lost']}",
          file=sys.stderr)
    if res["interrupted"]:
        print(f"tss sweep: interrupted; every finished row is in {out}: rerun the same command to resume",
              file=sys.stderr)
        return 130
    return 0 if c["error"] == 0 and c["lost"] == 0 and c["failed"] == 0 else 1



if __name__ == "__main__":
    sys.exit(main())
