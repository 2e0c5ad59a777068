"""The one ROS-aware module of tss_common: what every node of the project shares.

**Names.**  The topics and their types (:data:`TOPICS`, :data:`LATCHED_TOPICS`; nodes
name them :func:`relative`) and the frames (:data:`FRAME`, :data:`VIEW_FRAME`), defined
once in the ROS-free :mod:`tss_common.topics` and re-exported here; the QoS
profiles (:func:`qos`), headers, and the ``DeploymentProfile`` message of a sampled
profile (:func:`profile_message`, built here for the planner node, the winch node and
the offline simulator alike).

**Parameters.**  :func:`declare` declares a node parameter with a ParameterDescriptor,
so ``ros2 param describe`` says what it is: a description with its SI unit, its range
where it has one, and whether it is read-only.  Every parameter of the project's nodes
is read once, when the node starts, so they are read-only unless a caller says
otherwise: setting one on a running node is refused instead of silently doing nothing.

**Node main.**  :func:`run_node` is the one ``main()`` of every node: init, spin, clean
shutdown, exit code.  Every node handles SIGINT and SIGTERM itself (rclpy's handlers are
not installed): a signal lands in a list that the spin loop reads every 0.1 s, and the
node leaves its loop, runs its ``on_shutdown()`` (if it has one: the recorder closes its
bag, the winch writes its statistics) while its context is still valid, and ends, all in
the main thread.  (rclpy's handlers shut the context down from a thread of their own
while the main thread tears the node down; a planner stopped that way once hung until
the runner killed it.)  SIGUSR1 dumps every thread's Python stack into the node's log
(:mod:`faulthandler`): the runner sends it to a node that has not ended in time, before
it kills it.  A bad scenario or parameter is one line on stderr and exit code 2; a node
that ends its run with ``SystemExit(code)`` exits with that code; a node that finds
another run's traffic (:class:`ForeignTraffic`) says so and exits with code 3.  A node
with a ``drain_count()`` method (the recorder) first takes every message still queued
for it (:func:`spin_then_drain`), so that a recorder stopped after the last publisher
went loses nothing.

**Run isolation.**  A mission runner starts every node of one run on a ROS domain of
its own (normally), in the run's namespace (``--namespace``, the root one by default:
the nodes' topic names are relative, ``tss/...`` and ``clock``), with the run id in its
node name (:func:`run_node_name`: ``dynamics_run_<id>``).  :class:`RunGuard` is the
second line of defence, for runs that share a domain anyway (``--domain-id`` given
twice): every node of a run checks the ROS graph, on a timer and whenever the number of
publishers of a topic it listens to changes, and stops its run with an error as soon as
a node outside its run (another namespace, or another run id) publishes on one of its
topics.  Two runs in different namespaces share no topic, so they may share a domain.
(Publishers, not mere nodes: the participant of a runner killed a moment ago lingers on
the graph until its lease expires, but publishes nothing.)  A node started by the
mission runner (environment ``TSS_RUNNER_PID``) gets SIGTERM from the kernel when the
runner dies, however it dies (SIGKILL included: :func:`die_with_parent`); it turns
SIGTERM into a clean shutdown, so the recorder still closes its bag and no node outlives
its mission.

Everything else in tss_common is free of ROS (tools/stock-core-tests.sh runs its tests
without ROS, but this module's).
"""

from __future__ import annotations

import ctypes
import faulthandler
import math
import os
import re
import secrets
import signal
import sys
import threading
import time

import rclpy
from builtin_interfaces.msg import Time
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.exceptions import InvalidParameterValueException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
try:  # rclpy 7.1 releases from 2025 on (the pip wheels here); an older install spins in Python
    from rclpy.experimental import EventsExecutor
except ImportError:
    EventsExecutor = None
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import Header
from tss_msgs.msg import DeploymentProfile

from tss_common.settings import SettingsError
from tss_common.topics import (  # noqa: F401  (re-exported: the nodes' names)
    FRAME, VIEW_FRAME, VIEW_FRAME_TOPIC, CLOCK, TETHER_STATE, TETHER_NODES, TETHER_MARKERS, MASTER_STATE,
    SUBSATELLITE_STATE, WINCH_COMMAND, PLAN, PLAN_SERVICE, TOPICS, LATCHED_TOPICS, relative)

