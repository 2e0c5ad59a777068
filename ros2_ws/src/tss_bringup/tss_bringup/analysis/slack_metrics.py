"""Slack and snap metrics that can converge under refinement (pure NumPy).

The counts that :mod:`tss_bringup.analysis.metrics` reports for the paper (slack -> taut
transitions) are ill-posed as convergence measures: a tether at the edge of slack
flickers between slack and taut at the sampling rate, and the count of flickers grows
as the time step shrinks (docs/calibration.md: 155 / 91 / 101 / 80 transitions at
h = 0.05 / 0.025 / 0.0125 / 0.00625 s).  The metrics here replace them with quantities
that have a limit when the physics does: durations and amplitudes, and counts only of
slack episodes longer than a stated minimum.

All inputs are sampled time series as in a bag's ``/tss/tether/state``; a sample is
slack when ``slack_elements > 0`` (:func:`tss_bringup.analysis.metrics.slack_mask`, the
message's definition).

:func:`compare` sets two runs' metrics side by side against a tolerance, with the
:data:`FLOORS` below which a difference is not resolved (the refinement study,
:mod:`~tss_bringup.analysis.converge`, and the model comparison,
:mod:`~tss_bringup.analysis.model_compare`, judge by it).
"""

from __future__ import annotations

import math

import numpy as np

from tss_bringup.analysis.metrics import angle_amplitude, detect_deployment_end, slack_intervals, slack_mask

MIN_EPISODE_S = 1.0
"""Slack episodes shorter than this are flickers, not counted as episodes [s]."""
SNAP_WINDOW_S = 100.0
"""The first snap peak is the largest end tension within this time after the end of
the first slack episode after the stop [s]."""
SHORTFALL_WINDOW_S = 1000.0
"""Window after the stop of the largest shortfall ``L - d`` [s] (the paper's first
rebound, Fig. 10)."""


def _arrays(t, *series):
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2 or np.any(np.diff(t) <= 0.0):
        raise ValueError("the sample times must be a strictly increasing 1-D array of 2 or more")
    out = [np.asarray(s, dtype=float) for s in series]
    for s in out:
        if s.shape != t.shape:
            raise ValueError(f"a series has {s.size} samples but the times have {t.size}")
    return t, out


def _lasting(intervals, min_duration_s: float) -> list[list[float]]:
    return [iv for iv in intervals if iv[1] - iv[0] >= min_duration_s]


def slack_episodes(t, slack_elements, min_duration_s: float = MIN_EPISODE_S) -> list[list[float]]:
    """Slack intervals ``[start, end]`` [s] that last at least ``min_duration_s``."""
    t, _ = _arrays(t, slack_elements)
    return _lasting(slack_intervals(t, slack_mask(slack_elements)), min_duration_s)


