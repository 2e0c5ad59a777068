"""The paper-vs-ours table of ``./tss reproduce``: one :class:`Row` per number or
phenomenon the paper reports (Zhang et al. 2022, Sec. 5; physics.md §6), ours beside it
computed from the loaded bags, and a verdict from the criterion stated in the row.

Each ``claims_*`` takes the loaded bags of one paper section, keyed by ``(scenario,
model)`` (:func:`tss_bringup.analysis.reproduce.load_bags`), and returns its rows;
:func:`all_claims` collects the selected sections.  The paper's values are quoted from
its text (its figures, Table 1 and Table 2 are lost).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tss_bringup.analysis import metrics
from tss_bringup.analysis.libration import libration_balance
from tss_bringup.analysis.text import fmt_quantity
from tss_bringup.analysis.transients import (SETTLE_FRACTION, SMALLER, attitude_angle_deg, first_exceedance,
                                             no_tension_share, pushing_samples, settle_time, shortfalls,
                                             slack_before)
from tss_common.physics import orbital_rate
from tss_common.scenario import load_scenario
from tss_dynamics.analytic import cw_state, initial_relative_state, initial_separation_rate

AGREE_FRACTION = 0.01
"""Two distance curves "agree" when they differ by at most this fraction of the larger
curve's maximum [-] (1 %: a 600 m curve within 6 m, far below the tens of metres the
paper's figures separate)."""
AGREE_ANGLE_DEG = 1.0
"""Two in-plane angle curves "agree" within this [deg] (10 % of the 9.7 deg libration
of Sec. 5.1.2)."""
ANGLE_FRACTION = 0.1
"""Sec. 5.1.1 angles are compared only where the reference distance is at least this
fraction of its largest value [-]: near d = 0 the direction of the master→subsatellite
vector is ill-conditioned (0.35 m of position error at 10 m is 2 deg)."""
LARGER = 1.1
""""Enlarged" means above this multiple of the other value [-] (the paper's 1.83 deg
against 1.16 deg is × 1.58)."""
ABOUT = 0.15
"""A magnitude the paper gives as "about" / "approximately" is matched within ±15 %."""


@dataclass
class Row:
    """One line of the paper-vs-ours table."""

    section: str
    claim: str
    paper: str
    ours: str
    verdict: str
    """``reproduced``, ``partly``, ``not reproduced`` or ``not run``."""
    criterion: str
    values: dict


# ----------------------------------------------------------------------------- helpers

def on_grid(ref, other, key: str) -> np.ndarray:
    """Series ``key`` of bag ``other`` linearly interpolated onto the times of ``ref``.

    Parameters
    ----------
    ref, other : BagData
        Loaded bags (:func:`tss_bringup.analysis.bagdata.load_bag`).
    key : str
        TetherState field, e.g. ``distance`` [m] or ``in_plane_angle`` [rad].

    Returns
    -------
    ndarray, shape (n_ref,)
        NaN outside ``other``'s time span (a run that ended early).
    """
    return np.interp(ref.t, other.t, other.series[key], left=np.nan, right=np.nan)


def angle_difference_deg(a, b) -> np.ndarray:
    """Wrapped difference ``a - b`` of two angles in (-180, 180] [deg]; inputs in rad."""
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    return np.degrees((d + math.pi) % (2.0 * math.pi) - math.pi)


def nanmax_abs(x, sel=None) -> float:
    """``max |x|`` over the selected finite samples; NaN when there are none."""
    x = np.asarray(x, dtype=float)
    if sel is not None:
        x = x[sel]
    x = x[np.isfinite(x)]
    return float(np.max(np.abs(x))) if x.size else math.nan


def within(x, target, rel=ABOUT) -> bool:
    """``|x - target| <= rel * |target|`` (False for a missing value)."""
    return x is not None and math.isfinite(x) and abs(x - target) <= rel * abs(target)