# ---- names (tss_common.topics), QoS, messages ---------------------------------------


def qos(depth: int, latched: bool = False) -> QoSProfile:
    """The QoS of every publisher and subscription of the project: keep the last
    ``depth`` messages, reliable; latched topics (:data:`LATCHED_TOPICS`) are
    transient-local (a late subscriber gets the last message), the others volatile.

    Parameters
    ----------
    depth : int
        History depth [messages].
    latched : bool
        Transient-local durability.
    """
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=int(depth), reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


STREAM_DEPTH = 5000
"""History depth of the state and command streams [messages]: a slow subscriber (the
recorder on a loaded machine) loses nothing for minutes of simulated time."""
LATCHED_QOS = qos(1, latched=True)
"""QoS of the latched topics (:data:`LATCHED_TOPICS`)."""


def to_time(t: float) -> Time:
    """Simulation time [s] -> builtin_interfaces/Time (non-negative)."""
    ns = int(round(max(0.0, t) * 1e9))
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def header(t: float) -> Header:
    """Header stamped ``t`` [s] in :data:`FRAME`."""
    return Header(stamp=to_time(t), frame_id=FRAME)


def profile_message(t_stamp: float, objective: str, time, length, velocity, acceleration,
                    tension, theta, theta_dot, cost: float, final_state_error: float):
    """DeploymentProfile from sampled arrays (SI: s, m, m/s, m/s^2, N, rad, rad/s)."""
    m = DeploymentProfile()
    m.header = header(t_stamp)
    m.objective = objective
    for name, values in (("time", time), ("length", length), ("velocity", velocity),
                         ("acceleration", acceleration), ("tension", tension),
                         ("in_plane_angle", theta), ("in_plane_rate", theta_dot)):
        setattr(m, name, [float(v) for v in values])
    m.cost = float(cost)
    m.final_state_error = float(final_state_error)
    return m


def take_pending(subscription, limit: int = 1000) -> list:
    """The messages waiting in ``subscription``'s queue, oldest first, at most ``limit``,
    without waiting (as the subscription delivers them: bytes for a raw one).

    rclpy's executor takes one message per subscription per wait cycle, and each cycle
    rebuilds its wait set of every subscription, timer and event handler of the node;
    a callback that takes the rest of its backlog here pays that once per batch instead
    of once per message (the recorder, the dynamics node's commands).  ``take_message``
    on the subscription's handle is the call the executor itself makes.
    """
    out = []
    with subscription.handle:
        while len(out) < limit:
            got = subscription.handle.take_message(subscription.msg_type, subscription.raw)
            if got is None:
                break
            out.append(got[0])
    return out


# ---- node parameters --------------------------------------------------------------

INT64_MAX = 2**63 - 1


def descriptor(name: str, default, description: str, *, unit: str = "", low=None, high=None,
               read_only: bool = True) -> ParameterDescriptor:
    """The descriptor of parameter ``name``.

    Parameters
    ----------
    default : bool, int, float or str
        The default value (its type selects the kind of range).
    description : str
        What the parameter does; ``unit`` is appended as `` [unit]``.
    unit : str
        SI unit of a physical quantity (``m``, ``s``, ``m/s``, ``N``, ``Hz``, ``bytes``).
    low, high : int or float, optional
        Inclusive bounds; one given alone leaves the other side open.
    read_only : bool
        The node reads the value at start only.
    """
    if not description:
        raise ValueError(f"parameter {name} needs a description")
    d = ParameterDescriptor(name=name, description=f"{description} [{unit}]" if unit else description,
                            read_only=read_only)
    if low is not None or high is not None:
        if isinstance(default, bool) or not isinstance(default, (int, float)):
            raise ValueError(f"parameter {name}: a range needs a numeric default")
        if isinstance(default, int):
            d.integer_range = [IntegerRange(from_value=int(-INT64_MAX if low is None else low),
                                            to_value=int(INT64_MAX if high is None else high), step=0)]
        else:
            d.floating_point_range = [FloatingPointRange(
                from_value=float("-inf") if low is None else float(low),
                to_value=float("inf") if high is None else float(high), step=0.0)]
    return d


