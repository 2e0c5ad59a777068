"""tss_dynamics.warm: the set-up's warm-up reaches every kernel a run calls, and the
dynamics node's preload builds and steps every mission model at rest without disturbing
a real model built afterwards."""

from __future__ import annotations

import numpy as np
import pytest

from tss_common.scenario import load_scenario
from tss_dynamics.models import MISSION_MODELS, make_model
from tss_dynamics import cdr
from tss_dynamics.ancf_figures import peak_and_slack, watch_state
from tss_dynamics.element import interpolate_node
from tss_dynamics.warm import PATHS, load_kernels, warm_path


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


@pytest.mark.parametrize("label, model, overrides", PATHS)
def test_the_setup_warm_up_flies_every_path_through_an_insertion_with_the_runner_watch(label, model, overrides):
    """The cache ``./tss setup`` fills must hold the kernels of a node insertion and of
    the runner's watch, or the first mission compiles them silently (about 1 s)."""
    m = warm_path(load_scenario("smoke", overrides or None), model)
    assert m.insertions == 1
    if model == "ancf":
        assert interpolate_node.signatures and watch_state.signatures and peak_and_slack.signatures
    assert cdr._tangent_kernel().signatures   # the node poses of the output messages
