"""``./tss sweep SWEEP.yaml [--scheduler ADDRESS] [--workers N] [--out DIR]``: campaigns on Dask.

Expands a sweep file (:mod:`tss_bringup.sweep_spec`) into runs, and runs each one as a
task of ``dask.distributed`` (:func:`tss_bringup.sweep_task.run_task`): on a
``LocalCluster`` of ``--workers`` processes started here, or on an existing cluster
given by its scheduler address.  Under ``plan: nominal`` each grid point's plan is one
task of its own that the point's runs depend on.

Under ``DIR`` (default ``bags/sweep-<name>``):

- ``rows.jsonl``: the journal, one JSON row per finished run, flushed and synced as it
  arrives, so Ctrl-C or a killed driver keeps every finished row; a rerun of the same
  command skips the runs whose key (:attr:`~tss_bringup.sweep_spec.Task.key`) is in it;
- ``results.parquet`` and ``results.csv``: the table of this sweep's runs: parameters,
  the drawn keys' values as flown, the chosen metrics, status, error, wall time;
- ``series/KEY.npz``: theta(t), L(t), d(t), T(t) of each run (percentile bands);
- ``summary.md``: per grid point the run counts, the probability of each yes/no metric
  with its 95 % Wilson interval and the 5/50/95 % points of the others;
- ``plots/*.png`` (:mod:`tss_bringup.sweep_plots`), ``bags/`` when bags are kept.

A worker that dies mid-run loses only that run: the scheduler reruns it on another
worker once, and a run lost twice is recorded with status ``lost`` (rerun on resume).
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import os
import shutil
import signal
import sys
import time
from pathlib import Path

import numpy as np

from tss_bringup.sweep_spec import SweepError, Task, expand, load_sweep
from tss_bringup.sweep_task import metric_names, plan_task, run_task

DEFAULT_METRICS = ("rebound.detected", "rebound.max_shortfall_m", "rebound.amplitude_max_m",
                   "slack.count", "slack.total_duration_s", "slack.station_keeping_slack_to_taut",
                   "tension_n.master.overall.max", "tension_n.master.overall.min",
                   "swing.deployment_max_m", "swing.station_keeping_in_plane_amplitude_deg",
                   "final_length_m", "final_distance_m", "run.final_time")
"""Metrics kept in the table under ``metrics: default``."""
FINISHED = ("ok", "failed", "error")
"""Statuses a rerun skips; ``lost`` (worker died twice, or cancelled) runs again."""
ALLOWED_FAILURES = 1
"""Workers a run may take down with it before it is recorded ``lost`` (LocalCluster)."""
LOG = logging.getLogger("tss.sweep")


# ----------------------------------------------------------------------------- journal

class Journal:
    """The append-only row journal ``rows.jsonl`` and the series files of ``DIR``."""

    def __init__(self, out: Path):
        self.out = Path(out)
        self.path = self.out / "rows.jsonl"
        self.series_dir = self.out / "series"

    def load(self) -> dict:
        """Rows by key, the last record of a key winning; a torn last line is skipped."""
        rows = {}
        if self.path.is_file():
            for line in self.path.read_text().splitlines():
                try:
                    row = json.loads(line)
                except json.JSONDecodeError:
                    continue
                rows[row["key"]] = row
        return rows

    def append(self, row: dict, series: dict | None) -> None:
        """Write the series, then the row (flushed and fsynced: it survives a kill)."""
        if series is not None:
            self.series_dir.mkdir(parents=True, exist_ok=True)
            tmp = self.series_dir / f".{row['key']}.npz"
            with open(tmp, "wb") as f:
                np.savez(f, **series)
            os.replace(tmp, self.series_dir / f"{row['key']}.npz")
        with open(self.path, "a") as f:
            f.write(json.dumps(row, default=_json_default) + "\n")
            f.flush()
            os.fsync(f.fileno())

    def series(self, key: str) -> dict | None:
        p = self.series_dir / f"{key}.npz"
        if not p.is_file():
            return None
        with np.load(p) as z:
            return {k: z[k] for k in z.files}


def _json_default(x):
    if isinstance(x, (np.floating, np.integer, np.bool_)):
        return x.item()
    raise TypeError(f"not JSON serialisable: {type(x).__name__}")


def _row(task: Task, result: dict) -> dict:
    """The journal row of a task's result (without the series)."""
    row = {"key": task.key, "run": task.index, "point": task.point, "sample": task.sample,
           "params": task.params}
    row.update({k: v for k, v in result.items() if k != "series"})
    return row


