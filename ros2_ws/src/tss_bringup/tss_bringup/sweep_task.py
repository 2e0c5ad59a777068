"""What a Dask worker runs for ``./tss sweep``: one plan, or one offline simulation.

Both functions take and return plain data (dicts, strings, arrays), so they travel to
any worker that has this repository installed (``./tss shell``, see README "Sweeps").
A run never raises: whatever goes wrong becomes its row's ``status`` and ``error``, so
one bad run cannot stop a campaign.

The metrics are those of ``./tss report``: :func:`tss_bringup.analysis.metrics.compute_metrics`
of the same tether-state series, with the deployment end from the plan when there is
one (:func:`tss_bringup.analysis.bagdata.bag_metrics`); with a bag kept, they are read back from
the bag by ``report`` itself.
"""

from __future__ import annotations

import math
import os
import socket
import tempfile
import time
import traceback
from pathlib import Path

import numpy as np

from tss_bringup.analysis import metrics
from tss_bringup.sweep_spec import NULL_NOMINALS, apply_draws, get_path
from tss_common.scenario import scenario_from_dict
from tss_dynamics.analytic import initial_separation_rate

SERIES = ("t", "in_plane_angle", "deployed_length", "distance", "tension_master")
"""Time series a run returns for the percentile bands (TetherState fields, SI units)."""

def flatten(d: dict, prefix: str = "") -> dict:
    """Scalar entries of a nested metrics dict by dotted name (lists are left out)."""
    out = {}
    for k, v in d.items():
        name = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten(v, name + "."))
        elif v is None or isinstance(v, (bool, int, float, str)):
            out[name] = v
    return out


def metric_names() -> list[str]:
    """Every metric name a run can report, from :func:`compute_metrics` itself."""
    t = np.array([0.0, 1.0, 2.0])
    m = flatten(metrics.compute_metrics(t, t + 1, t * 0, t + 1, t * 0, t * 0 + 1, t * 0 + 1, t * 0))
    return sorted(set(m) | set(_run_fields(None)))


_RUN_FIELDS = ("final_time", "peak_tension", "slack_events", "steps", "rejected_commands")


def _run_fields(summary: dict | None) -> dict:
    """``run.*`` figures of a :class:`~tss_dynamics.runner.RunSummary` as a dict."""
    if summary is None:
        return {f"run.{n}": None for n in _RUN_FIELDS}
    out = {f"run.{n}": summary.get(n) for n in _RUN_FIELDS}
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in out.items()}


def plan_task(doc: dict) -> str:
    """Solve the plan of a scenario document once; the profile CSV as text.

    Raises
    ------
    tss_bringup.planning.PlanFailed
        The planner found no verified profile (every run of the grid point fails).
    """
    from tss_bringup.planning import resolve_deployment  # rclpy: the sweep client imports this module

    with tempfile.TemporaryDirectory(prefix="tss-sweep-plan-") as tmp:
        csv = Path(tmp) / "plan.csv"
        resolve_deployment(scenario_from_dict(doc), csv)
        return csv.read_text()


def _resample(rec: dict, end_time: float, n: int) -> dict:
    """The series on ``n`` points over ``[0, end_time]``; NaN past the last sample."""
    grid = np.linspace(0.0, end_time, n)
    t = np.asarray(rec["t"], dtype=float)
    out = {"t": grid}
    for k in SERIES[1:]:
        x = np.asarray(rec[k], dtype=float)
        y = np.interp(grid, t, x) if t.size else np.full(n, np.nan)
        y[grid > (t[-1] if t.size else -1.0) + 1e-9] = np.nan
        out[k] = y
    return out


