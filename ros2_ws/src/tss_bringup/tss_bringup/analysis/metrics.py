"""Rebound metrics of a tethered-satellite run, from sampled time series (pure NumPy).

Every metric takes plain arrays (as read from ``/tss/tether/state`` of a bag, see
:mod:`tss_bringup.analysis.bagdata`), so each one can be checked on synthetic signals with a
known answer.  Units are SI (s, m, m/s, N, rad) unless a name says ``_deg``.

The phenomena measured are those of the paper (Zhang et al. 2022, Sec. 5.2;
physics.md §6): the tether going slack, the *rebound* in station keeping (the tether
alternating between slack and taut, so that the relative distance falls short of the
deployed length and springs back), the tension extremes, the in-plane swing during the
deployment and the libration amplitude in station keeping (the reference that explains
how a rebound moves that libration is :mod:`tss_bringup.analysis.libration`).

Phases
------
The *deployment* is ``t <= t_d`` and the *station keeping* is ``t >= t_d``, with the
deployment end ``t_d`` given by the caller, taken from the plan, or detected from the
pay-out velocity (:func:`detect_deployment_end`).  The sample at ``t_d`` belongs to
both phases.

Sampling
--------
Signals are sampled, so every time-based result (interval ends, durations) is exact
only to one sample interval; amplitudes are exact only where the samples hit the
extremes.  Bags carry the output rate of the scenario (1 Hz by default).
"""

from __future__ import annotations

import math

import numpy as np

DEFAULT_VELOCITY_THRESHOLD_M_S = 1e-3
"""Pay-out speed below which the winch counts as stopped [m/s] (:func:`detect_deployment_end`)."""

DEFAULT_WINDOW_S = 1000.0
"""Length of the station-keeping windows of the rebound amplitude [s]: longer than one
rebound cycle (a few hundred seconds at 600 m, 500 km) and well below the ~7000 s of
station keeping in the paper's runs."""

DEFAULT_AMPLITUDE_FLOOR_M = 0.01
"""Window amplitudes at or below this are treated as no rebound [m].  1 cm: above the
elastic stretch variations of a taut tether (0.7 N over 600 m of EA = 7.9e4 N stretch
it by 5 mm), far below the paper's 15-28 m."""


# ----------------------------------------------------------------------------- checks

def check_times(t) -> np.ndarray:
    """Sample times as a float array; one sentence of ``ValueError`` unless they are a
    non-empty 1-D array of finite, strictly increasing values [s]."""
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size == 0:
        raise ValueError("the time array must be one-dimensional and non-empty")
    if not np.all(np.isfinite(t)):
        raise ValueError("the time array holds NaN or infinite values")
    if t.size > 1 and np.any(np.diff(t) <= 0.0):
        raise ValueError("sample times must increase strictly (is the bag sorted by time?)")
    return t


def check_series(t: np.ndarray, x, name: str) -> np.ndarray:
    """Series ``x`` as a float array; ``ValueError`` naming it (``name``) unless it has
    one sample per time of ``t``."""
    x = np.asarray(x, dtype=float)
    if x.shape != t.shape:
        raise ValueError(f"{name} has {x.size} samples but the time array has {t.size}")
    return x