def snap_metrics(t, deployed_length, distance, in_plane_angle, tension_master,
                 tension_subsatellite, slack_elements, t_stop: float,
                 min_episode_s: float = MIN_EPISODE_S) -> dict:
    """The rebound metrics of a slack run after the winch stops at ``t_stop``.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times, strictly increasing [s].
    deployed_length, distance : array_like, shape (n,)
        Unstretched deployed length L and distance d between the satellites [m].
    in_plane_angle : array_like, shape (n,)
        In-plane angle [rad].
    tension_master, tension_subsatellite : array_like, shape (n,)
        End tensions [N].
    slack_elements : array_like, shape (n,)
        Slack elements per sample [-].
    t_stop : float
        End of the deployment [s].
    min_episode_s : float
        Shortest slack episode counted [s].

    Returns
    -------
    dict
        ``shortfall_first_m``: largest ``L - d`` in ``[t_stop, t_stop + 1000 s]``;
        ``slack_time_s``: total slack time of the run;
        ``slack_time_after_stop_s``: the part after ``t_stop``;
        ``episodes``: slack episodes of at least ``min_episode_s``;
        ``first_slack_s``: duration of the first such episode after the stop (0 if none);
        ``first_snap_peak_n``: largest end tension within 100 s after that episode ends
        (``nan`` if none); ``peak_tension_after_stop_n``; ``swing_deg``: half
        peak-to-peak in-plane angle after the stop (:func:`metrics.angle_amplitude`).
    """
    t, (length, d, th, tm, ts, se) = _arrays(t, deployed_length, distance, in_plane_angle,
                                             tension_master, tension_subsatellite,
                                             slack_elements)
    after = t >= t_stop
    window = after & (t <= t_stop + SHORTFALL_WINDOW_S)
    all_iv = slack_intervals(t, slack_mask(se))
    episodes = _lasting(all_iv, min_episode_s)
    later = [iv for iv in episodes if iv[1] > t_stop]
    tension = np.maximum(tm, ts)
    first_slack, first_peak = 0.0, math.nan
    if later:
        a, b = later[0]
        first_slack = b - max(a, t_stop)
        sel = (t >= b) & (t <= b + SNAP_WINDOW_S)
        if np.any(sel):
            first_peak = float(np.max(tension[sel]))
    return {
        "shortfall_first_m": float(np.max((length - d)[window])) if np.any(window) else math.nan,
        "slack_time_s": float(sum(b - a for a, b in all_iv)),
        "slack_time_after_stop_s": float(sum(b - max(a, t_stop) for a, b in all_iv if b > t_stop)),
        "episodes": len(episodes),
        "first_slack_s": float(first_slack),
        "first_snap_peak_n": first_peak,
        "peak_tension_after_stop_n": float(np.max(tension[after])) if np.any(after) else math.nan,
        "swing_deg": angle_amplitude(t, th, t_stop)[0],
    }


FLOORS = {"shortfall_first_m": 0.01, "slack_time_s": 1.0, "slack_time_after_stop_s": 1.0,
          "episodes": 1.0, "first_slack_s": 1.0, "first_snap_peak_n": 1e-3,
          "peak_tension_after_stop_n": 1e-3, "swing_deg": 0.01}
"""Absolute differences treated as agreement, per metric (units of the metric)."""
LABELS = {"shortfall_first_m": "largest L - d, first 1000 s after the stop [m]",
          "slack_time_s": "slack time, whole run [s]",
          "slack_time_after_stop_s": "slack time after the stop [s]",
          "episodes": "slack episodes >= 1 s [-]",
          "first_slack_s": "first slack episode after the stop [s]",
          "first_snap_peak_n": "first snap peak [N]",
          "peak_tension_after_stop_n": "peak tension after the stop [N]",
          "swing_deg": "station-keeping swing [deg]"}
"""What each metric of :func:`snap_metrics` measures, with its unit (tables and figures)."""


def stop_time(scenario, rec: dict) -> float:
    """End of the deployment: the plan's duration, or the detected winch stop [s]."""
    if scenario.deployment.kind == "plan":
        return float(scenario.planner.duration_s)
    return detect_deployment_end(rec["t"], rec["deployment_velocity"])


def compare(results: dict, default: str, finest: str, tolerance: float, keys=tuple(LABELS)) -> dict:
    """Per metric of ``keys``: the value of run ``default`` and of run ``finest`` (the
    reference), the relative deviation, whether it is within ``tolerance`` (or the
    metric's floor) and the spread over all runs."""
    out = {}
    for key in keys:
        vals = {lab: r["metrics"][key] for lab, r in results.items()}
        a, b = vals[default], vals[finest]
        finite = [v for v in vals.values() if v is not None and math.isfinite(v)]
        if a is None or b is None or not (math.isfinite(a) and math.isfinite(b)):
            # undefined in either run (e.g. no slack episode): converged only if in both
            ok, rel = _undefined(a) and _undefined(b), math.nan
        else:
            diff = abs(a - b)
            rel = diff / abs(b) if b != 0.0 else (0.0 if diff == 0.0 else math.inf)
            ok = diff <= max(tolerance * abs(b), FLOORS[key])
        out[key] = {"default": a, "finest": b, "relative": rel, "converged": bool(ok),
                    "spread": [min(finite), max(finite)] if finite else None}
    return out


def _undefined(x) -> bool:
    return x is None or math.isnan(x)
