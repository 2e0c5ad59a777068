"""Pieces of the mission pipeline (issue 14): a subscription's backlog taken in one call
(tss_common.ros.take_pending, used by the dynamics node for its commands and by the
recorder), and the nodes' spin loop (tss_common.ros.spin) in either executor."""

from __future__ import annotations

import time

import pytest


def test_take_pending_returns_the_backlog_in_order_up_to_the_limit(module_domain):
    import rclpy
    from rclpy.duration import Duration
    from rclpy.serialization import deserialize_message
    from rosgraph_msgs.msg import Clock

    from tss_common.ros import qos, take_pending
    from tss_dynamics import cdr

    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=module_domain)
    try:
        node = rclpy.create_node("take_pending_test", context=ctx)
        pub = node.create_publisher(Clock, "/take_pending_test", qos(100))
        sub = node.create_subscription(Clock, "/take_pending_test", lambda _: None, qos(100), raw=True)
        deadline = time.monotonic() + 60.0   # discovery: wait on the match (generously), not a fixed sleep
        while not (pub.get_subscription_count() and sub.get_publisher_count()) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert pub.get_subscription_count() and sub.get_publisher_count(), "never matched"
        for k in range(20):
            pub.publish(cdr.clock(float(k)))
        assert pub.wait_for_all_acked(Duration(seconds=30))   # all 20 are in the reader's queue
        first = take_pending(sub, limit=5)
        rest = take_pending(sub)
        assert all(isinstance(d, bytes) for d in first + rest)   # raw: the CDR bytes as sent
        stamps = [deserialize_message(d, Clock).clock.sec for d in first + rest]
        assert stamps == list(range(20))
        assert len(first) == 5 and take_pending(sub) == []
        node.destroy_node()
    finally:
        ctx.try_shutdown()


@pytest.mark.parametrize("kind", ["events", "single"])
def test_spin_serves_timers_and_ends_with_the_exit_code_a_callback_set(kind, module_domain):
    """A node's timer runs in the loop, the exit code it sets ends the loop as
    SystemExit(code), and an exception raised in a callback comes out of the loop."""
    import rclpy

    from tss_common.ros import make_executor, spin

    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=module_domain)
    try:
        node = rclpy.create_node(f"spin_test_{kind}", context=ctx)
        node.exit_code, ticks = None, []

        def tick():
            ticks.append(time.monotonic())
            if len(ticks) >= 5:
                node.exit_code = 7
        ticker = node.create_timer(0.01, tick)
        with pytest.raises(SystemExit) as ended:
            spin(node, executor=make_executor(ctx, kind))
        assert ended.value.code == 7 and len(ticks) >= 5

        def boom():
            raise ZeroDivisionError("in a timer")
        node.destroy_timer(ticker)
        node.exit_code = None
        node.create_timer(0.01, boom)
        with pytest.raises(ZeroDivisionError):
            spin(node, executor=make_executor(ctx, kind))
        node.destroy_node()
    finally:
        ctx.try_shutdown()


def test_make_executor_refuses_an_unknown_kind_in_one_sentence():
    from tss_common.ros import EXECUTOR_ENV, make_executor

    with pytest.raises(ValueError, match=f"{EXECUTOR_ENV}='threads': use events or single"):
        make_executor(None, "threads")