def _opt(x) -> float | None:
    """A float for JSON, ``None`` where undefined (NaN / no samples)."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


# ----------------------------------------------------------------------------- slack

def slack_mask(slack_elements) -> np.ndarray:
    """Samples at which the tether is slack: ``slack_elements > 0``.

    The definition of ``TetherState.slack_elements`` (and
    :func:`tss_dynamics.interface.slack_count`): at least one element carries no
    axial force.  Every model reports it that way (the dumbbell and the analytic model
    count their one element slack when its tension is ``<= 0``), so the report's slack
    events are the message's.

    Parameters
    ----------
    slack_elements : array_like of int, shape (n,)
        Number of slack elements per sample [-] (TetherState.slack_elements).

    Returns
    -------
    ndarray of bool, shape (n,)
    """
    return np.asarray(slack_elements) > 0


def slack_intervals(t, mask) -> list[list[float]]:
    """Time intervals during which the tether is slack.

    Each maximal run of slack samples ``i..j`` gives one interval
    ``[t[i], t[j + 1]]``: from the first slack sample to the first taut sample after it
    (``t[-1]`` when the run lasts to the end of the record).  A square wave sampled on
    its edges is thus reproduced exactly; otherwise each end is late by less than one
    sample interval.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times, strictly increasing [s].
    mask : array_like of bool, shape (n,)
        ``True`` where slack (:func:`slack_mask`).

    Returns
    -------
    list of [t_start, t_end]
        In time order [s].
    """
    t = check_times(t)
    m = np.asarray(mask, dtype=bool)
    if m.shape != t.shape:
        raise ValueError(f"the slack mask has {m.size} samples but the time array has {t.size}")
    padded = np.concatenate(([False], m, [False])).astype(np.int8)
    edges = np.diff(padded)
    starts = np.flatnonzero(edges == 1)
    stops = np.flatnonzero(edges == -1)  # first taut index after each run (n at the end)
    return [[float(t[i]), float(t[min(j, t.size - 1)])] for i, j in zip(starts, stops)]


def transitions(mask) -> tuple[int, int]:
    """Number of taut-to-slack and slack-to-taut transitions between samples.

    A taut-to-slack transition is a sample pair ``(i - 1, i)`` with ``mask[i - 1]``
    false and ``mask[i]`` true; slack-to-taut the reverse.  A record that starts slack
    does not count a taut-to-slack transition at its first sample.

    Parameters
    ----------
    mask : array_like of bool, shape (n,)
        ``True`` where slack.

    Returns
    -------
    (int, int)
        ``(taut_to_slack, slack_to_taut)``.
    """
    m = np.asarray(mask, dtype=bool).astype(np.int8)
    d = np.diff(m)
    return int(np.count_nonzero(d == 1)), int(np.count_nonzero(d == -1))


def slack_summary(t, mask) -> dict:
    """Slack intervals with their count, total duration and transition counts.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times [s].
    mask : array_like of bool, shape (n,)
        ``True`` where slack.

    Returns
    -------
    dict
        ``intervals`` (list of [t_start, t_end] [s], :func:`slack_intervals`),
        ``count``, ``total_duration_s`` (sum of ``t_end - t_start``) [s],
        ``taut_to_slack`` and ``slack_to_taut`` (:func:`transitions`).
    """
    iv = slack_intervals(t, mask)
    down, up = transitions(mask)
    return {"intervals": iv, "count": len(iv),
            "total_duration_s": float(sum(b - a for a, b in iv)),
            "taut_to_slack": down, "slack_to_taut": up}


# ----------------------------------------------------------------------------- phases

def detect_deployment_end(t, velocity, threshold: float = DEFAULT_VELOCITY_THRESHOLD_M_S) -> float:
    """End of the deployment from the winch pay-out velocity.

    ``t_d`` is the time of the first sample after the last sample with
    ``|v| > threshold``: the first sample at which the winch has stopped for good.  If
    the speed never exceeds the threshold ``t_d = t[0]`` (no deployment: the whole
    record is station keeping); if it still exceeds it at the last sample,
    ``t_d = t[-1]`` (the record ends during the deployment).

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times [s].
    velocity : array_like, shape (n,)
        Pay-out velocity, positive deploys [m/s] (TetherState.deployment_velocity).
    threshold : float
        Speed below which the winch counts as stopped [m/s], > 0.

    Returns
    -------
    float
        Deployment end [s].
    """
    t = check_times(t)
    v = check_series(t, velocity, "the deployment velocity")
    if not threshold > 0.0:
        raise ValueError(f"the velocity threshold must be positive, got {threshold} m/s")
    moving = np.flatnonzero(np.abs(v) > threshold)
    if moving.size == 0:
        return float(t[0])
    return float(t[min(moving[-1] + 1, t.size - 1)])


def plan_end(stamp_s: float, plan_time) -> float:
    """End of a planned deployment: the plan's stamp plus its last sample time.

    DeploymentProfile.time counts from the start of the deployment, which is the time
    the plan was made (``header.stamp``) in ``./tss simulate`` and ``./tss mission``.

    Parameters
    ----------
    stamp_s : float
        Plan header stamp [s].
    plan_time : array_like
        DeploymentProfile.time [s], non-empty.

    Returns
    -------
    float
        Deployment end [s].
    """
    pt = np.asarray(plan_time, dtype=float)
    if pt.size == 0:
        raise ValueError("the deployment plan holds no samples")
    return float(stamp_s + pt[-1])


def _phase(t: np.ndarray, t_end: float, which: str) -> np.ndarray:
    return t <= t_end if which == "deployment" else t >= t_end


# ----------------------------------------------------------------------------- rebound

def window_amplitudes(t, signal, t_start: float, window_s: float = DEFAULT_WINDOW_S):
    """Half peak-to-peak amplitude of a signal over consecutive windows from ``t_start``.

    The span ``[t_start, t[-1]]`` is cut into ``n = max(1, floor(span / window_s))``
    windows of equal length ``span / n`` (each at least ``window_s`` unless the span
    is shorter), and in window ``k`` (samples with ``e_k <= t <= e_{k+1}``)

        a_k = (max(signal) - min(signal)) / 2.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times [s].
    signal : array_like, shape (n,)
        The signal, e.g. distance minus deployed length [m].
    t_start : float
        Start of the first window [s].
    window_s : float
        Nominal window length [s], > 0.

    Returns
    -------
    edges : ndarray, shape (n_windows + 1,)
        Window boundaries [s] (empty when fewer than two samples lie after ``t_start``).
    amplitudes : ndarray, shape (n_windows,)
        Half peak-to-peak amplitude per window [unit of ``signal``].
    """
    t = check_times(t)
    x = check_series(t, signal, "the signal")
    if not window_s > 0.0:
        raise ValueError(f"the window length must be positive, got {window_s} s")
    sel = t >= t_start
    if np.count_nonzero(sel) < 2:
        return np.zeros(0), np.zeros(0)
    t0, t1 = float(t[sel][0]), float(t[-1])
    n = max(1, int(math.floor((t1 - t0) / window_s + 1e-9)))
    edges = np.linspace(t0, t1, n + 1)
    amps = np.empty(n)
    for k in range(n):
        w = (t >= edges[k]) & (t <= edges[k + 1])
        amps[k] = 0.5 * (np.max(x[w]) - np.min(x[w]))
    return edges, amps


def exponential_decay_rate(centres, amplitudes, floor: float = DEFAULT_AMPLITUDE_FLOOR_M) -> float | None:
    """Rate ``lambda`` of an exponential fit ``a(t) = a0 exp(-lambda t)`` of window amplitudes.

    Least-squares straight line through ``(t_k, ln a_k)`` for the windows with
    ``a_k > floor``; ``lambda = -slope``.  Positive when the amplitude decays.

    Parameters
    ----------
    centres : array_like, shape (k,)
        Window centre times [s].
    amplitudes : array_like, shape (k,)
        Window amplitudes [m].
    floor : float
        Amplitudes at or below it are left out [m].

    Returns
    -------
    float or None
        ``lambda`` [1/s]; ``None`` with fewer than two windows above the floor.
    """
    c = np.asarray(centres, dtype=float)
    a = np.asarray(amplitudes, dtype=float)
    keep = a > floor
    if np.count_nonzero(keep) < 2:
        return None
    slope = np.polyfit(c[keep], np.log(a[keep]), 1)[0]
    return float(-slope)


def rebound_metrics(t, distance, deployed_length, t_start: float, window_s: float = DEFAULT_WINDOW_S,
                    floor: float = DEFAULT_AMPLITUDE_FLOOR_M) -> dict:
    """Rebound amplitude of the relative distance in station keeping and its decay.

    The residual ``r = distance - deployed_length`` is the shortfall of the distance
    against the unstretched tether (zero for a rigid tether, a few mm of elastic
    stretch for a taut flexible one, tens of metres below zero in a rebound: paper
    Sec. 5.2.1, Fig. 10).  From ``t_start`` (the deployment end) its half peak-to-peak
    amplitude per window (:func:`window_amplitudes`) gives

    - ``amplitude_first_m``, ``amplitude_last_m``: first and last window,
    - ``amplitude_max_m``: the largest window,
    - ``decay_ratio``: last / first (``None`` when the first is at or below ``floor``),
    - ``decay_rate_per_s``: :func:`exponential_decay_rate` of the windows,
    - ``max_shortfall_m``: ``max(deployed_length - distance)`` after ``t_start``.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times [s].
    distance : array_like, shape (n,)
        Distance between the satellites' centres of mass [m].
    deployed_length : array_like, shape (n,)
        Unstretched deployed tether length [m].
    t_start : float
        Start of station keeping [s].
    window_s : float
        Nominal window length [s].
    floor : float
        Amplitude treated as zero [m].

    Returns
    -------
    dict
        The values above, ``window_s`` and ``windows`` (list of
        ``[t_start, t_end, amplitude]``); amplitudes ``None`` without station keeping.
    """
    t = check_times(t)
    d = check_series(t, distance, "the distance")
    length = check_series(t, deployed_length, "the deployed length")
    r = d - length
    edges, amps = window_amplitudes(t, r, t_start, window_s)
    out = {"window_s": float(window_s), "windows": [], "amplitude_first_m": None,
           "amplitude_last_m": None, "amplitude_max_m": None, "decay_ratio": None,
           "decay_rate_per_s": None, "max_shortfall_m": None}
    if amps.size == 0:
        return out
    centres = 0.5 * (edges[:-1] + edges[1:])
    out["windows"] = [[float(a), float(b), float(x)] for a, b, x in zip(edges[:-1], edges[1:], amps)]
    out["amplitude_first_m"] = float(amps[0])
    out["amplitude_last_m"] = float(amps[-1])
    out["amplitude_max_m"] = float(np.max(amps))
    if amps.size > 1 and amps[0] > floor:
        out["decay_ratio"] = float(amps[-1] / amps[0])
    out["decay_rate_per_s"] = exponential_decay_rate(centres, amps, floor)
    out["max_shortfall_m"] = float(np.max(-r[t >= t_start]))
    return out


# ----------------------------------------------------------------------------- tension

def extrema(t, x, t_end: float) -> dict:
    """Minimum and maximum of a signal overall, in the deployment and in station keeping.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times [s].
    x : array_like, shape (n,)
        The signal, e.g. a tension [N].
    t_end : float
        Deployment end [s]; deployment is ``t <= t_end``, station keeping ``t >= t_end``.

    Returns
    -------
    dict
        ``{"overall" | "deployment" | "station_keeping": {"min": float, "max": float}}``,
        ``None`` values for a phase without samples.
    """
    t = check_times(t)
    x = check_series(t, x, "the signal")
    out = {}
    for name, sel in (("overall", np.ones(t.shape, bool)), ("deployment", _phase(t, t_end, "deployment")),
                      ("station_keeping", _phase(t, t_end, "station"))):
        out[name] = ({"min": float(np.min(x[sel])), "max": float(np.max(x[sel]))} if np.any(sel)
                     else {"min": None, "max": None})
    return out


# ----------------------------------------------------------------------------- swing

def in_plane_swing(t, distance, in_plane_angle, t_end: float) -> tuple[float | None, float | None]:
    """Maximal in-plane swing during the deployment (paper Sec. 5.2, Figs. 11 and 17).

    ``max |distance * sin(theta)|`` over ``t <= t_end``: the largest along-track
    (x) excursion of the subsatellite from the local vertical through the master [m]
    (the paper's "maximal swing amplitude", ≈ 180 m optimal and ≈ 230 m improved;
    physics.md §7).

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times [s].
    distance : array_like, shape (n,)
        Distance between the satellites [m].
    in_plane_angle : array_like, shape (n,)
        In-plane angle theta from the local vertical [rad].
    t_end : float
        Deployment end [s].

    Returns
    -------
    (float or None, float or None)
        The swing [m] and when it occurs [s]; ``None`` without deployment samples.
    """
    t = check_times(t)
    d = check_series(t, distance, "the distance")
    th = check_series(t, in_plane_angle, "the in-plane angle")
    sel = _phase(t, t_end, "deployment")
    if not np.any(sel):
        return None, None
    s = np.abs(d * np.sin(th))
    s[~sel] = -np.inf
    i = int(np.argmax(s))
    return float(s[i]), float(t[i])


def angle_amplitude(t, angle, t_start: float) -> tuple[float | None, float | None]:
    """In-plane libration amplitude in station keeping (paper Sec. 5.2.1, Fig. 13).

    Over ``t >= t_start``: the half peak-to-peak ``(max(theta) - min(theta)) / 2`` and
    the largest excursion ``max |theta|``, both in degrees (the paper quotes 1.83 deg
    for ANCF-ALE against 1.16 deg for the dumbbell with the optimal profile).

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times [s].
    angle : array_like, shape (n,)
        Angle [rad].
    t_start : float
        Start of station keeping [s].

    Returns
    -------
    (float or None, float or None)
        ``(half_peak_to_peak_deg, max_abs_deg)`` [deg]; ``None`` without samples.
    """
    t = check_times(t)
    a = check_series(t, angle, "the angle")
    sel = _phase(t, t_start, "station")
    if not np.any(sel):
        return None, None
    a = np.degrees(a[sel])
    return float(0.5 * (np.max(a) - np.min(a))), float(np.max(np.abs(a)))


# ----------------------------------------------------------------------------- all

def compute_metrics(t, deployed_length, deployment_velocity, distance, in_plane_angle,
                    tension_master, tension_subsatellite, slack_elements, *,
                    deployment_end: float | None = None, planned_end: float | None = None,
                    window_s: float = DEFAULT_WINDOW_S,
                    velocity_threshold: float = DEFAULT_VELOCITY_THRESHOLD_M_S,
                    amplitude_floor: float = DEFAULT_AMPLITUDE_FLOOR_M) -> dict:
    """Every metric of one run, as a JSON-ready dict.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times, strictly increasing [s].
    deployed_length : array_like, shape (n,)
        Unstretched deployed length [m].
    deployment_velocity : array_like, shape (n,)
        Pay-out velocity, positive deploys [m/s].
    distance : array_like, shape (n,)
        Distance between the satellites [m].
    in_plane_angle : array_like, shape (n,)
        In-plane angle from the local vertical [rad].
    tension_master, tension_subsatellite : array_like, shape (n,)
        Axial force at the master and at the subsatellite end [N].
    slack_elements : array_like of int, shape (n,)
        Slack elements per sample [-].
    deployment_end : float, optional
        Deployment end given by the user [s]; takes precedence.
    planned_end : float, optional
        Deployment end of the plan (:func:`plan_end`) [s]; used when ``deployment_end``
        is not given.
    window_s : float
        Rebound window [s] (:func:`rebound_metrics`).
    velocity_threshold : float
        Stopped-winch speed [m/s] (:func:`detect_deployment_end`).
    amplitude_floor : float
        Rebound amplitude treated as zero [m].

    Returns
    -------
    dict
        ``samples``, ``t_start_s``, ``t_end_s``, ``deployment_end_s`` and
        ``deployment_end_source`` (``option``, ``plan`` or ``velocity``),
        ``final_length_m``, ``final_distance_m``, ``slack`` (:func:`slack_summary`,
        plus ``station_keeping_slack_to_taut``), ``rebound`` (:func:`rebound_metrics`
        plus ``detected``: at least one slack-to-taut transition in station keeping,
        the paper's definition of rebound, with a window amplitude above
        ``amplitude_floor``, so that a tether flickering slack at sub-centimetre
        motion does not count), ``tension_n`` (:func:`extrema` per end),
        ``swing`` (:func:`in_plane_swing`, :func:`angle_amplitude`).
    """
    t = check_times(t)
    length = check_series(t, deployed_length, "the deployed length")
    vel = check_series(t, deployment_velocity, "the deployment velocity")
    d = check_series(t, distance, "the distance")
    th = check_series(t, in_plane_angle, "the in-plane angle")
    tm = check_series(t, tension_master, "the master-end tension")
    ts = check_series(t, tension_subsatellite, "the subsatellite-end tension")
    if deployment_end is not None:
        if not math.isfinite(deployment_end):
            raise ValueError(f"the deployment end must be a finite time, got {deployment_end}")
        t_d, source = float(deployment_end), "option"
    elif planned_end is not None and math.isfinite(planned_end):
        t_d, source = float(planned_end), "plan"
    else:
        t_d, source = detect_deployment_end(t, vel, velocity_threshold), "velocity"

    mask = slack_mask(slack_elements)
    slack = slack_summary(t, mask)
    sk = t >= t_d
    slack["station_keeping_slack_to_taut"] = transitions(mask[sk])[1] if np.any(sk) else 0

    rebound = rebound_metrics(t, d, length, t_d, window_s, amplitude_floor)
    rebound["detected"] = bool(slack["station_keeping_slack_to_taut"] > 0
                               and (rebound["amplitude_max_m"] or 0.0) > amplitude_floor)

    swing_m, swing_t = in_plane_swing(t, d, th, t_d)
    amp_deg, max_deg = angle_amplitude(t, th, t_d)
    return {
        "samples": int(t.size),
        "t_start_s": float(t[0]),
        "t_end_s": float(t[-1]),
        "deployment_end_s": t_d,
        "deployment_end_source": source,
        "final_length_m": float(length[-1]),
        "final_distance_m": float(d[-1]),
        "slack": slack,
        "rebound": rebound,
        "tension_n": {"master": extrema(t, tm, t_d), "subsatellite": extrema(t, ts, t_d)},
        "swing": {"deployment_max_m": _opt(swing_m), "deployment_max_time_s": _opt(swing_t),
                  "station_keeping_in_plane_amplitude_deg": _opt(amp_deg),
                  "station_keeping_in_plane_max_abs_deg": _opt(max_deg)},
    }