def _verdict(*checks: bool) -> str:
    if all(checks):
        return "reproduced"
    return "partly" if any(checks) else "not reproduced"


def _sk_slack_transitions(m: dict) -> int:
    return int(m["slack"]["station_keeping_slack_to_taut"])


# ----------------------------------------------------------------------------- claims

def cw_reference(bag, scenario_name: str) -> tuple[np.ndarray, np.ndarray]:
    """Closed-form CW distance and in-plane angle from the scenario's initial state.

    The tension-free reference of Sec. 5.1.1 (:func:`tss_dynamics.analytic.cw_state`)
    started from the same relative state as the run: ``initial`` of the scenario with
    its separation rate, at the bag's sample times.

    Returns
    -------
    (ndarray, ndarray)
        Distance [m] and in-plane angle ``atan2(x, z)`` [rad], shape (n,).
    """
    sc = load_scenario(scenario_name)
    r0, v0 = initial_relative_state(sc, initial_separation_rate(sc))
    r, _ = cw_state(np.asarray(bag.t, dtype=float), r0, v0, orbital_rate(sc.orbit.altitude_m))
    r = np.asarray(r, dtype=float).reshape(-1, 3)
    return np.linalg.norm(r, axis=1), np.arctan2(r[:, 0], r[:, 2])


def _agreement(bag, d_ref, th_ref) -> tuple[float, float, float]:
    """(max |d - d_ref|, max |theta - theta_ref| where d_ref >= ANGLE_FRACTION max d_ref, max d_ref)."""
    dmax = float(np.nanmax(d_ref))
    dd = nanmax_abs(bag.series["distance"] - d_ref)
    dth = nanmax_abs(angle_difference_deg(bag.series["in_plane_angle"], th_ref), d_ref >= ANGLE_FRACTION * dmax)
    return dd, dth, dmax


def claims_511(b: dict) -> list[Row]:
    """Sec. 5.1.1 (tension ignored): ANCF-ALE and dumbbell against the analytic CW model."""
    rows = []
    crit = (f"distance ≤ {AGREE_FRACTION:.0%} of the largest, angle ≤ {AGREE_ANGLE_DEG:g} deg where the distance "
            f"is ≥ {ANGLE_FRACTION:.0%} of the largest")
    ancf, cw = b.get(("paper-5.1.1", "ancf")), b.get(("paper-5.1.1", "analytic"))
    if ancf is not None and cw is not None:
        dd, dth, dmax = _agreement(ancf, on_grid(ancf, cw, "distance"), on_grid(ancf, cw, "in_plane_angle"))
        rows.append(Row("5.1.1", "ANCF-ALE from L0 = 0 vs the analytic CW model (Figs. 3, 4)",
                        "good agreement of distance and in-plane angle",
                        f"distance within {fmt_quantity(dd, 'm')} of {fmt_quantity(dmax, 'm')}, angle within {fmt_quantity(dth, 'deg')}",
                        _verdict(dd <= AGREE_FRACTION * dmax, dth <= AGREE_ANGLE_DEG), crit,
                        {"max_distance_diff_m": dd, "max_angle_diff_deg": dth, "max_distance_m": dmax}))
    for name, paper in (("paper-5.1.1-dumbbell-L0-0.01", "deviates around t = 5685 s (singularity at L = 0)"),
                        ("paper-5.1.1-dumbbell-L0-1", "good agreement (Figs. 5, 6)")):
        db = b.get((name, "dumbbell"))
        if db is None:
            continue
        d_ref, th_ref = cw_reference(db, name)
        dd, dth, dmax = _agreement(db, d_ref, th_ref)
        dev = angle_difference_deg(db.series["in_plane_angle"], th_ref)
        t_dev = first_exceedance(db.t, dev, 5.0, 0.0)
        t_min = float(db.t[int(np.argmin(np.where(db.t > 0.5 * db.t[-1], d_ref, np.inf)))])
        l0 = name.rsplit("-", 1)[-1]
        ours = (f"vs CW from the same state: distance within {fmt_quantity(dd, 'm')}, angle within {fmt_quantity(dth, 'deg')}; "
                f"angle first > 5 deg off at " + (f"t = {fmt_quantity(t_dev, 's')}" if t_dev is not None else "no time") +
                f" (closest approach {fmt_quantity(t_min, 's')}, {fmt_quantity(float(np.min(d_ref[db.t > 0.5 * db.t[-1]])), 'm')})")
        if l0 == "0.01":
            ok = t_dev is not None and abs(t_dev - 5685.0) <= 0.05 * 5685.0
            rows.append(Row("5.1.1", "dumbbell from L0 = 0.01 m: in-plane angle (Fig. 4)", paper, ours, _verdict(ok),
                            "angle > 5 deg off the CW solution first within ±5 % of 5685 s",
                            {"max_distance_diff_m": dd, "max_angle_diff_deg": dth, "deviation_time_s": t_dev}))
        else:
            rows.append(Row("5.1.1", "dumbbell from L0 = 1 m (Figs. 5, 6)", paper, ours,
                            _verdict(dd <= AGREE_FRACTION * dmax, dth <= AGREE_ANGLE_DEG), crit,
                            {"max_distance_diff_m": dd, "max_angle_diff_deg": dth, "deviation_time_s": t_dev}))
    return rows


