"""``./tss simulate --model lumped`` writes the same topics as the other models.

The smoke scenario (10 m -> 100 m, braking pay-out, brief slack after the stop) shortened
to 260 s and flown by the lumped-mass model into a bag; the bag is read back with
``rosbags``.  Checked against the model's own definitions: every TetherState says
``lumped``, its ``slack_elements`` is the number of segments with zero ``axial_force``
(the documented definition), node counts match the segments, and the deployed length
follows the table law's integral ``0.72 t - 0.72 t^2 / 500`` (tolerance 1e-9 m).
"""

import numpy as np
import pytest

from tss_bringup.bagio import bag_topics, read_messages
from tss_bringup.simulate import simulate
from tss_common.scenario import load_scenario


def test_lumped_model_bag(tmp_path):
    sc = load_scenario("smoke", {"model": "lumped", "end_time_s": 260.0})
    summary = simulate(sc, tmp_path / "smoke-lumped", "lumped")
    assert summary["success"], summary["failure"]
    topics = bag_topics(tmp_path / "smoke-lumped")
    for name in ("/tss/tether/state", "/tss/tether/nodes", "/tss/master/state",
                 "/tss/subsatellite/state", "/tss/winch/command", "/clock"):
        assert name in topics
    n = 0
    for m in read_messages(tmp_path / "smoke-lumped", ["/tss/tether/state"]):
        s = m.msg
        t = s.header.stamp.sec + 1e-9 * s.header.stamp.nanosec
        force = np.asarray(s.axial_force)
        assert s.model == "lumped"
        assert s.slack_elements == np.count_nonzero(force == 0.0)
        assert len(s.node_positions) == len(force) + 1 == len(s.node_arc_length)
        tt = min(t, 250.0)
        assert s.deployed_length == pytest.approx(10.0 + 0.72 * tt - 0.72 * tt * tt / 500.0,
                                                  abs=1e-9)
        n += 1
    assert n == 521