def _fly(scenario, bag: Path | None, workdir: Path, window_s: float) -> tuple:
    """Run the scenario: ``(summary dict, series dict, metrics dict or None)``."""
    # these bring rclpy (tss_common.ros): the sweep client imports this module, only workers fly
    from tss_bringup.analysis.bagdata import bag_metrics, load_bag
    from tss_bringup.planning import resolve_deployment
    from tss_bringup.simulate import record_states, simulate, summary_dict

    if bag is not None:
        summary = simulate(scenario, bag)
        data = load_bag(bag)
        rec = dict(data.series, t=data.t)
        return summary, rec, (bag_metrics(data, window_s=window_s) if data.t.size >= 2 else None)
    scenario, plan_msg = resolve_deployment(scenario, workdir / "plan.csv")
    rec, summary = record_states(scenario)
    planned = metrics.plan_end(0.0, plan_msg.time) if plan_msg is not None and len(plan_msg.time) else None
    m = None
    if rec["t"].size >= 2:
        m = metrics.compute_metrics(rec["t"], rec["deployed_length"], rec["deployment_velocity"], rec["distance"],
                                    rec["in_plane_angle"], rec["tension_master"], rec["tension_subsatellite"],
                                    rec["slack_elements"], planned_end=planned, window_s=window_s)
    return summary_dict(summary), rec, m


def run_task(doc: dict, draws: dict, plan_csv: str | None = None, bag: str | None = None,
             series_points: int = 501, window_s: float = metrics.DEFAULT_WINDOW_S) -> dict:
    """One run of a sweep: the scenario document with its draws, flown offline.

    Parameters
    ----------
    doc : dict
        Complete scenario document (:attr:`tss_bringup.sweep_spec.Task.doc`).
    draws : dict
        ``path -> (mode, value)``; offsets of a null nominal (:data:`NULL_NOMINALS`)
        apply to the pay-out velocity at t = 0 of the deployment flown.
    plan_csv : str, optional
        The grid point's nominal plan (profile CSV text) to fly instead of planning.
    bag : str, optional
        Write the run into this bag directory (and read the metrics back from it).
    series_points : int
        Points of the returned series.
    window_s : float
        Rebound window of the metrics [s].

    Returns
    -------
    dict
        ``status`` (``ok``, ``failed``: the solver ended the run early, metrics up to
        there; ``error``: an exception, no metrics), ``error``, ``wall_time_s``,
        ``cpu_time_s`` (CPU time of the worker process: the run's cost on a shared
        machine), ``worker``, ``metrics`` (flattened, :func:`flatten`), ``applied`` (value of
        each drawn key as flown), ``series`` (:data:`SERIES`) and ``bag``.
    """
    wall0, cpu0 = time.perf_counter(), time.process_time()
    row = {"status": "error", "error": "", "metrics": {}, "applied": {}, "series": None, "bag": bag or "",
           "worker": f"{socket.gethostname()}:{os.getpid()}"}
    try:
        with tempfile.TemporaryDirectory(prefix="tss-sweep-run-") as tmp:
            if plan_csv is not None:
                csv = Path(tmp) / "nominal-plan.csv"
                csv.write_text(plan_csv)
                doc = apply_draws(doc, {"deployment.kind": ("value", "profile"),
                                        "deployment.profile_file": ("value", str(csv))})
            nominals = {}
            for path in NULL_NOMINALS:
                if path in draws and get_path(doc, path) is None:
                    nominals[path] = initial_separation_rate(scenario_from_dict(doc))
            final = apply_draws(doc, draws, nominals)
            row["applied"] = {p: get_path(final, p) for p in draws}
            scenario = scenario_from_dict(final)
            summary, rec, m = _fly(scenario, Path(bag) if bag else None, Path(tmp), window_s)
        row["metrics"] = dict(flatten(m) if m else {}, **_run_fields(summary))
        row["series"] = _resample(rec, scenario.end_time_s, series_points)
        if summary.get("failure"):
            row["status"], row["error"] = "failed", summary["failure"]
        else:
            row["status"] = "ok"
    except Exception as exc:  # noqa: BLE001 - any failure of one run becomes its row
        row["error"] = f"{type(exc).__name__}: {exc}"
        row["traceback"] = traceback.format_exc(limit=8)
    row["wall_time_s"] = time.perf_counter() - wall0
    row["cpu_time_s"] = time.process_time() - cpu0
    return row
