"""recorder_node: records every ``tss/*`` topic and ``clock`` of its namespace into a rosbag2 MCAP bag.

In the root namespace these are ``/tss/*`` and ``/clock``; a recorder in ``/<ns>``
records ``/<ns>/tss/*`` and ``/<ns>/clock`` and writes them with the namespace stripped
(``/tss/*``, ``/clock``), so every bag has the same topic names whatever namespace its
mission ran in, and replay, report and ``--resimulate`` read it unchanged (the namespace
goes into ``custom_data``).  Its log time is the simulation time of the ``clock`` of its
namespace, which it records anyway (see the end).

Subscriptions are raw (serialized CDR bytes go straight into the bag, nothing is
deserialized), reliable, with deep queues; topics that appear later are picked up by a
periodic graph scan.  A topic enters the bag as rosbag2 records it: with the QoS its
publishers offered and the type hash they reported (``get_publishers_info_by_topic``),
so its first messages wait in memory until a publisher is in the graph (a topic never
published goes in at close with no offered QoS).  The bag is closed on SIGINT / SIGTERM or when the node is shut
down; a recorder killed with SIGKILL leaves a file readable up to its last complete
chunk (``./tss bag recover``).

Parameters
----------
bag : str
    Bag directory to create.
topics_prefix : str
    Record topics starting with this (default ``tss/``: relative, in the node's
    namespace), plus the namespace's ``clock``.
scan_period_s : float
    Wall time between scans of the graph for new topics.
chunk_size : int
    MCAP chunk size [bytes] (the most a SIGKILL can lose).
stats_file : str
    If set, a JSON file with the messages recorded per topic, written at close.
scenario, model, scenario_file, run_id : str
    Written into the bag's ``custom_data`` (replay and report read them).

A recorder that cannot write (disk full, file-size limit) stops recording, closes what
it can, says so on stderr and in ``custom_data`` (``outcome: failed``, ``failure``) and
exits with code 4.  One stopped because its mission runner died (SIGTERM from the
kernel, see ``tss_common.ros``) closes the bag with ``outcome: failed`` too.

The log time of each message is the receive time on the simulation clock, so replay
follows simulation time: a ``/clock`` message is logged at its own time, every other
message at the latest ``/clock`` time the recorder has taken (0 before the first).  The
recorder reads that time from the ``/clock`` bytes it records (:func:`tss_dynamics.cdr.
leading_time_ns`) instead of running with ``use_sim_time``: rclpy's time source would
subscribe to ``/clock`` a second time and cost one more executor cycle per clock message.
"""

from __future__ import annotations

import json
import os
import signal
import struct
import sys
import time

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile
import importlib

from tss_bringup.bagio import BagError, BagWriter, qos_from_profile

from tss_common import ros
from tss_dynamics import cdr
from tss_common.ros import LATCHED_TOPICS as LATCHED, TOPICS, declare, guard_node, qos, run_node, take_pending

WRITE_FAILURE_EXIT = 4
"""Exit code of a recorder that could not write its bag."""


def import_message_type(msgtype: str):
    """The Python class of ``pkg/msg/Type``."""
    pkg, kind, name = msgtype.split("/")
    return getattr(importlib.import_module(f"{pkg}.{kind}"), name)


def qos_for(topic: str) -> QoSProfile:
    latched = topic in LATCHED
    return qos(1 if latched else 10000, latched=latched)


def runner_died(pid: int, wait_s: float = 0.5) -> bool:
    """Whether the parent ``pid`` is gone.  The kernel's parent-death signal comes when
    the runner's main thread ends, possibly while its other threads still exit, so the
    re-parenting is waited for a little."""
    end = time.monotonic() + wait_s
    while os.getppid() == pid:
        if time.monotonic() > end:
            return False
        time.sleep(0.02)
    return True


