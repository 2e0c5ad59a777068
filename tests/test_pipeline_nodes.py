"""A piece of the mission pipeline (issue 14): a subscription's backlog taken in one call
(tss_common.ros.take_pending, used by the dynamics node for its commands and by the
recorder)."""

from __future__ import annotations

import time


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
