"""Replay, resimulation and fault handling on mission bags:
- replay republishes every message (a second recorder records it back, byte for byte);
- --resimulate reproduces the recorded run from its winch commands;
- a recorder killed with SIGKILL leaves a bag that bagio recovers and reads;
- a NaN / over-limit command is refused and the run goes on, and the run is then
  reported as failed (exit code, summary, bag custom_data);
- a dynamics solver failure ends the run with a clear message and a readable bag.
"""

from __future__ import annotations

import os
import signal
import time

import numpy as np
import pytest
import yaml

from rosproc import NodeProcess, wait_until
from tss_bringup.bagio import bag_topics, custom_data, iter_raw_messages, read_messages, recover_bag
from tss_bringup.mission import run_mission
from tss_bringup.replay import replay, resimulate


@pytest.fixture(scope="module")
def smoke_bag(tmp_path_factory, module_domain):
    bag = tmp_path_factory.mktemp("replay") / "smoke"
    out = run_mission("smoke", bag, domain_id=module_domain, show_progress=False)
    assert not out["failure"], out
    return bag


def scenario_file(tmp_path, name, doc) -> str:
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(doc))
    return str(path)


def test_replay_republishes_every_message(smoke_bag, tmp_path, module_domain):
    import rclpy

    out = tmp_path / "replayed"
    rec = NodeProcess("tss_bringup.recorder_node", {"bag": str(out)}, module_domain, tmp_path / "rec.log")
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=module_domain)
    try:
        counts = replay(smoke_bag, rate=0.0, context=ctx, wait_for_subscribers=1)
    finally:
        ctx.try_shutdown()
    assert rec.stop() == 0, rec.log()  # the recorder takes what is queued for it before it closes
    recorded = {t: i.count for t, i in bag_topics(smoke_bag).items()}
    assert counts == recorded
    again = {t: i.count for t, i in bag_topics(out).items() if i.count}
    assert again == recorded
    for topic in ("/tss/tether/state", "/tss/winch/command"):
        a = [d for t, _, d in iter_raw_messages(smoke_bag) if t == topic]
        b = [d for t, _, d in iter_raw_messages(out) if t == topic]
        assert a == b, topic


def test_resimulate_reproduces_the_run(smoke_bag, module_domain):
    out = resimulate(smoke_bag, domain_id=module_domain)
    assert out["states_compared"] == out["states_recorded"] > 100
    assert out["reproduced"], out
    assert out["max_distance_error_m"] <= 1e-6 and out["max_node_position_error_m"] <= 1e-6


def test_recorder_killed_with_sigkill_leaves_a_recoverable_bag(tmp_path, module_domain):
    bag = tmp_path / "killed"
    rec = NodeProcess("tss_bringup.recorder_node", {"bag": str(bag), "chunk_size": 4096}, module_domain,
                      tmp_path / "rec.log")
    dyn = NodeProcess("tss_dynamics.dynamics_node",
                      {"scenario": "smoke", "model": "dumbbell", "lockstep": False, "min_subscribers": 1,
                       "real_time_factor": 50.0}, module_domain, tmp_path / "dyn.log")
    win = NodeProcess("tss_dynamics.winch_node", {"scenario": "smoke", "source": "scenario"}, module_domain,
                      tmp_path / "win.log")
    mcap = bag / "killed_0.mcap"
    assert wait_until(lambda: mcap.exists() and mcap.stat().st_size > 40_000, 60.0), rec.log() + dyn.log()
    os.kill(rec.proc.pid, signal.SIGKILL)
    rec.proc.wait()
    dyn.stop()
    win.stop()
    assert not (bag / "metadata.yaml").exists()
    counts = recover_bag(bag, tmp_path / "recovered")
    assert counts["/tss/tether/state"] > 10
    states = [m.msg for m in read_messages(tmp_path / "recovered", ["/tss/tether/state"])]
    assert len(states) == counts["/tss/tether/state"]
    ts = [s.header.stamp.sec + 1e-9 * s.header.stamp.nanosec for s in states]
    assert np.all(np.diff(ts) > 0)


