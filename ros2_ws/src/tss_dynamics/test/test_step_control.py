"""The ANCF-ALE step controller (tss_dynamics.step_control, physics.md §4 "Step control").

Unit level, against the rules the controller states:

* at the nominal step nothing ever changes the step (so the kernel keeps its Jacobian);
* a failure halves the step to the next power-of-two level, and that level holds for
  ``hold`` accepted steps before the next larger one is tried (a call never runs past
  the hold);
* a growth whose first step fails doubles the hold, one that holds halves it again;
* a failure below ``min_step`` is refused.

In a run (the 100 m snap case of test_slack_models_agree: 6 m of slack, snap taut at
t ~ 48 s, rebound): every kernel call obeys those rules, the step level changes only
at a failure (down) or after a kept hold (one level up), and the snap agrees with a run at half the nominal step (first snap
within 0.1 s, peak tension within 2 %, largest distance within 1 cm).
"""

import numpy as np
import pytest

import tss_dynamics.ancf as ancf
from tss_common.scenario import load_scenario
from tss_dynamics.integrator import STATUS_FAILED, ST_STEPS
from tss_dynamics.models import make_model
from tss_dynamics.step_control import StepController

H = 0.05


def test_nominal_step_never_changes():
    c = StepController(H, 1e-5)
    for _ in range(100):
        h, n, nrun = c.plan(0.1)
        assert (h, n, nrun) == (H, 2, 2)
        c.accepted(nrun)
    assert c.level == 0


def test_failure_halves_and_the_level_holds():
    c = StepController(H, 1e-5, base_hold=8)
    c.failed(H)
    assert c.h == H / 2
    accepted = 0
    while c.level == 1:
        h, n, nrun = c.plan(0.1)
        assert h == H / 2 and n == 4
        assert nrun <= 8 - accepted        # a call never runs past the hold
        c.accepted(nrun)
        accepted += nrun
    assert accepted == 8 and c.level == 0


def test_failed_growth_doubles_the_hold_and_a_kept_growth_halves_it():
    c = StepController(H, 1e-5, base_hold=4, max_hold=16)
    c.failed(H)                  # level 1
    c.failed(H / 2)              # level 2
    c.accepted(4)                # hold kept: grow to level 1
    assert c.level == 1 and c.grown
    c.failed(H / 2)              # the grown step fails at once
    assert c.level == 2 and c.hold == 8
    c.accepted(8)
    c.failed(H / 2)
    assert c.hold == 16
    c.accepted(16)
    c.failed(H / 2)
    assert c.hold == 16          # capped at max_hold
    c.accepted(16)               # grow to level 1 ...
    c.accepted(1)                # ... and its first step holds: hold halves
    assert c.level == 1 and c.hold == 8


def test_partial_period_step_is_halved_from_the_step_actually_tried():
    c = StepController(H, 1e-5)
    h, n, _ = c.plan(0.03)       # the end of a period: one step of 0.03 s
    assert (h, n) == (pytest.approx(0.03), 1)
    c.failed(h)
    assert c.h <= 0.015


def test_failure_below_min_step_is_refused():
    c = StepController(H, H / 4)
    c.failed(H)
    c.failed(H / 2)
    with pytest.raises(ValueError, match="below min_step"):
        c.failed(H / 4)


def test_bad_settings_are_refused():
    with pytest.raises(ValueError, match="min_step"):
        StepController(H, 2 * H)
    with pytest.raises(ValueError, match="base_hold"):
        StepController(H, 1e-5, base_hold=0)


def snap_case(step: float) -> dict:
    sc = load_scenario("default", {
        "deployment": {"kind": "constant", "velocity_m_s": 0.0},
        "initial": {"length_m": 100.0, "separation_rate_m_s": 0.2},
        "integrator": {"step_s": step},
        "tether": {"youngs_modulus_pa": 1e11, "damping_n_s": 100.0,
                   "element_length_m": 25.0, "insert_length_m": 37.5}})
    m = make_model(sc, "ancf", initial_velocity=0.5)
    rows = []
    for k in range(1, 801):
        t = 0.1 * k
        m.advance(t, 0.5 if t <= 20.0 + 1e-9 else 0.0)
        s = m.snapshot()
        rows.append((t, s.tension_subsatellite, max(s.tension_master, s.tension_subsatellite),
                     s.distance))
    r = np.array(rows)
    after = r[:, 0] > 22.0
    return {"first_snap": float(r[after & (r[:, 1] > 1.0), 0][0]), "peak": float(r[:, 2].max()),
            "dmax": float(r[:, 3].max()), "model": m}


@pytest.fixture(scope="module")
def logged_run():
    """The snap case at the nominal step, every kernel call logged: (h, n, status, done,
    the controller's level when it planned the call)."""
    calls, levels = [], []
    kernel, plan = ancf.hht_steps_entry, StepController.plan

    def logged(sys, state, t0, h, nrun, ctl, fac, stats):
        status = kernel(sys, state, t0, h, nrun, ctl, fac, stats)
        calls.append((h, nrun, status, int(stats[ST_STEPS]), levels[-1]))
        return status

    def logged_plan(self, remaining):
        levels.append(self.level)
        return plan(self, remaining)

    ancf.hht_steps_entry, StepController.plan = logged, logged_plan
    try:
        run = snap_case(H)
    finally:
        ancf.hht_steps_entry, StepController.plan = kernel, plan
    return run, calls


def test_run_changes_step_only_at_failures_and_after_the_hold(logged_run):
    """The controller's level (h = step / 2**level; a period's last steps may be shorter
    than their level's, so the level is logged, not inferred from h) goes down (a
    smaller step) only at a failure, which halves the failed step at least, and up only
    by one level after ``base_hold`` accepted steps at its level."""
    _, calls = logged_run
    failures = sum(1 for c in calls if c[2] == STATUS_FAILED)
    assert failures > 0                   # the snap is resolved by smaller steps
    hold = StepController(H, 1e-5).base_hold
    held, growths = 0, 0
    for (h0, _, st0, done0, l0), (h1, _, _, _, l1) in zip(calls, calls[1:]):
        assert h0 <= H / 2 ** l0 * (1 + 1e-9)   # never above its level's step
        held += done0
        if st0 == STATUS_FAILED:
            assert h1 <= 0.5 * h0 * (1 + 1e-9)
            held = 0
        elif l1 > l0:
            raise AssertionError(f"the step fell from level {l0} to {l1} without a failure")
        if l1 < l0:                       # a growth: one level, after the hold
            assert l1 == l0 - 1 and st0 != STATUS_FAILED
            assert held >= hold
            growths += 1
        if l1 != l0:
            held = 0
    assert growths > 0


def test_snap_agrees_with_half_the_step(logged_run):
    ref = snap_case(H / 2)
    run = logged_run[0]
    assert abs(run["first_snap"] - ref["first_snap"]) <= 0.1
    assert run["peak"] == pytest.approx(ref["peak"], rel=0.02)
    assert abs(run["dmax"] - ref["dmax"]) <= 0.01