def claims_512(b: dict) -> list[Row]:
    """Sec. 5.1.2 (600 m, 9.7 deg): libration agreement and the ANCF-ALE tension."""
    ancf, db = b.get(("paper-5.1.2", "ancf")), b.get(("paper-5.1.2", "dumbbell"))
    if ancf is None or db is None:
        return []
    dth = nanmax_abs(angle_difference_deg(ancf.series["in_plane_angle"], on_grid(ancf, db, "in_plane_angle")))
    amp = float(np.degrees(np.max(np.abs(db.series["in_plane_angle"]))))
    ta, td = ancf.series["tension_master"], on_grid(ancf, db, "tension_master")
    early, late = ancf.t <= 100.0, ancf.t >= 500.0
    peak_early, db_max = float(np.max(ta[early])), float(np.nanmax(td))
    mean_a, mean_d = float(np.mean(ta[late])), float(np.nanmean(td[late]))
    min_late = float(np.min(ta[late]))
    rows = [Row("5.1.2", "in-plane angle, ANCF-ALE vs dumbbell (Fig. 7)", "good agreement",
                f"max difference {fmt_quantity(dth, 'deg')} on a {fmt_quantity(amp, 'deg')} libration",
                _verdict(dth <= AGREE_ANGLE_DEG), f"≤ {AGREE_ANGLE_DEG:g} deg", {"max_diff_deg": dth}),
            Row("5.1.2", "ANCF-ALE tension: intense oscillation first, then a stretched periodic state (Fig. 8)",
                "oscillates hard at first, then settles stretched",
                f"peak {fmt_quantity(peak_early, 'N')} in the first 100 s (dumbbell max {fmt_quantity(db_max, 'N')}); "
                f"after 500 s {fmt_quantity(min_late, 'N')} – {fmt_quantity(float(np.max(ta[late])), 'N')}",
                _verdict(peak_early > 1.3 * db_max, min_late > 0.0),
                "first-100 s peak > 1.3 × the dumbbell's largest tension; taut (> 0) after 500 s",
                {"peak_first_100s_n": peak_early, "dumbbell_max_n": db_max, "min_after_500s_n": min_late}),
            Row("5.1.2", "dumbbell tension agrees on average (Fig. 8)", "basic agreement",
                f"mean after 500 s: ANCF-ALE {fmt_quantity(mean_a, 'N')}, dumbbell {fmt_quantity(mean_d, 'N')}",
                _verdict(abs(mean_a - mean_d) <= 0.05 * mean_d), "means within 5 %",
                {"mean_ancf_n": mean_a, "mean_dumbbell_n": mean_d})]
    return rows