def test_bad_winch_commands_are_refused_the_run_goes_on_and_fails(tmp_path, module_domain):
    # a table whose middle asks for 25 m/s (limit 10 m/s): the winch refuses those
    # commands and holds; the dynamics never sees anything over the limit; the run
    # flies to its end but is a failure (the tether is not where the profile says)
    path = scenario_file(tmp_path, "overlimit", {
        "base": "smoke", "model": "dumbbell", "end_time_s": 60.0,
        "deployment": {"kind": "table", "table": [[0.0, 0.5], [20.0, 0.5], [20.1, 25.0], [30.0, 25.0],
                                                  [30.1, 0.2]]}})
    bag = tmp_path / "bag"
    out = run_mission(path, bag, domain_id=module_domain, show_progress=False)
    assert out["failure"].startswith("the winch refused"), out["failure"]
    assert out["nodes"]["winch"]["refused"] > 50
    cmds = [m.msg for m in read_messages(bag, ["/tss/winch/command"])]
    assert max(c.velocity for c in cmds) <= 10.0
    states = [m.msg for m in read_messages(bag, ["/tss/tether/state"])]
    assert states[-1].header.stamp.sec == 60
    log = (bag.parent / "bag.stats" / "winch.log").read_text()
    assert "refused" in log and "exceeds" in log


def test_dynamics_rejects_nan_and_over_limit_commands(tmp_path, module_domain):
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
    node = rclpy.create_node("bad_winch", context=ctx)
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    pub = node.create_publisher(WinchCommand, "/tss/winch/command", qos)
    states = []
    node.create_subscription(TetherState, "/tss/tether/state", states.append, qos)

    def on_clock(msg):
        t = msg.clock.sec + 1e-9 * msg.clock.nanosec
        k = int(round(t / 0.1))
        v = {5: float("nan"), 6: 50.0}.get(k, 0.5)   # period 5: NaN, period 6: over the limit
        pub.publish(convert.winch_command(k * 0.1, v, 0.0))

    node.create_subscription(Clock, "/clock", on_clock, qos)
    ex = rclpy.executors.SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    end = time.monotonic() + 60
    while dyn.proc.poll() is None and time.monotonic() < end:
        ex.spin_once(timeout_sec=0.05)
    for _ in range(10):
        ex.spin_once(timeout_sec=0.05)
    node.destroy_node()
    ctx.try_shutdown()
    assert dyn.proc.returncode == 0, dyn.log()
    log = dyn.log()
    assert "t = 0.500 s rejected" in log and "not a finite number" in log
    assert "t = 0.600 s rejected" in log and "exceeds" in log
    v = {round(s.header.stamp.sec + 1e-9 * s.header.stamp.nanosec, 3): s.deployment_velocity for s in states}
    assert v[3.0] == pytest.approx(0.5) and all(np.isfinite(list(v.values())))
    assert max(v.values()) <= 10.0


def test_solver_failure_ends_the_run_cleanly_with_a_readable_bag(tmp_path, module_domain):
    # retrieve 10 m of tether at 1 m/s for 20 s: the dumbbell reaches zero length at
    # t = 10 s, where its equations are singular and the model raises SolverFailure
    path = scenario_file(tmp_path, "crash", {
        "base": "smoke", "model": "dumbbell", "end_time_s": 30.0,
        "deployment": {"kind": "table", "table": [[0.0, -1.0], [30.0, -1.0]]}})
    bag = tmp_path / "bag"
    out = run_mission(path, bag, domain_id=module_domain, show_progress=False)
    assert "dynamics node exited with code 1" in out["failure"]
    log = (bag.parent / "bag.stats" / "dynamics.log").read_text()
    assert "solver failure" in log
    states = [m.msg for m in read_messages(bag, ["/tss/tether/state"])]
    assert 5 < len(states) and states[-1].header.stamp.sec < 11
    assert out["nodes"]["dynamics"]["failure"].startswith("solver failure")
    meta = custom_data(bag)  # the reason is in the bag's metadata too (issue 13, item 5)
    assert meta["outcome"] == "failed" and meta["failure"] == out["failure"]