def declare(node, name: str, default, description: str, **kw):
    """Declare ``name`` on ``node`` with its :func:`descriptor`; returns its value.

    Raises
    ------
    ValueError
        A value given for it is outside its range (one sentence naming the range).
    """
    d = descriptor(name, default, description, **kw)
    try:
        return node.declare_parameter(name, default, d).value
    except InvalidParameterValueException:
        rng = (d.integer_range or d.floating_point_range)[0]
        raise ValueError(f"parameter {name} must lie in [{rng.from_value}, {rng.to_value}] "
                         f"({d.description})") from None


# ---- run isolation ------------------------------------------------------------------

RUN_INFIX = "_run_"
"""Between a node's role and its run id in the node name of a mission run's node."""
_RUN_NAME = re.compile(r"_run_([0-9a-f]{12})$")
_PR_SET_PDEATHSIG = 1
UNKNOWN_NODE = "_NODE_NAME_UNKNOWN_"
"""What the graph names the node of an endpoint whose node information has not arrived
(checked again at the next look)."""


def new_run_id() -> str:
    """A fresh mission run id: 12 lowercase hex digits that start with a letter other than
    ``e``, so that no parameter parser reads it as a number (``55233222e300`` is a double
    and ``123456789012`` an integer to rcl's YAML parser, which then refuses the string
    parameter)."""
    return secrets.choice("abcdf") + secrets.token_hex(6)[1:]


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


TOPIC_CHECK_INTERVAL_S = 0.02
"""Least wall time between two looks of :meth:`RunGuard.check_topic` at one topic [s]
(a foreign publisher is still named within it, and by the guard's timer in any case)."""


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
        self._next_look: dict[str, float] = {}   # wall time of check_topic's next look, per topic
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

    def check_topic(self, topic: str, now: float | None = None) -> None:
        """Cheap per-message check: the full graph check when ``topic``'s publisher count
        changed (``topic`` as :meth:`add` resolved it, or as the node names it), looked
        at no more than once per :data:`TOPIC_CHECK_INTERVAL_S` of wall time ``now``
        (default ``time.monotonic()``) per topic: a graph query costs about as much as
        recording the message, and a recorder or dynamics node takes thousands a second."""
        now = time.monotonic() if now is None else now
        if now < self._next_look.get(topic, -math.inf):
            return
        self._next_look[topic] = now + TOPIC_CHECK_INTERVAL_S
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
    guard = RunGuard(node, topics)
    node.create_timer(period_s, guard.check, clock=Clock(clock_type=ClockType.STEADY_TIME))
    return guard


# ---- node main ----------------------------------------------------------------------

FOREIGN_TRAFFIC_EXIT = 3
"""Exit code of a node that stopped its run because of another run's traffic."""
DRAIN_QUIET_S = 0.3
"""Wall time without a new message after which a stopping node's queues count as drained [s]."""
DRAIN_LIMIT_S = 20.0
"""Longest a stopping node drains its queues [s]."""
STACK_DUMP_SIGNAL = signal.SIGUSR1
"""Signal on which a node writes every thread's Python stack to stderr, its log, and
goes on (:mod:`faulthandler`; the mission runner sends it to a node that has not ended
in time after SIGINT, before it kills it)."""
DESTROY_TIMEOUT_S = 5.0
"""Wall time the teardown of a node may take before the process exits regardless [s]."""


PROFILE_ENV = "TSS_PROFILE_DIR"
"""Environment variable: a directory where every node started through :func:`run_node`
writes a cProfile of its whole life in CPU seconds (``time.process_time``: blocking waits
cost nothing), ``<node class>-<pid>.prof`` (read with ``pstats``)."""


EXECUTOR_ENV = "TSS_EXECUTOR"
"""Environment variable: the executor every node started through :func:`run_node` spins
in, ``events`` (the default: rclpy's C++ ``EventsExecutor``, :func:`make_executor`) or
``single`` (rclpy's ``SingleThreadedExecutor``)."""