# ----------------------------------------------------------------------------- table

def table_rows(spec, tasks: list, rows: dict, keep: list) -> list[dict]:
    """Flat table rows of this sweep's finished runs in run order."""
    out = []
    for t in tasks:
        r = rows.get(t.key)
        if r is None:
            continue
        flat = {"run": t.index, "point": t.point, "sample": t.sample, "key": t.key}
        flat.update(t.params)
        flat.update({f"{p} (flown)": v for p, v in r.get("applied", {}).items()})
        m = r.get("metrics", {})
        flat.update({name: m.get(name) for name in keep})
        flat.update({"status": r["status"], "error": r.get("error", ""), "wall_time_s": r.get("wall_time_s"),
                     "cpu_time_s": r.get("cpu_time_s"), "worker": r.get("worker", ""), "bag": r.get("bag", "")})
        out.append(flat)
    return out


def _column(values: list):
    import pyarrow as pa

    present = [v for v in values if v is not None]
    if present and all(isinstance(v, bool) for v in present):
        return pa.array(values, pa.bool_())
    if present and all(isinstance(v, int) and not isinstance(v, bool) for v in present):
        return pa.array(values, pa.int64())
    if present and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in present):
        return pa.array([None if v is None else float(v) for v in values], pa.float64())
    return pa.array([None if v is None else str(v) for v in values], pa.string())


def write_table(out: Path, flat: list[dict]) -> Path | None:
    """``results.parquet`` and ``results.csv`` of the flat rows (written atomically)."""
    import pyarrow as pa
    import pyarrow.csv as pacsv
    import pyarrow.parquet as pq

    if not flat:
        return None
    names = list(dict.fromkeys(k for r in flat for k in r))
    table = pa.table({n: _column([r.get(n) for r in flat]) for n in names})
    for name, writer in (("results.parquet", pq.write_table), ("results.csv", pacsv.write_csv)):
        tmp = out / f".{name}"
        writer(table, tmp)
        os.replace(tmp, out / name)
    return out / "results.parquet"


