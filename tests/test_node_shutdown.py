"""A node stopped by a signal runs its shutdown hook with a live ROS context
(``tss_common.ros.run_node``) and can wait there until its last messages are
acknowledged (``tss_common.ros.flush_publishers``) instead of dropping what a slow reader
has not received yet: the mission runner stops the winch with SIGINT while the recorder
may still be behind it."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import textwrap
import time

from rosproc import node_env

NODE = textwrap.dedent('''
    import json, sys
    from pathlib import Path
    from rclpy.node import Node
    from std_msgs.msg import String
    from tss_common import ros

    OUT = Path(sys.argv[1])

    class Hooked(Node):
        def __init__(self):
            super().__init__("hooked")
            self.pub = self.create_publisher(String, "chatter", ros.qos(1000))
            self.sub = self.create_subscription(String, "chatter", lambda m: None, ros.qos(1000))
            self.create_timer(0.05, self.tick)
            self.sent = 0

        def tick(self):
            for _ in range(50):
                self.pub.publish(String(data="x" * 1000))
                self.sent += 1
            (OUT.parent / "ready").write_text("1")

        def on_shutdown(self):
            ok = self.context.ok()
            pending = ros.flush_publishers(self, [self.pub], 5.0)
            OUT.write_text(json.dumps({"context_ok": ok, "pending": pending, "sent": self.sent}))

    raise SystemExit(ros.run_node(Hooked, None, "hooked"))
''')


def test_a_signal_leaves_the_shutdown_hook_a_live_context(tmp_path, ros_domain):
    """SIGINT ends the spin; the hook then sees ``context.ok()``, and the flush finds
    the publisher's samples acknowledged by its reliable reader; the process exits 0.
    (Under rclpy's own signal handler the context was already shut down in the hook: the
    winch skipped its wait and went with commands the recorder had not received.)"""
    script = tmp_path / "hooked_node.py"
    script.write_text(NODE)
    out = tmp_path / "out.json"
    p = subprocess.Popen([sys.executable, str(script), str(out)], env=node_env(ros_domain),
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        deadline = time.monotonic() + 60.0
        while not (tmp_path / "ready").exists():
            assert p.poll() is None, p.stdout.read()
            assert time.monotonic() < deadline, "the node did not start within 60 s"
            time.sleep(0.05)
        p.send_signal(signal.SIGINT)
        rc = p.wait(30.0)
    finally:
        if p.poll() is None:
            p.kill()
    log = p.stdout.read()
    assert rc == 0, log
    result = json.loads(out.read_text())
    assert result["context_ok"] is True, log
    assert result["pending"] == 0, log
    assert result["sent"] >= 50


def test_the_planner_ends_on_sigint_and_dumps_its_stacks_on_request(tmp_path, ros_domain):
    """The planner node (no shutdown hook) handles its signals as every node does: SIGUSR1
    writes its threads' Python stacks into its log and it goes on serving (what the
    mission runner asks of a node that has not ended in time, before it kills it), and
    SIGINT then ends it with code 0 within its spin period, not after the runner's 15 s
    (a planner under rclpy's own handler once hung there until it was killed)."""
    log = tmp_path / "planner.log"
    cmd = [sys.executable, "-m", "tss_planner.planner_node", "--ros-args", "-p", "scenario:=smoke"]
    with open(log, "w") as out:
        p = subprocess.Popen(cmd, env=node_env(ros_domain), stdout=out, stderr=subprocess.STDOUT)
    try:
        deadline = time.monotonic() + 60.0
        while "serving" not in log.read_text():
            assert p.poll() is None, log.read_text()
            assert time.monotonic() < deadline, "the planner did not start within 60 s"
            time.sleep(0.05)
        p.send_signal(signal.SIGUSR1)
        deadline = time.monotonic() + 10.0
        while "Current thread" not in log.read_text():
            assert p.poll() is None, log.read_text()
            assert time.monotonic() < deadline, "no stack dump within 10 s"
            time.sleep(0.05)
        assert "in spin" in log.read_text()          # the main thread's stack, in the loop
        t0 = time.monotonic()
        p.send_signal(signal.SIGINT)
        rc = p.wait(30.0)
        took = time.monotonic() - t0
    finally:
        if p.poll() is None:
            p.kill()
    assert rc == 0, log.read_text()
    assert took < 5.0, (took, log.read_text())