def make_executor(context, kind: str | None = None):
    """The executor of a node's process: ``kind`` (default ``$TSS_EXECUTOR``, else
    ``events``) ``events`` or ``single``.

    rclpy's ``SingleThreadedExecutor`` rebuilds its wait set in Python (every subscription,
    timer, service and event handler of the node) at each cycle and hands each
    subscription one message per cycle: 150-300 µs a cycle on this machine, about a
    third of the CPU time of the winch and of the recorder in a 10 000 s mission.  The
    ``EventsExecutor`` (rclpy 7.1, ``rclpy.experimental``) is woken by the middleware's
    own events and dispatches in C++; its one known difference for these nodes, an
    exception raised in a future's done callback crashes the process, is why such
    callbacks here end the run with :attr:`exit_code` instead of raising.  An rclpy
    without it (a stock install older than the pip wheels) gets the
    ``SingleThreadedExecutor`` for ``events`` too.

    With ``events`` the slow-plan fault test once lost messages on a loaded machine, one
    run in three.  Since the shutdown fix (a node stopped under rclpy's signal handler had
    its context shut down before its hook could wait for its acknowledgements;
    :func:`run_node` now leaves the signals to such nodes) that test and the lumped smoke
    mission passed 14 of 14 and 8 of 8 runs beside two or three busy loops.
    """
    kind = kind or os.environ.get(EXECUTOR_ENV) or "events"
    if kind == "events":
        return SingleThreadedExecutor(context=context) if EventsExecutor is None else EventsExecutor(context=context)
    if kind == "single":
        return SingleThreadedExecutor(context=context)
    raise ValueError(f"{EXECUTOR_ENV}={kind!r}: use events or single")


def spin(node, stop: list | None = None, executor=None, period_s: float = 0.1) -> None:
    """Spin ``node`` until its context shuts down, a signal lands in ``stop`` or the node
    sets ``exit_code`` (an int attribute, ``None`` while it runs: a callback that ends
    the run says so there instead of raising through the executor); then
    ``SystemExit(exit_code)``.  Exceptions raised in callbacks propagate."""
    executor = executor or make_executor(node.context)
    executor.add_node(node)
    try:
        while rclpy.ok(context=node.context) and not stop and getattr(node, "exit_code", None) is None:
            executor.spin_once(timeout_sec=period_s)
    finally:
        _remove(executor, node)
    code = getattr(node, "exit_code", None)
    if code is not None:
        raise SystemExit(code)


def _remove(executor, node) -> None:
    remove = getattr(executor, "remove_node", None)
    if remove is not None:
        remove(node)


def exit_process(code: int) -> None:
    """End a node's process with ``code`` once :func:`run_node` has returned: flush the
    standard streams and leave without the interpreter's teardown.

    By then the node is destroyed, the context shut down and everything the node writes
    (bag, statistics, log lines) is closed or flushed; what is left is the teardown of
    the loaded modules, which for the dynamics node (NumPy, SciPy, Numba with LLVM) takes
    0.5-0.6 s, on the mission's critical path between the last step and the summary.
    Only for a module run as ``python -m``: an in-process caller of ``main()`` gets the
    code back instead."""
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    os._exit(int(code))


def run_node(node_class, args=None, name: str | None = None) -> int:
    """Create ``node_class()`` and spin it until shutdown; return the exit code
    (profiled into ``$TSS_PROFILE_DIR`` when that is set: :data:`PROFILE_ENV`)."""
    where = os.environ.get(PROFILE_ENV)
    if not where:
        return _run_node(node_class, args, name)
    import cProfile

    prof = cProfile.Profile(time.process_time)  # CPU seconds: on a shared machine the wall is the load's
    try:
        return prof.runcall(_run_node, node_class, args, name)
    finally:
        prof.dump_stats(os.path.join(where, f"{node_class.__name__}-{os.getpid()}.prof"))


