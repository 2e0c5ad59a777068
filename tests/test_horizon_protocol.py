"""The winch-command horizon on the graph: a lockstep dynamics node applies each period
of a horizon message (tss_msgs/WinchCommand.msg) at its own period, refuses and logs a
bad period inside a horizon while the rest applies, and runs from three messages."""

from __future__ import annotations

import time

import numpy as np
import pytest

from rosproc import NodeProcess

PERIOD, H = 0.1, 10


def requested(k: int) -> float:
    """Velocity asked for period k [m/s]: period 5 NaN, period 6 over the 10 m/s limit."""
    return {5: float("nan"), 6: 50.0}.get(k, 0.5 + 0.01 * k)


def test_horizon_periods_apply_at_their_periods_and_bad_ones_are_refused(tmp_path, module_domain):
    import rclpy
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock
    from tss_msgs.msg import TetherState, WinchCommand

    from tss_dynamics import convert

    dyn = NodeProcess("tss_dynamics.dynamics_node",
                      {"scenario": "smoke", "model": "dumbbell", "lockstep": True, "end_time_s": 3.0,
                       "publish_rate_hz": 10.0}, module_domain, tmp_path / "dyn.log")
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=module_domain)
    node = rclpy.create_node("horizon_winch", context=ctx)
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    pub = node.create_publisher(WinchCommand, "/tss/winch/command", qos)
    states, sent = [], set()
    node.create_subscription(TetherState, "/tss/tether/state", states.append, qos)

    def on_clock(msg):
        m = int(round((msg.clock.sec + 1e-9 * msg.clock.nanosec) / PERIOD)) // H
        if m in sent or m >= 3:
            return
        sent.add(m)
        v = [requested(k) for k in range(m * H, (m + 1) * H)]
        pub.publish(convert.winch_command(m * H * PERIOD, v[0], 0.0, PERIOD, v, [0.0] * H))

    node.create_subscription(Clock, "/clock", on_clock, qos)
    ex = rclpy.executors.SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    end = time.monotonic() + 120
    while dyn.proc.poll() is None and time.monotonic() < end:
        ex.spin_once(timeout_sec=0.05)
    for _ in range(10):
        ex.spin_once(timeout_sec=0.05)
    node.destroy_node()
    ctx.try_shutdown()
    assert dyn.proc.returncode == 0, dyn.log()
    assert sent == {0, 1, 2}
    log = dyn.log()
    assert "t = 0.500 s rejected" in log and "not a finite number" in log
    assert "t = 0.600 s rejected" in log and "exceeds" in log
    assert log.count("rejected") == 2
    v = {int(round((s.header.stamp.sec + 1e-9 * s.header.stamp.nanosec) / PERIOD)): s.deployment_velocity
         for s in states}
    assert sorted(v) == list(range(0, 31))
    for k in range(30):  # the state at the end of period k flies period k's command
        expect = requested(4) if k in (5, 6) else requested(k)   # refused: hold period 4's
        assert v[k + 1] == pytest.approx(expect, abs=1e-12), k
    assert np.all(np.isfinite(list(v.values())))