def _deployment_rows(section: str, ancf, db, swing_paper: float) -> list[Row]:
    ma, md = ancf.metrics, db.metrics
    t_end = metrics.detect_deployment_end(ancf.t, ancf.series["deployment_velocity"])
    sw_a, sw_d = ma["swing"]["deployment_max_m"], md["swing"]["deployment_max_m"]
    return [Row(section, "deployment ends (winch stopped)", "near t ≈ 3000 s", f"t = {fmt_quantity(t_end, 's')}",
                _verdict(within(t_end, 3000.0, 0.05)), "within ±5 % of 3000 s", {"deployment_end_s": t_end}),
            Row(section, "maximal in-plane swing during the deployment", f"≈ {swing_paper:g} m",
                f"ANCF-ALE {fmt_quantity(sw_a, 'm')}, dumbbell {fmt_quantity(sw_d, 'm')}",
                _verdict(within(sw_a, swing_paper), within(sw_d, swing_paper)), f"within ±{ABOUT:.0%}",
                {"ancf_m": sw_a, "dumbbell_m": sw_d})]


def claims_521(b: dict) -> list[Row]:
    """Sec. 5.2.1 (optimal profile): slack, rebound, swing and tension."""
    ancf, db = b.get(("paper-5.2.1-optimal", "ancf")), b.get(("paper-5.2.1-optimal", "dumbbell"))
    if ancf is None or db is None:
        return []
    ma, md = ancf.metrics, db.metrics
    td = ma["deployment_end_s"]
    rows = _deployment_rows("5.2.1", ancf, db, 180.0)
    dd = nanmax_abs(ancf.series["distance"] - on_grid(ancf, db, "distance"), ancf.t <= 2000.0)
    rows.append(Row("5.2.1", "relative distance, ANCF-ALE vs dumbbell, t ≤ 2000 s (Fig. 10)",
                    "agree well", f"max difference {fmt_quantity(dd, 'm')}", _verdict(dd <= AGREE_FRACTION * 600.0),
                    f"≤ {AGREE_FRACTION:.0%} of 600 m", {"max_diff_m": dd}))
    dep_iv = [iv for iv in ma["slack"]["intervals"] if iv[0] < td]
    dep_slack = slack_before(ma, td)
    rows.append(Row("5.2.1", "ANCF-ALE tether slack during the deployment (Fig. 10)", "slack at t = 2000–2880 s",
                    f"{len(dep_iv)} interval(s), {fmt_quantity(dep_slack, 's')} in all" +
                    (f", {fmt_quantity(dep_iv[0][0], 's')} – {fmt_quantity(dep_iv[-1][1], 's')}" if dep_iv else ""),
                    _verdict(dep_slack >= 100.0), "≥ 100 s of slack before the deployment end",
                    {"intervals": dep_iv, "total_s": dep_slack}))
    na, nd = _sk_slack_transitions(ma), _sk_slack_transitions(md)
    sk_iv = [iv for iv in ma["slack"]["intervals"] if iv[1] > td]
    rows.append(Row("5.2.1", "rebound: the tether alternates slack ↔ taut in station keeping; the dumbbell never",
                    "repeated slack–taut switching (ANCF-ALE); none (dumbbell)",
                    f"ANCF-ALE {na} slack→taut transitions ({len(sk_iv)} intervals" +
                    (f", last ends {fmt_quantity(sk_iv[-1][1], 's')}" if sk_iv else "") + f"); dumbbell {nd}",
                    _verdict(na >= 2, nd == 0), "ANCF-ALE ≥ 2 slack→taut transitions after t_d, dumbbell 0",
                    {"ancf_transitions": na, "dumbbell_transitions": nd, "intervals": sk_iv}))
    s_first, s_late = shortfalls(ancf.t, ancf.series["deployed_length"], ancf.series["distance"], td)
    rows.append(Row("5.2.1", "rebound amplitude at the start of station keeping (Fig. 10)", "≈ 28 m",
                    f"largest shortfall L − d in [t_d, t_d + 1000 s]: {fmt_quantity(s_first, 'm')}",
                    _verdict(within(s_first, 28.0, 0.5)), "within a factor 2 (±50 %) of 28 m",
                    {"max_shortfall_m": s_first}))
    rows.append(Row("5.2.1", "rebound amplitude by t ≈ 8000 s (damping)", "≈ 15 m",
                    f"largest shortfall in 7500–8500 s: {fmt_quantity(s_late, 'm')} (a lower bound: it grows at finer "
                    f"time steps, docs/calibration.md)",
                    _verdict(within(s_late, 15.0, 0.5)), "within a factor 2 (±50 %) of 15 m",
                    {"max_shortfall_m": s_late}))
    aa = ma["swing"]["station_keeping_in_plane_amplitude_deg"]
    ad = md["swing"]["station_keeping_in_plane_amplitude_deg"]
    rows.append(Row("5.2.1", "station-keeping in-plane swing amplitude (Fig. 13)",
                    "1.83 deg ANCF-ALE, 1.16 deg dumbbell",
                    f"ANCF-ALE {fmt_quantity(aa, 'deg')}, dumbbell {fmt_quantity(ad, 'deg')}",
                    _verdict(within(aa, 1.83, 0.1), within(ad, 1.16, 0.1)), "each within ±10 %",
                    {"ancf_deg": aa, "dumbbell_deg": ad}))
    ratio = aa / ad if aa is not None and ad else math.nan
    rows.append(Row("5.2.1", "the rebound enlarges the ANCF-ALE station-keeping swing beyond the dumbbell's (Fig. 13)",
                    "1.83 deg vs 1.16 deg (× 1.58)", f"{fmt_quantity(aa, 'deg')} vs {fmt_quantity(ad, 'deg')} (× {ratio:.2f})",
                    _verdict(ratio > LARGER), f"ANCF-ALE > {LARGER:g} × dumbbell", {"ratio": ratio}))
    rows.append(_libration_row(ancf, aa))
    ta, tdb = ma["tension_n"]["master"]["station_keeping"], md["tension_n"]["master"]["station_keeping"]
    after = db.t >= td + 10.0
    db_range = float(np.ptp(db.series["tension_master"][after])) if np.any(after) else math.nan
    rows.append(Row("5.2.1", "station-keeping tension: ANCF-ALE oscillates from peak to zero; dumbbell nearly constant "
                    "(Fig. 14)", "peak → 0 (ANCF-ALE); basically unchanged (dumbbell)",
                    f"ANCF-ALE {fmt_quantity(ta['min'], 'N')} – {fmt_quantity(ta['max'], 'N')}; dumbbell range after t_d + 10 s "
                    f"{fmt_quantity(db_range, 'N')}",
                    _verdict(ta["min"] <= 0.0, ta["max"] > 2.0 * tdb["min"]),
                    "ANCF-ALE reaches 0 and peaks above twice the dumbbell's station-keeping tension",
                    {"ancf_min_n": ta["min"], "ancf_max_n": ta["max"], "dumbbell_range_n": db_range}))
    bounded = b.get(("paper-5.2.1-optimal-bounded", "ancf"))
    if bounded is not None:
        rows.append(_cause_row(ancf, db, bounded, s_first))
    return rows