class RecorderNode(Node):
    """Raw-subscription recorder writing through :class:`tss_bringup.bagio.BagWriter`."""

    def __init__(self):
        super().__init__("recorder")
        declare(self, "bag", "bags/recording", "bag directory to create (must not exist or be empty)")
        declare(self, "topics_prefix", "tss/", "record the topics starting with this (relative: in the node's "
                "namespace), and the namespace's clock")
        declare(self, "scan_period_s", 0.2, "wall time between scans of the graph for new topics", unit="s",
                low=0.001)
        declare(self, "chunk_size", 256 * 1024, "MCAP chunk size, the most a SIGKILL can lose", unit="bytes",
                low=1)
        declare(self, "stats_file", "", "JSON file of the messages recorded per topic, written at close")
        declare(self, "scenario", "", "scenario name, written into the bag's custom_data")
        declare(self, "model", "", "dynamics model, written into the bag's custom_data")
        declare(self, "scenario_file", "", "scenario YAML path, written into the bag's custom_data")
        declare(self, "run_id", "", "mission run id, written into the bag's custom_data")
        p = self.get_parameter
        ns = self.get_namespace().rstrip("/")
        self.strip = ns  # wire name = self.strip + bag name, for the topics of the node's namespace
        self.prefix = self.resolve_topic_name(p("topics_prefix").value.rstrip("/") or "tss", only_expand=True) + "/"
        self.clock_topic = self.resolve_topic_name(ros.relative(ros.CLOCK), only_expand=True)
        self.parent = os.getppid()
        self.failure = ""
        self.sim_ns = 0  # the latest /clock time taken [ns]: the log time of what comes in
        self.writer = BagWriter(p("bag").value, chunk_size=int(p("chunk_size").value),
                                custom_data={"producer": "tss recorder_node", "scenario": p("scenario").value,
                                             "model": p("model").value, "scenario_file": p("scenario_file").value,
                                             "run_id": p("run_id").value, "namespace": ns or "/"})
        self.subs = {}
        self.types: dict[str, str] = {}  # keyed by wire name, as subs and pending
        self.pending: dict[str, list] = {}  # topic -> (log time, data) waiting for its publishers
        self.guard = None
        try:  # a signal during start-up invalidates the context: the bag is closed all the same
            self.guard = guard_node(self, [])
            for topic, msgtype in TOPICS.items():  # the mission's topics, before they even exist
                self.record(self.strip + topic, msgtype)
                if self.guard is not None:
                    self.guard.add(self.strip + topic)
            self.scan()
            # wall-clock timer, whatever use_sim_time says
            self.timer = self.create_timer(float(p("scan_period_s").value), self.scan,
                                           clock=Clock(clock_type=ClockType.STEADY_TIME))
        except Exception:
            self.on_shutdown()
            raise
        self.get_logger().info(f"recording {self.prefix}* and {self.clock_topic} into {self.writer.path}"
                               + (f" (as /tss/* and /clock: {ns} stripped)" if ns else ""))

    def scan(self) -> None:
        """Subscribe to every matching topic that appeared since the last scan."""
        for topic, types in self.get_topic_names_and_types():
            if topic not in self.subs and (topic.startswith(self.prefix) or topic == self.clock_topic):
                self.record(topic, types[0])
                if self.guard is not None:
                    self.guard.add(topic)
        for topic in list(self.pending):
            self.declare(topic)

    def record(self, topic: str, msgtype: str) -> None:
        """Subscribe to ``topic`` raw; it enters the bag once its publishers are known."""
        cls = import_message_type(msgtype)
        self.types[topic] = msgtype
        self.pending[topic] = []
        self.subs[topic] = self.create_subscription(
            cls, topic, lambda data, topic=topic: self.on_message(topic, data), qos_for(self.bag_name(topic)),
            raw=True)

    def bag_name(self, topic: str) -> str:
        """The name ``topic`` (fully qualified) has in the bag: the node's namespace stripped."""
        if self.strip and topic.startswith(self.strip + "/"):
            return topic[len(self.strip):]
        return topic

    def declare(self, topic: str, final: bool = False) -> bool:
        """Put ``topic`` into the bag with the QoS its publishers offered and the type
        hash they reported (as rosbag2 records them), and write what waited for that.
        Before any publisher is in the graph it waits, unless ``final`` (at close: the
        topic goes in with no offered QoS)."""
        if topic not in self.pending:
            return True
        try:
            infos = self.get_publishers_info_by_topic(topic)
        except Exception:  # at close after a signal the graph may be gone
            if not final:
                raise
            infos = []
        if not infos and not final:
            return False
        hashes = [str(i.topic_type_hash) for i in infos if str(i.topic_type_hash).startswith("RIHS")]
        name = self.bag_name(topic)
        self.writer.add_topic(name, self.types[topic], qos=[qos_from_profile(i.qos_profile) for i in infos],
                              type_hash=hashes[0] if hashes else "")
        for t, data in self.pending.pop(topic):
            self.writer.write(name, t, data)
        return True

    def on_message(self, topic: str, data: bytes) -> None:
        """Write ``data`` and the topic's messages queued behind it, in arrival order,
        a clock at its own time and the others at the simulation time of this receipt
        (:func:`tss_common.ros.take_pending`: one executor wait cycle per batch, not per
        message)."""
        if self.guard is not None:
            self.guard.check_topic(topic)
        if self.failure:
            return
        self._write_batch(topic, [data] + take_pending(self.subs[topic]))

    def _write_batch(self, topic: str, batch: list) -> None:
        """Write the serialized messages ``batch`` of ``topic``, oldest first (see
        :meth:`on_message`)."""
        if topic == self.clock_topic:
            stamped = [(self.clock_time(data), data) for data in batch]
        else:
            stamped = [(self.sim_ns, data) for data in batch]
        try:
            if self.declare(topic):
                name = self.bag_name(topic)
                for t, data in stamped:
                    self.writer.write(name, t, data)
            else:
                self.pending[topic].extend(stamped)
        except OSError as exc:
            n = sum(self.writer.counts.values())
            self.failure = (f"the recorder cannot write {self.writer.mcap_path} ({exc.strerror or exc}); "
                            f"recording stopped after {n} messages")
            raise SystemExit(WRITE_FAILURE_EXIT) from None

    def clock_time(self, data: bytes) -> int:
        """The simulation time of a serialized ``/clock`` message [ns], now the recorder's
        (one that is not plain CDR leaves it as it was)."""
        try:
            self.sim_ns = cdr.leading_time_ns(data)
        except (ValueError, struct.error):
            pass
        return self.sim_ns

    def drain_count(self) -> int:
        """Messages taken so far, written or waiting for their topic's publishers
        (:func:`tss_common.ros.spin_then_drain` drains until it stops changing)."""
        return sum(self.writer.counts.values()) + sum(len(q) for q in self.pending.values())

    def drained(self) -> bool:
        """True when nothing more can arrive: no publisher is left on any recorded topic
        and every subscription's queue, taken here directly, is empty (the drain of
        :func:`tss_common.ros.spin_then_drain` then ends without its quiet wait).

        A publisher of the mission waits until the recorder has acknowledged its samples
        before it goes (:func:`tss_common.ros.flush_publishers`), and an acknowledged sample
        is in the subscription's queue; so once the graph shows no publisher, what is
        queued is all there is.  A publisher that is still listed (one killed, until its
        lease runs out) keeps this False."""
        if self.failure:
            return False
        if any(self.count_publishers(sub.topic_name) for sub in self.subs.values()):
            return False
        taken = False
        for topic, sub in list(self.subs.items()):
            batch = take_pending(sub)
            if batch:
                taken = True
                self._write_batch(topic, batch)
        return not taken

    def on_shutdown(self) -> None:
        """Close the bag (also after SIGINT/SIGTERM) and say how it ended."""
        if self.writer.closed:
            return
        # the runner stops a run with SIGINT; any other end (its death's SIGTERM, the
        # executor's end) asks whether it is still there
        asked = getattr(self, "stop_signal", 0) == signal.SIGINT
        if not self.failure and self.get_parameter("run_id").value and not asked and runner_died(self.parent):
            self.failure = f"the mission runner (pid {self.parent}) died before the end of the run"
        if self.failure:
            self.writer.custom_data.update({"outcome": "failed", "failure": self.failure})
        closed = "bag closed"
        try:
            for topic in list(self.pending):
                self.declare(topic, final=True)
            self.writer.close()
        except (BagError, OSError) as exc:
            self.failure = self.failure or str(exc)
            closed = f"bag left unfinished ({exc})"
        stats = self.get_parameter("stats_file").value
        if stats:
            with open(stats, "w") as f:
                json.dump({"node": "recorder", "recorded": self.writer.counts, "failure": self.failure,
                           "cpu_s": time.process_time()}, f)
        # the context may already be shut down (signal): no rosout, plain stderr
        if self.failure:
            print(f"[recorder] error: {self.failure}", file=sys.stderr)
        print(f"[recorder] {closed}: {self.writer.path} ({sum(self.writer.counts.values())} messages)",
              file=sys.stderr)


def main(args=None) -> int:
    return run_node(RecorderNode, args, "recorder_node")


if __name__ == "__main__":
    ros.exit_process(main())   # no interpreter teardown (tss_common.ros.exit_process)
