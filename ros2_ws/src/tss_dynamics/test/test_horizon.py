"""The winch-command horizon protocol (tss_dynamics.horizon) and the runner's horizons:
which periods a message covers, when /clock is due, and that the offline runner hands
out the same commands per horizon as per period; each model's probe equals its
snapshot's."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tss_common.scenario import load_scenario
from tss_dynamics import horizon, runner
from tss_dynamics.interface import probe_of
from tss_dynamics.models import make_model


def test_unpack_single_command_and_horizon():
    assert horizon.unpack(7, 0.5, -0.1, [], []) == [(7, 0.5, -0.1)]
    got = horizon.unpack(20, 0.5, 0.0, [0.5, 0.6, 0.7], [0.0, 1.0, -1.0])
    assert got == [(20, 0.5, 0.0), (21, 0.6, 1.0), (22, 0.7, -1.0)]
    with pytest.raises(ValueError, match="3 velocities has 2 accelerations"):
        horizon.unpack(0, 0.5, 0.0, [0.5, 0.6, 0.7], [0.0, 1.0])


def test_horizon_periods_and_clock_instants():
    assert list(horizon.horizon_periods_of(2, 10, 1000)) == list(range(20, 30))
    assert list(horizon.horizon_periods_of(99, 10, 995)) == list(range(990, 995))  # the short last one
    assert horizon.period_count(300.0, 0.1) == 3000 and horizon.period_count(20.25, 0.1) == 203
    assert horizon.periods_per_horizon(1.0, 0.1) == 10 and horizon.periods_per_horizon(1.0, 1.0) == 1
    assert horizon.periods_per_horizon(0.01, 0.1) == 1   # at least one period
    due = [k for k in range(0, 31) if horizon.clock_due(k, 10, 5, 27)]
    assert due == [0, 5, 10, 15, 20, 25, 27, 28, 29, 30]


@pytest.mark.parametrize("periods", [1, 7, 10])
def test_runner_horizons_carry_the_per_period_commands(periods):
    sc = load_scenario("smoke", {"model": "dumbbell", "winch": {"horizon_s": 0.1 * periods}})
    horizons, commands = [], []
    summary = runner.run(sc, on_horizon=horizons.append, end_time=20.25,
                         on_command=lambda t, v, a: commands.append((t, v, a)))
    flat = [(c.t, c.velocity, c.acceleration) for h in horizons for c in h]
    assert flat == commands and summary.steps == len(commands) == 203
    period = sc.winch.control_period_s
    for h in horizons:  # each horizon starts on a multiple of H periods and is consecutive
        k0 = round(h[0].t / period)
        assert k0 % periods == 0 and len(h) == min(periods, 203 - k0)
        assert [round(c.t / period) for c in h] == list(range(k0, k0 + len(h)))


@pytest.mark.parametrize("model", ["ancf", "lumped", "dumbbell"])
def test_probe_is_the_snapshots_probe(model):
    # every control period of 70 s of the smoke pay-out, through an element insertion,
    # then 30 s of a winch stopped abruptly at full speed (the tether goes slack)
    sc = load_scenario("smoke")
    m = make_model(sc, model, initial_velocity=0.72)
    slack = []
    for k in range(1000):
        t = 0.1 * k
        v, a = (0.72 * (1.0 - t / 250.0), -0.72 / 250.0) if k < 700 else (0.0, 0.0)
        m.advance(t + 0.1, v, a)
        probe = m.probe()
        assert probe == probe_of(m.snapshot()), k
        slack.append(probe.slack_elements)
    assert math.isfinite(m.probe().tension)
    if model != "dumbbell":   # the rigid reference has no elements to insert or slacken
        assert m.insertions >= 1 and sum(n > 0 for n in slack[700:]) >= 100
