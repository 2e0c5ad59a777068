"""``./tss replay BAG [--rate R]`` and ``./tss replay BAG --resimulate``.

Replay republishes every message of a bag, raw (the recorded CDR bytes), with the
recorded QoS (``/tss/plan`` latched) and the recorded timing: log times are
simulation time, so ``--rate 1`` replays at simulation speed, ``--rate 10`` ten times
faster and ``--rate 0`` as fast as possible.  ``/clock`` is replayed as recorded, so
nodes with ``use_sim_time`` follow the bag.

Resimulation starts a fresh dynamics node (lockstep, the bag's scenario and model),
answers its ``/clock`` with the winch commands recorded in the bag, records what it
publishes and reports how far the new tether states are from the recorded ones.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rosgraph_msgs.msg import Clock
from tss_msgs.msg import TetherState, WinchCommand

from tss_bringup.bagio import BagError, bag_topics, custom_data, iter_raw_messages, read_messages
from tss_bringup.mission import node_command
from tss_bringup.progress import Progress
from tss_bringup.recorder_node import import_message_type
from tss_common import ros, topics
from tss_dynamics import convert


ACK_TIMEOUT_S = 30.0
"""Wall time replay waits, per topic, for its reliable subscribers to acknowledge every message [s]."""


def replay(bag, rate: float = 1.0, context=None, wait_for_subscribers: int = 0,
           wait_timeout: float = 20.0, progress=None) -> dict:
    """Republish ``bag``; returns the number of messages published per topic.

    Parameters
    ----------
    bag : path
    rate : float
        Replay speed relative to the recorded (simulation) time; 0 = no waiting.
    context : rclpy.Context, optional
        Initialised context to publish in (default: rclpy's global, initialised here).
    wait_for_subscribers : int
        Before the first message, wait until every topic has this many subscribers.
    """
    bag = Path(bag)
    in_bag = bag_topics(bag)
    own = context is None
    if own:
        rclpy.init()
    node = rclpy.create_node("tss_replay", context=context)
    pubs = {}
    for name, info in in_bag.items():
        qos = ros.qos(1 if info.latched else 10000, latched=info.latched)
        pubs[name] = node.create_publisher(import_message_type(info.msgtype), name, qos)
    end = time.monotonic() + wait_timeout
    while wait_for_subscribers and time.monotonic() < end:
        if all(p.get_subscription_count() >= wait_for_subscribers for p in pubs.values()):
            break
        time.sleep(0.05)
    counts = {name: 0 for name in in_bag}
    total = sum(t.count for t in in_bag.values())
    start_wall = time.monotonic()
    first = None
    done = 0
    try:
        for topic, log_ns, data in iter_raw_messages(bag):
            if first is None:
                first = log_ns
            if rate > 0:
                due = start_wall + (log_ns - first) * 1e-9 / rate
                delay = due - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
            pubs[topic].publish(bytes(data))
            counts[topic] += 1
            done += 1
            if progress:
                progress(done / max(total, 1), f"{done}/{total} messages")
        unacked = [name for name, p in pubs.items()
                   if not p.wait_for_all_acked(rclpy.duration.Duration(seconds=ACK_TIMEOUT_S))]
        if unacked:
            print(f"replay: subscribers did not acknowledge every message on {', '.join(unacked)} "
                  f"within {ACK_TIMEOUT_S:.0f} s", file=sys.stderr)
    finally:
        node.destroy_node()
        if own:
            rclpy.shutdown()
    return counts


def resimulate(bag, domain_id: int | None = None, timeout_s: float = 60.0, progress=None) -> dict:
    """Feed the bag's winch commands to a fresh dynamics node; compare its tether states.

    Returns
    -------
    dict
        ``states`` compared, largest differences of distance [m], master tension [N]
        and node positions [m], and ``reproduced`` (all within 1e-6 m / 1e-6 N).
    """
    bag = Path(bag)
    meta = custom_data(bag)
    scenario, model = meta.get("scenario", ""), meta.get("model", "")
    if not scenario:
        raise BagError(f"{bag}: the bag does not name its scenario (custom_data.scenario)")
    recorded = {}
    commands = {}
    for m in read_messages(bag, [topics.TETHER_STATE, topics.WINCH_COMMAND]):
        st = m.msg.header.stamp
        t = round(st.sec + 1e-9 * st.nanosec, 9)
        if m.topic == topics.WINCH_COMMAND:
            c = m.msg   # a single command or a horizon (bags before horizons have no arrays)
            commands[t] = convert.winch_command(t, c.velocity, c.acceleration, getattr(c, "control_period", 0.0),
                                                getattr(c, "velocities", ()), getattr(c, "accelerations", ()))
        else:
            recorded[t] = m.msg
    env = dict(os.environ)
    if domain_id is not None:
        env["ROS_DOMAIN_ID"] = str(domain_id)
    env.pop("_ROS_WHEELS_BOOTSTRAP_COMPLETE", None)
    proc = subprocess.Popen(node_command("tss_dynamics.dynamics_node",
                                         {"scenario": scenario, "model": model, "lockstep": True,
                                          "min_subscribers": 1, "command_timeout_s": timeout_s}),
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain_id)
    node = rclpy.create_node("tss_resimulate", context=ctx)
    qos = ros.qos(10000)
    pub = node.create_publisher(WinchCommand, topics.WINCH_COMMAND, qos)
    fresh = {}
    node.create_subscription(TetherState, topics.TETHER_STATE,
                             lambda m: fresh.__setitem__(round(m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec, 9), m),
                             qos)

    def on_clock(msg):
        t = round(msg.clock.sec + 1e-9 * msg.clock.nanosec, 9)
        if t in commands:
            pub.publish(commands[t])

    node.create_subscription(Clock, topics.CLOCK, on_clock, qos)
    for topic in (topics.TETHER_NODES, topics.TETHER_MARKERS, topics.MASTER_STATE, topics.SUBSATELLITE_STATE):
        # the node starts once each state topic has a subscriber (min_subscribers)
        node.create_subscription(import_message_type(ros.TOPICS[topic]), topic, lambda _: None, qos, raw=True)
    executor = SingleThreadedExecutor(context=ctx)
    executor.add_node(node)
    try:
        while proc.poll() is None:
            executor.spin_once(timeout_sec=0.1)
            if progress and recorded:
                progress(len(fresh) / len(recorded), f"{len(fresh)}/{len(recorded)} states")
        for _ in range(20):
            executor.spin_once(timeout_sec=0.05)
    finally:
        if proc.poll() is None:
            proc.terminate()
        log = proc.communicate()[0]
        node.destroy_node()
        ctx.try_shutdown()
    common = sorted(set(recorded) & set(fresh))
    if not common:
        raise BagError(f"the fresh dynamics node published no comparable state; its log:\n{log}")

    def pos(m):
        return np.array([[p.x, p.y, p.z] for p in m.node_positions])

    dd = max(abs(recorded[t].distance - fresh[t].distance) for t in common)
    dT = max(abs(recorded[t].tension_master - fresh[t].tension_master) for t in common)
    dp = max((np.max(np.abs(pos(recorded[t]) - pos(fresh[t]))) if len(recorded[t].node_positions)
              == len(fresh[t].node_positions) else float("inf")) for t in common)
    return {"states_recorded": len(recorded), "states_compared": len(common), "max_distance_error_m": dd,
            "max_tension_error_n": dT, "max_node_position_error_m": dp,
            "reproduced": len(common) == len(recorded) and dd <= 1e-6 and dT <= 1e-6 and dp <= 1e-6,
            "dynamics_exit_code": proc.returncode}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="tss replay", description=__doc__.split("\n")[0])
    ap.add_argument("bag", type=Path)
    ap.add_argument("--rate", type=float, default=1.0, help="speed relative to simulation time; 0 = no waiting")
    ap.add_argument("--resimulate", action="store_true",
                    help="feed the recorded winch commands to a fresh dynamics node and compare")
    ap.add_argument("--wait-for-subscribers", type=int, default=0,
                    help="start once every topic has this many subscribers")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    prog = Progress("replay" if not args.resimulate else "resimulate")
    try:
        if args.resimulate:
            out = resimulate(args.bag, progress=prog)
        else:
            out = replay(args.bag, args.rate, wait_for_subscribers=args.wait_for_subscribers, progress=prog)
    except BagError as exc:
        print(f"tss replay: {exc}", file=sys.stderr)
        return 1
    prog.done()
    if args.json:
        print(json.dumps(out))
    elif args.resimulate:
        for k, v in out.items():
            print(f"{k}: {v}")
    else:
        for topic, n in sorted(out.items()):
            print(f"  {topic:28s} {n:8d} republished")
    if args.resimulate and not out["reproduced"]:
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