def _run_node(node_class, args=None, name: str | None = None) -> int:
    runner = os.environ.get("TSS_RUNNER_PID")
    if runner:
        die_with_parent(int(runner))
    draining = hasattr(node_class, "drain_count")
    # the node's own handlers: a signal asks for a stop, and the context stays valid for
    # the drain and the shutdown hook (rclpy's handler shuts it down first, from its own
    # thread, so a hook could no longer wait for its messages to be acknowledged)
    stop: list[int] = []
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda signum, frame: stop.append(signum))
    faulthandler.register(STACK_DUMP_SIGNAL, all_threads=True)
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    node = None
    code = 0
    try:
        node = node_class()
        if draining:
            spin_then_drain(node, stop)
        else:
            spin(node, stop)
    except SystemExit as exc:
        code = int(exc.code or 0)
    except ForeignTraffic as exc:
        print(f"{name or node_class.__name__}: stopping the run: {exc}", file=sys.stderr)
        if node is not None and hasattr(node, "failure"):
            node.failure = f"foreign traffic: {exc}"
        code = FOREIGN_TRAFFIC_EXIT
    except (SettingsError, ValueError) as exc:
        print(f"{name or node_class.__name__}: {exc}", file=sys.stderr)
        code = 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            hook = getattr(node, "on_shutdown", None)
            if hook is not None:
                node.stop_signal = stop[0] if stop else 0   # what the hook may ask: who stopped us
                hook()
            _exit_if_stuck(code)
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return code


ACK_LIMIT_S = 10.0
"""Longest a stopping node waits for its last messages to be acknowledged [s] (within the
mission runner's ``NODE_STOP_S`` before it kills a node)."""


def flush_publishers(node, publishers, limit_s: float = ACK_LIMIT_S) -> int:
    """Wait until every reliable reader has acknowledged each publisher's samples, all
    publishers in turn, for at most ``limit_s`` in all; a warning names how many are
    still pending.  A writer that goes first loses what a reader behind it (a recorder
    on a loaded machine) has not received yet.

    Parameters
    ----------
    node : rclpy.node.Node
        Whose logger reports a shortfall; its context must still be valid.
    publishers : iterable of rclpy.publisher.Publisher
    limit_s : float
        Wall-time bound of the whole wait [s].

    Returns
    -------
    int
        Publishers not acknowledged in time (0: everything delivered).
    """
    deadline = time.monotonic() + limit_s
    pending = list(publishers)
    while pending and time.monotonic() < deadline and rclpy.ok(context=node.context):
        pending = [p for p in pending if not p.wait_for_all_acked(Duration(seconds=0.5))]
    if pending:
        node.get_logger().warning(f"{len(pending)} publisher(s) not acknowledged within {limit_s:g} s")
    return len(pending)


def spin_then_drain(node, stop: list, quiet_s: float = DRAIN_QUIET_S, limit_s: float = DRAIN_LIMIT_S) -> None:
    """Spin ``node`` until a signal lands in ``stop``, then take what its subscriptions
    still hold, for at most ``limit_s``.  Messages a publisher saw acknowledged are in
    the reader's queue, not yet handled; a plain shutdown drops them.

    The drain cancels the node's timers and ends at the first wait of ``quiet_s`` that
    finds nothing: a call that returned without a new message (``node.drain_count()``)
    and after waiting the whole ``quiet_s``.  Both are needed on a starved CPU, where one
    callback can take longer than ``quiet_s`` of wall time, and where the time source's
    own ``/clock`` callback handles a message the count does not see.

    A node that can tell when nothing more can arrive (a ``drained()`` method: no
    publisher left and its queues empty, the recorder) ends the drain as soon as it says
    so, without the quiet wait."""
    executor = make_executor(node.context)
    executor.add_node(node)
    while not stop and rclpy.ok(context=node.context):
        executor.spin_once(timeout_sec=0.1)
    for timer in list(node.timers):
        timer.cancel()
    drained = getattr(node, "drained", None)
    end = time.monotonic() + limit_s
    while time.monotonic() < end and rclpy.ok(context=node.context):
        if drained is not None and drained():
            break
        before, t0 = node.drain_count(), time.monotonic()
        executor.spin_once(timeout_sec=quiet_s)
        if node.drain_count() == before and time.monotonic() - t0 >= quiet_s:
            break
    _remove(executor, node)


def _exit_if_stuck(code: int, after_s: float = DESTROY_TIMEOUT_S) -> None:
    """Exit with ``code`` if tearing the node down takes longer than ``after_s``: Fast DDS
    2.14 can spin forever in ``DomainParticipant::set_listener`` while destroying a
    participant after a peer vanished (seen when a runner was SIGKILLed).  Everything
    that matters (bag, statistics) is written by ``on_shutdown`` before this point."""
    timer = threading.Timer(after_s, os._exit, args=(code,))
    timer.daemon = True
    timer.start()
