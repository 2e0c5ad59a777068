"""Campaigns on Dask, the engine of ``./tss sweep`` (command line: :mod:`tss_bringup.sweep_cli`).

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

import json
import logging
import os
import shutil
import signal
import sys
import uuid
from pathlib import Path

import numpy as np
from tqdm import tqdm

from tss_bringup.sweep_results import metrics_to_keep, summarise, table_rows, write_table
from tss_bringup.sweep_spec import SweepError, Task, expand
from tss_bringup.sweep_task import plan_task, run_task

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
    # Dask's nannies run in this process and set their workers' pre-spawn variables
    # (OMP_NUM_THREADS=1, OPENBLAS_NUM_THREADS=1, ...) in its own os.environ for good: a
    # BLAS loaded later here (SciPy's, by the planner) would then run single-threaded and
    # round differently, and every process started from here would inherit them.
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    environ = dict(os.environ)
    try:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=logging.ERROR)
    finally:
        signal.signal(signal.SIGINT, previous)
        restore_environ(environ)
    client = Client(cluster)
    client._tss_environ = environ  # a worker respawned after a crash sets them again
    return client


def restore_environ(environ: dict) -> None:
    """Make ``os.environ`` equal to ``environ`` again (what a nanny added or changed)."""
    for key in [k for k in os.environ if k not in environ]:
        del os.environ[key]
    os.environ.update(environ)


def close_client(client) -> None:
    cluster = client.cluster
    client.close()
    if cluster is not None:
        cluster.close()
    environ = getattr(client, "_tss_environ", None)
    if environ is not None:
        restore_environ(environ)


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
        # a fresh key per submission: the scheduler may still hold an earlier future of the
        # same run (the worst-run rerun with a bag follows its first run at once), and a
        # reused key would hand back that result, without the bag
        f = client.submit(run_task, t.doc, t.draws, plan, bags.get(t.key), spec.series_points,
                          spec.window_s, key=f"run-{t.key}-{uuid.uuid4().hex[:8]}")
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
    keep = metrics_to_keep(spec)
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


