"""The results of a sweep: the flat table (Parquet and CSV), the Markdown summary
with Wilson intervals and percentiles, and the metrics the table keeps."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from tss_bringup.sweep_spec import SweepError
from tss_bringup.sweep_task import metric_names

DEFAULT_METRICS = ("rebound.detected", "rebound.max_shortfall_m", "rebound.amplitude_max_m",
                   "slack.count", "slack.total_duration_s", "slack.station_keeping_slack_to_taut",
                   "tension_n.master.overall.max", "tension_n.master.overall.min",
                   "swing.deployment_max_m", "swing.station_keeping_in_plane_amplitude_deg",
                   "final_length_m", "final_distance_m", "run.final_time")
"""Metrics kept in the table under ``metrics: default``."""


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


def metrics_to_keep(spec) -> list:
    """The metrics the table keeps (``metrics:``, plus the worst-bags metric); unknown names refused."""
    known = metric_names()
    if spec.metrics == "all":
        return known
    keep = list(DEFAULT_METRICS) if spec.metrics == "default" else list(spec.metrics)
    extra = [spec.keep_bags.by] if spec.keep_bags.policy == "worst" else []
    for name in keep + extra:
        if name not in known:
            raise SweepError(f"{spec.source.name}: unknown metric {name!r}; known: {', '.join(known)}")
    return keep + [m for m in extra if m not in keep]