def _libration_row(ancf, amplitude_deg: float) -> Row:
    """How the rebound moves the libration (:func:`libration_balance`; figure
    ``5.2.1/libration_balance.png``)."""
    bal = libration_balance(ancf)
    th = bal["measured"]
    err_d, err_l = (float(np.degrees(np.max(np.abs(bal[k] - th)))) for k in ("with_distance", "with_length"))
    amp_l = float(np.degrees(np.ptp(bal["with_length"])) / 2.0)
    return Row("5.2.1", "why the swing changes: the bounce acts on θ through the angular-momentum balance "
               "(the tether force is central, slack or taut; figure 5.2.1/libration_balance.png)",
               "the slack ↔ taut switching changes the in-plane angle's phase and amplitude (conclusion 2)",
               f"balance driven by the ANCF-ALE distance d(t) follows its angle within {fmt_quantity(err_d, 'deg', 3)}; "
               f"driven by L(t) (same start, no bounce) off by {fmt_quantity(err_l, 'deg', 3)}, amplitude "
               f"{fmt_quantity(amp_l, 'deg')} instead of {fmt_quantity(amplitude_deg, 'deg')}",
               _verdict(err_d < 0.3, err_l > 1.0), "within 0.3 deg with d(t); > 1 deg off with L(t)",
               {"error_with_distance_deg": err_d, "error_with_length_deg": err_l, "amplitude_without_deg": amp_l})


