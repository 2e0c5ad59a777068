"""warm.load_kernels: the dynamics node's preload builds and steps every mission model at
rest without disturbing a real model built afterwards."""

from __future__ import annotations

import numpy as np
import pytest

from tss_common.scenario import load_scenario
from tss_dynamics.models import MISSION_MODELS, make_model
from tss_dynamics.warm import load_kernels


@pytest.mark.parametrize("model", MISSION_MODELS)
def test_load_kernels_flies_every_mission_model_at_rest_and_leaves_a_later_model_alone(model):
    sc = load_scenario("smoke")
    fresh = make_model(sc, model, initial_velocity=0.5)
    fresh.advance(sc.winch.control_period_s, 0.5, 0.0)
    assert load_kernels(sc, model) > 0.0
    later = make_model(sc, model, initial_velocity=0.5)
    later.advance(sc.winch.control_period_s, 0.5, 0.0)
    a, b = fresh.snapshot(), later.snapshot()
    assert np.array_equal(a.node_positions, b.node_positions)   # no state shared with the throwaway
    assert a.deployed_length == b.deployed_length
