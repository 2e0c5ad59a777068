"""Isolation and lifetime of the nodes of one mission.

A mission runner starts every node of one run on a ROS domain of its own (normally),
in the run's namespace (``--namespace``, the root one by default: the nodes' topic names
are relative, ``tss/...`` and ``clock``), with the run id in its node name
(:func:`run_node_name`: ``dynamics_run_<id>``).  :class:`RunGuard` is the second line of
defence, for runs that share a domain anyway (``--domain-id`` given twice): every node
of a run checks the ROS graph, on a timer and whenever the number of publishers of a
topic it listens to changes, and stops its run with an error as soon as a node outside
its run (another namespace, or another run id) publishes on one of its topics.  Two runs
in different namespaces share no topic, so they may share a domain.  (Publishers, not
mere nodes: the participant of a runner killed a moment ago lingers on the graph until
its lease expires, but publishes nothing.)

:func:`die_with_parent` makes the kernel send SIGTERM to a node when the process that
started it (the runner) dies, however it dies (SIGKILL included); rclpy turns SIGTERM
into a clean shutdown, so the recorder still closes its bag.
"""

from __future__ import annotations

import ctypes
import os
import re
import signal

RUN_INFIX = "_run_"
"""Between a node's role and its run id in the node name of a mission run's node."""
_RUN_NAME = re.compile(r"_run_([0-9a-f]{12})$")
_PR_SET_PDEATHSIG = 1
UNKNOWN_NODE = "_NODE_NAME_UNKNOWN_"
"""What the graph names the node of an endpoint whose node information has not arrived
(checked again at the next look)."""


def run_node_name(role: str, run_id: str) -> str:
    """The node name of the ``role`` node (``dynamics``, ...) of run ``run_id`` (12 hex digits)."""
    if not _RUN_NAME.search(f"{RUN_INFIX}{run_id}"):
        raise ValueError(f"a run id is 12 lowercase hex digits, not {run_id!r}")
    return f"{role}{RUN_INFIX}{run_id}"


def node_run_id(node_name: str) -> str:
    """The run id in a node name of :func:`run_node_name`; ``''`` for any other node."""
    m = _RUN_NAME.search(node_name)
    return m.group(1) if m else ""


def die_with_parent(parent_pid: int, sig: int = signal.SIGTERM) -> bool:
    """Ask the kernel for ``sig`` when the parent process dies (Linux ``prctl``).

    Parameters
    ----------
    parent_pid : int
        The pid the caller expects as its parent (the runner's).  If the parent is
        already gone (re-parented before the call), ``sig`` is raised at once.

    Returns
    -------
    bool
        Whether the request was registered (``False`` off Linux).
    """
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        ok = libc.prctl(_PR_SET_PDEATHSIG, int(sig), 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False
    if ok and os.getppid() != parent_pid:
        os.kill(os.getpid(), sig)
    return ok


class ForeignTraffic(RuntimeError):
    """Another run's node is on the graph, or a foreign node publishes on a run topic."""


class RunGuard:
    """Checks that a node's run has the ROS graph to itself.

    Parameters
    ----------
    node : rclpy.node.Node
        A node of a run (named by :func:`run_node_name`).
    topics : iterable of str
        Topics whose every publisher must belong to the run, as the node names them
        (relative names resolve in its namespace).
    """

    def __init__(self, node, topics):
        self.node = node
        self.namespace = node.get_namespace()
        self.run_id = node_run_id(node.get_name())
        self.topics: list[str] = []
        self._counts: dict[str, int] = {}
        for topic in topics:
            self.add(topic)

    def add(self, topic: str) -> None:
        """Check ``topic`` too (its fully qualified name, remappings applied)."""
        self.topics.append(self.node.resolve_topic_name(topic))

    def belongs(self, info) -> bool:
        """Whether the endpoint ``info`` is of a node of this run."""
        return info.node_namespace == self.namespace and node_run_id(info.node_name) == self.run_id

    def check(self) -> None:
        """Raise :class:`ForeignTraffic` naming the intruder, if there is one."""
        for topic in self.topics:
            known = True
            for info in self.node.get_publishers_info_by_topic(topic):
                if info.node_name == UNKNOWN_NODE:  # its node's name is not discovered yet
                    known = False
                elif not self.belongs(info):
                    where = f"{info.node_namespace.rstrip('/')}/{info.node_name}"
                    other = ("of another mission run" if node_run_id(info.node_name) not in ("", self.run_id)
                             else "not of this run")
                    raise ForeignTraffic(f"node {where}, {other}, publishes on {topic} (ROS domain "
                                         f"{self.domain()}); two runs on one domain need two namespaces (--namespace)")
            self._counts[topic] = self.node.count_publishers(topic) if known else None

    def check_topic(self, topic: str) -> None:
        """Cheap per-message check: the full graph check when ``topic``'s publisher count
        changed (``topic`` as :meth:`add` resolved it, or as the node names it)."""
        if not topic.startswith("/"):
            topic = self.node.resolve_topic_name(topic)
        if self.node.count_publishers(topic) != self._counts.get(topic):
            self.check()

    def domain(self) -> int:
        return self.node.context.get_domain_id()


def guard_node(node, topics, period_s: float = 0.2) -> RunGuard | None:
    """A :class:`RunGuard` checking ``topics`` every ``period_s`` of wall time, when
    ``node`` is a mission run's (:func:`run_node_name`); ``None`` for a node run by hand."""
    if not node_run_id(node.get_name()):
        return None
    from rclpy.clock import Clock, ClockType

    guard = RunGuard(node, topics)
    node.create_timer(period_s, guard.check, clock=Clock(clock_type=ClockType.STEADY_TIME))
    return guard