def _cause_row(ancf, db, bounded, shortfall_classic: float) -> Row:
    """The rebound's cause: the classical GPM's tension between collocation points."""
    td = ancf.metrics["deployment_end_s"]
    dep = db.t < td
    t_low = float(np.min(db.series["tension_master"][dep])) if np.any(dep) else math.nan
    push = pushing_samples(ancf.t, on_grid(ancf, db, "tension_master"), td)
    s = ancf.series
    slack = metrics.slack_mask(s["slack_elements"])
    frac = float(np.count_nonzero(push & slack) / max(np.count_nonzero(push), 1))
    frac_free = no_tension_share(push, s["least_axial_force"])
    mb = bounded.metrics
    tb = mb["deployment_end_s"]
    sk = bounded.t >= tb
    short_b = float(np.max((bounded.series["deployed_length"] - bounded.series["distance"])[sk])) \
        if np.any(sk) else math.nan
    nb = _sk_slack_transitions(mb)
    return Row("5.2.1", "cause: the improper profile (paper: \"improper variation rate of the tether velocity\"); "
               "ours: the classical GPM bounds the tension at its LG points only",
               "rebound caused by the optimal profile; removed by a better profile",
               f"flown dumbbell tension down to {fmt_quantity(t_low, 'N')} between the points; where the dumbbell pushes "
               f"(< −0.01 N) the ANCF-ALE tether carries no tension (least element force < 1 mN) at "
               f"{frac_free:.0%} of the samples, an element is slack (zero force) at {frac:.0%}. Same objective, "
               f"tension bounded "
               f"everywhere (`paper-5.2.1-optimal-bounded`): largest station-keeping shortfall "
               f"{fmt_quantity(short_b, 'm')} (classical: {fmt_quantity(shortfall_classic, 'm')}), {nb} slack→taut transitions",
               _verdict(t_low < 0.0, frac_free >= 0.9, short_b < 0.1),
               "dumbbell tension < 0 somewhere; ANCF-ALE without tension at ≥ 90 % of those samples; bounded "
               "plan: shortfall < 0.1 m",
               {"dumbbell_min_n": t_low, "slack_fraction_where_pushing": frac,
                "no_tension_fraction_where_pushing": frac_free, "bounded_shortfall_m": short_b,
                "bounded_transitions": nb})