def wilson(k: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of the proportion ``k / n`` (SciPy's ``binomtest``)."""
    from scipy.stats import binomtest

    if n == 0:
        return math.nan, math.nan
    ci = binomtest(k, n).proportion_ci(confidence_level=confidence, method="wilson")
    return float(ci.low), float(ci.high)


def point_label(params: dict, spec) -> str:
    """Label of a grid point: its grid values (``all runs`` without a grid)."""
    grid = [p for a in spec.axes for p in a.paths]
    return ", ".join(f"{k}={params[k]}" for k in grid) or "all runs"


def summarise(spec, flat: list[dict], keep: list) -> str:
    """Markdown summary per grid point: counts, probabilities (Wilson 95 %), percentiles."""
    groups: dict = {}
    for r in flat:
        groups.setdefault(r["point"], []).append(r)
    lines = [f"# Sweep {spec.name}", "", spec.description, ""]
    for point, rs in sorted(groups.items()):
        label = point_label(rs[0], spec)
        counts = {s: sum(r["status"] == s for r in rs) for s in ("ok", "failed", "error", "lost")}
        lines += [f"## {label}", "", f"runs {len(rs)}: " + ", ".join(f"{k} {v}" for k, v in counts.items()), "",
                  "| metric | value |", "|---|---|"]
        done = [r for r in rs if r["status"] in ("ok", "failed")]
        for name in keep:
            vals = [r[name] for r in done if r.get(name) is not None]
            if not vals:
                continue
            if all(isinstance(v, bool) for v in vals):
                k, n = sum(vals), len(vals)
                lo, hi = wilson(k, n)
                lines.append(f"| P({name}) | {k}/{n} = {k / n:.2f} (95 % CI {lo:.2f}–{hi:.2f}) |")
            elif all(isinstance(v, (int, float)) for v in vals):
                q = np.percentile(np.asarray(vals, float), [5, 50, 95])
                lines.append(f"| {name} | median {q[1]:.4g} (5–95 %: {q[0]:.4g} – {q[2]:.4g}) |")
        lines.append("")
    return "\n".join(lines)


# ----------------------------------------------------------------------------- cluster

def open_client(scheduler: str | None, workers: int, timeout_s: float = 10.0):
    """A Dask client: on an existing scheduler, or on a LocalCluster of ``workers`` processes.

    Raises
    ------
    SweepError
        The scheduler cannot be reached (one sentence, before any work).
    """
    import dask
    from dask.distributed import Client, LocalCluster

    if scheduler:
        try:
            return Client(scheduler, timeout=f"{timeout_s}s")
        except Exception as exc:  # noqa: BLE001 - OSError, TimeoutError, ValueError on a bad address
            raise SweepError(f"cannot reach the Dask scheduler at {scheduler} ({type(exc).__name__}: "
                             f"{str(exc).splitlines()[0] if str(exc) else 'no answer'})") from None
    if workers < 1:
        raise SweepError(f"--workers must be at least 1, got {workers}")
    dask.config.set({"distributed.scheduler.allowed-failures": ALLOWED_FAILURES,
                     "distributed.worker.daemon": False})
    # The worker processes inherit an ignored SIGINT: Ctrl-C in the terminal reaches the
    # whole process group, and only this process should act on it (stop, keep the rows,
    # close the cluster); workers that also caught it would each print a traceback.
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=logging.ERROR)
    finally:
        signal.signal(signal.SIGINT, previous)
    return Client(cluster)


def close_client(client) -> None:
    cluster = client.cluster
    client.close()
    if cluster is not None:
        cluster.close()


# ----------------------------------------------------------------------------- running

def _submit(client, spec, tasks: list, bags: dict) -> dict:
    """Futures of the runs (and of the nominal plans they need), by future."""
    plans = {}
    futures = {}
    for t in tasks:
        plan = None
        if spec.plan == "nominal" and t.doc["deployment"]["kind"] == "plan":
            if t.nominal_key not in plans:
                plans[t.nominal_key] = client.submit(plan_task, t.doc, key=f"plan-{t.nominal_key}")
            plan = plans[t.nominal_key]
        f = client.submit(run_task, t.doc, t.draws, plan, bags.get(t.key), spec.series_points,
                          spec.window_s, key=f"run-{t.key}")
        futures[f] = t
    return futures


def _failed_result(exc: BaseException) -> dict:
    from distributed.scheduler import KilledWorker

    lost = isinstance(exc, KilledWorker)
    text = str(exc).splitlines()[0] if str(exc) else ""
    return {"status": "lost" if lost else "error", "metrics": {}, "applied": {}, "bag": "",
            "error": (f"the run took {ALLOWED_FAILURES + 1} workers down with it ({text})" if lost
                      else f"{type(exc).__name__}: {text}"),
            "wall_time_s": None, "cpu_time_s": None, "worker": ""}


def run_tasks(client, spec, tasks: list, journal: Journal, bags: dict | None = None,
              progress: bool = True) -> tuple[int, bool]:
    """Run the tasks, journaling each row as it comes; ``(rows written, interrupted)``."""
    from dask.distributed import as_completed
    from tqdm import tqdm

    if not tasks:
        return 0, False
    futures = _submit(client, spec, tasks, bags or {})
    counts = {"ok": 0, "failed": 0, "error": 0, "lost": 0}
    bar = tqdm(total=len(tasks), unit="run", desc=spec.name, disable=not progress, file=sys.stderr,
               dynamic_ncols=True, mininterval=0.5)
    written = 0
    try:
        for fut in as_completed(list(futures)):
            task = futures.pop(fut)
            try:
                result = fut.result()
            except Exception as exc:  # noqa: BLE001 - a plan failure, a lost worker: the row says so
                result = _failed_result(exc)
            series = result.pop("series", None)
            result.pop("traceback", None)
            journal.append(_row(task, result), series)
            written += 1
            counts[result["status"]] += 1
            bar.set_postfix({k: v for k, v in counts.items() if v}, refresh=False)
            bar.update(1)
    except KeyboardInterrupt:
        client.cancel(list(futures))
        return written, True
    finally:
        bar.close()
    return written, False


def _worst(spec, tasks: list, rows: dict) -> list:
    """The tasks of the N worst finished runs by the keep_bags metric."""
    kb = spec.keep_bags
    scored = [(rows[t.key]["metrics"].get(kb.by), t) for t in tasks
              if t.key in rows and rows[t.key]["status"] in ("ok", "failed")]
    scored = [(float(v), t) for v, t in scored if isinstance(v, (int, float))]
    scored.sort(key=lambda vt: vt[0], reverse=kb.order == "max")
    return [t for _, t in scored[:kb.worst]]


def run_sweep(spec, out: Path, client, progress: bool = True, retry_errors: bool = False) -> dict:
    """Run (or resume) a whole sweep on ``client`` and write its outputs under ``out``.

    Returns
    -------
    dict
        ``runs``, ``skipped``, ``written``, ``interrupted``, ``table`` (path or None),
        ``counts`` (rows per status) and ``summary`` (markdown).
    """
    tasks = expand(spec)
    keep = _metrics_to_keep(spec)
    out.mkdir(parents=True, exist_ok=True)
    (out / "sweep.yaml").write_text(spec.text)
    journal = Journal(out)
    rows = journal.load()
    skip = FINISHED if not retry_errors else ("ok", "failed")
    todo = [t for t in tasks if rows.get(t.key, {}).get("status") not in skip]
    bags = {}
    if spec.keep_bags.policy == "all":
        bags = {t.key: str(out / "bags" / f"run-{t.index:04d}-{t.key}") for t in todo}
        for b in bags.values():
            shutil.rmtree(b, ignore_errors=True)
    written, interrupted = run_tasks(client, spec, todo, journal, bags, progress)
    rows = journal.load()
    if spec.keep_bags.policy == "worst" and not interrupted:
        again = [t for t in _worst(spec, tasks, rows) if not rows[t.key].get("bag")]
        bags = {t.key: str(out / "bags" / f"worst-{t.index:04d}-{t.key}") for t in again}
        for b in bags.values():
            shutil.rmtree(b, ignore_errors=True)
        w, interrupted = run_tasks(client, spec, again, journal, bags, progress)
        written += w
        rows = journal.load()
    flat = table_rows(spec, tasks, rows, keep)
    table = write_table(out, flat)
    summary = summarise(spec, flat, keep)
    (out / "summary.md").write_text(summary + "\n")
    counts = {s: sum(r["status"] == s for r in flat) for s in ("ok", "failed", "error", "lost")}
    return {"runs": len(tasks), "skipped": len(tasks) - len(todo), "written": written,
            "interrupted": interrupted, "table": table, "counts": counts, "summary": summary,
            "rows": flat, "tasks": tasks, "journal": journal}


def _metrics_to_keep(spec) -> list:
    known = metric_names()
    if spec.metrics == "all":
        return known
    keep = list(DEFAULT_METRICS) if spec.metrics == "default" else list(spec.metrics)
    extra = [spec.keep_bags.by] if spec.keep_bags.policy == "worst" else []
    for name in keep + extra:
        if name not in known:
            raise SweepError(f"{spec.source.name}: unknown metric {name!r}; known: {', '.join(known)}")
    return keep + [m for m in extra if m not in keep]


# ----------------------------------------------------------------------------- CLI

def check(spec) -> tuple[list, list]:
    """Everything a sweep file can get wrong, before any cluster starts: ``(tasks, metrics)``."""
    tasks, keep = expand(spec), _metrics_to_keep(spec)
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
    ap = argparse.ArgumentParser(prog="tss sweep", description=__doc__.split("\n")[0])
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
        from tss_bringup.sweep_bench import main as bench_main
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
        from tss_bringup.sweep_plots import make_plots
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