def claims_522(b: dict, runs: dict) -> list[Row]:
    """Sec. 5.2.2 (improved profile): no rebound, tension, swing, and the comparison with 5.2.1."""
    ancf, db = b.get(("paper-5.2.2-improved", "ancf")), b.get(("paper-5.2.2-improved", "dumbbell"))
    if ancf is None or db is None:
        return []
    ma, md = ancf.metrics, db.metrics
    td = ma["deployment_end_s"]
    rows = []
    na = _sk_slack_transitions(ma)
    rows.append(Row("5.2.2", "no rebound in station keeping (Fig. 16)", "none",
                    f"ANCF-ALE {na} slack→taut transitions after t_d", _verdict(na == 0), "0 transitions",
                    {"ancf_transitions": na}))
    tmin = float(min(np.min(ancf.series["tension_master"]), np.min(ancf.series["tension_subsatellite"])))
    nslack = int(np.count_nonzero(ancf.series["slack_elements"] > 0))
    ev = runs.get(("paper-5.2.2-improved", "ancf"))
    ev = ev.slack_events if ev is not None else None
    rows.append(Row("5.2.2", "tension above zero throughout deployment and station keeping (Fig. 20)", "> 0 throughout",
                    f"smallest end tension {fmt_quantity(tmin, 'N')}; samples with a slack element {nslack}; "
                    f"slack events at the 0.1 s control steps {ev if ev is not None else '–'}",
                    _verdict(tmin > 0.0, nslack == 0, ev in (0, None)),
                    "min tension > 0, no slack element at any output sample or control step",
                    {"min_tension_n": tmin, "slack_samples": nslack, "slack_events": ev}))
    rows += _deployment_rows("5.2.2", ancf, db, 230.0)[1:]
    before = (db.t < td) & (db.t >= td - 5.0)
    after = (db.t >= td + 10.0) & (db.t <= td + 500.0)
    t_before = float(np.max(db.series["tension_master"][before])) if np.any(before) else math.nan
    t_after = float(np.mean(db.series["tension_master"][after])) if np.any(after) else math.nan
    rows.append(Row("5.2.2", "dumbbell tension drop at the end of the deployment (Fig. 20)",
                    "0.168 N → 0.09 N near 3000 s",
                    f"{fmt_quantity(t_before, 'N')} → {fmt_quantity(t_after, 'N')} at {fmt_quantity(td, 's')}",
                    _verdict(within(t_before, 0.168), within(t_after, 0.09)), f"each within ±{ABOUT:.0%}",
                    {"before_n": t_before, "after_n": t_after}))
    ta, tref = ancf.series["tension_master"], on_grid(ancf, db, "tension_master")
    win = (ancf.t >= td) & (ancf.t <= td + 100.0)
    t_low = float(np.min(ta[win])) if np.any(win) else math.nan
    t_set = settle_time(ancf.t, ta, tref, td)
    rows.append(Row("5.2.2", "ANCF-ALE tension drops to 0.05 N, settles within ≈ 30 s (Fig. 20)", "0.05 N, ≈ 30 s",
                    f"minimum {fmt_quantity(t_low, 'N')} in [t_d, t_d + 100 s]; within ±{SETTLE_FRACTION:.0%} of the dumbbell "
                    f"after {fmt_quantity(t_set, 's')}",
                    _verdict(within(t_low, 0.05, 0.3), t_set <= 60.0),
                    "minimum within ±30 % of 0.05 N; settled within 60 s (1 Hz samples)",
                    {"min_n": t_low, "settle_s": t_set}))
    oa, od = b.get(("paper-5.2.1-optimal", "ancf")), b.get(("paper-5.2.1-optimal", "dumbbell"))
    if oa is not None and od is not None:
        sw = {k: v.metrics["swing"]["station_keeping_in_plane_amplitude_deg"] for k, v in
              (("ia", ancf), ("id", db), ("oa", oa), ("od", od))}
        rows.append(Row("5.2.2", "station-keeping in-plane swing smaller than under the optimal profile (Fig. 19)",
                        "smaller", f"ANCF-ALE {fmt_quantity(sw['ia'], 'deg', 5)} vs {fmt_quantity(sw['oa'], 'deg', 5)} (optimal); "
                        f"dumbbell {fmt_quantity(sw['id'], 'deg', 5)} vs {fmt_quantity(sw['od'], 'deg', 5)}",
                        _verdict(sw["ia"] < SMALLER * sw["oa"]),
                        f"ANCF-ALE improved < {SMALLER:g} × optimal (the paper's claim is on the flexible "
                        f"model; the dumbbells are shown for reference)", sw))
        sk_i, sk_o = ancf.t >= td, oa.t >= oa.metrics["deployment_end_s"]
        dev_i = nanmax_abs(angle_difference_deg(ancf.series["in_plane_angle"],
                                                on_grid(ancf, db, "in_plane_angle")), sk_i)
        dev_o = nanmax_abs(angle_difference_deg(oa.series["in_plane_angle"], on_grid(oa, od, "in_plane_angle")), sk_o)
        rows.append(Row("5.2.2", "ANCF-ALE vs dumbbell angle deviation smaller than under the optimal profile",
                        "apparently smaller than in Fig. 13",
                        f"max |Δθ| in station keeping {fmt_quantity(dev_i, 'deg', 3)} vs {fmt_quantity(dev_o, 'deg', 3)} (optimal)",
                        _verdict(dev_i < SMALLER * dev_o), f"improved < {SMALLER:g} × optimal",
                        {"improved_deg": dev_i, "optimal_deg": dev_o}))
    return rows


def claims_53(b: dict, runs: dict) -> list[Row]:
    """Sec. 5.3 (attachment offsets, rigid satellites): attitude under both profiles."""
    opt, imp = b.get(("paper-5.3-optimal", "ancf")), b.get(("paper-5.3-improved", "ancf"))
    if opt is None or imp is None:
        why = "; ".join(sorted({r.message for k, r in runs.items() if k[0].startswith("paper-5.3") and not r.ok}))
        return [Row("5.3", "attitude: tumbling under the optimal profile, small periodic motion under the improved "
                    "(Figs. 21–24)", "tumbling vs small periodic", f"not run: {why or 'no bags'}", "not run",
                    "needs rigid satellites with attachment offsets", {})]
    amp, rate = {}, {}
    for name, bag in (("optimal", opt), ("improved", imp)):
        t_d = bag.metrics["deployment_end_s"]
        amp[name], rate[name] = {}, {}
        for who, body in (("master", bag.master), ("subsatellite", bag.subsatellite)):
            q = body.quaternion[body.t >= t_d]
            amp[name][who] = float(np.max(attitude_angle_deg(q))) if q.size else math.nan
            speed = np.linalg.norm(body.angular_velocity, axis=1)
            rate[name][who] = float(np.max(speed)) if speed.size else math.nan
    big = max(amp["optimal"].values())
    small = max(amp["improved"].values())
    ratio = min(rate["optimal"][who] / rate["improved"][who] for who in ("master", "subsatellite"))
    return [Row("5.3", "attitude: tumbling under the optimal profile, small periodic motion under the improved "
                "(Figs. 21–24)", "tumbling vs small periodic",
                f"largest rotation from the orbital frame in station keeping: optimal {fmt_quantity(big, 'deg')}, "
                f"improved {fmt_quantity(small, 'deg')}; peak body rate (master, subsatellite): optimal "
                f"{fmt_quantity(rate['optimal']['master'], 'rad/s')}, {fmt_quantity(rate['optimal']['subsatellite'], 'rad/s')}; "
                f"improved {fmt_quantity(rate['improved']['master'], 'rad/s')}, "
                f"{fmt_quantity(rate['improved']['subsatellite'], 'rad/s')}",
                _verdict(big > 90.0, small < 0.3 * big, ratio > 10.0),
                "optimal > 90 deg (tumbling); improved < 30 % of it; peak rates ≥ 10× the improved's",
                {"rotation_deg": amp, "peak_rate_rad_s": rate})]


def all_claims(bags: dict, runs: dict, sections) -> list[Row]:
    """The table rows of the selected sections."""
    rows = []
    for s in sections:
        rows += {"5.1.1": lambda: claims_511(bags), "5.1.2": lambda: claims_512(bags),
                 "5.2.1": lambda: claims_521(bags), "5.2.2": lambda: claims_522(bags, runs),
                 "5.3": lambda: claims_53(bags, runs)}[s]()
    return rows
