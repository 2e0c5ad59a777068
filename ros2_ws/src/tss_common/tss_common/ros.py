"""The one ``main()`` of every node: init, spin, clean shutdown, exit code.

rclpy's own signal handlers turn SIGINT and SIGTERM into a context shutdown, which
wakes the executor even while it blocks in ``rcl_wait``; the node's ``on_shutdown()``
(if it has one: the recorder closes its bag, the winch writes its statistics) runs on
the way out in every case.  A bad scenario or parameter is one line on stderr and exit
code 2; a node that ends its run with ``SystemExit(code)`` exits with that code; a node
that finds another run's traffic (:class:`~tss_common.guard.ForeignTraffic`) says so
and exits with code 3.  A node with a ``drain_count()`` method (the recorder) handles
SIGINT and SIGTERM itself: it first takes every message still queued for it
(:func:`spin_then_drain`), so that a recorder stopped after the last publisher went
loses nothing.

A node started by the mission runner (environment ``TSS_RUNNER_PID``) gets SIGTERM from
the kernel when the runner dies (:func:`~tss_common.guard.die_with_parent`), so no
node outlives its mission.
"""

from __future__ import annotations

import os
import signal
import sys
import time

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions

from tss_common.guard import ForeignTraffic, die_with_parent
from tss_common.settings import SettingsError

FOREIGN_TRAFFIC_EXIT = 3
"""Exit code of a node that stopped its run because of another run's traffic."""
DRAIN_QUIET_S = 0.3
"""Wall time without a new message after which a stopping node's queues count as drained [s]."""
DRAIN_LIMIT_S = 20.0
"""Longest a stopping node drains its queues [s]."""
DESTROY_TIMEOUT_S = 5.0
"""Wall time the teardown of a node may take before the process exits regardless [s]."""


def run_node(node_class, args=None, name: str | None = None) -> int:
    """Create ``node_class()`` and spin it until shutdown; return the exit code."""
    runner = os.environ.get("TSS_RUNNER_PID")
    if runner:
        die_with_parent(int(runner))
    draining = hasattr(node_class, "drain_count")
    stop: list[int] = []
    if draining:  # the node's own handlers: a signal asks for a stop, the spin loop drains first
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, lambda signum, frame: stop.append(signum))
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO if draining else SignalHandlerOptions.ALL)
    node = None
    code = 0
    try:
        node = node_class()
        if draining:
            spin_then_drain(node, stop)
        else:
            rclpy.spin(node)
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
    except Exception:
        if rclpy.ok():
            raise
        # SIGINT/SIGTERM during start-up shut the context down under the constructor
        print(f"{name or node_class.__name__}: stopped by a signal while starting", file=sys.stderr)
    finally:
        if node is not None:
            hook = getattr(node, "on_shutdown", None)
            if hook is not None:
                hook()
            _exit_if_stuck(code)
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return code


def spin_then_drain(node, stop: list, quiet_s: float = DRAIN_QUIET_S, limit_s: float = DRAIN_LIMIT_S) -> None:
    """Spin ``node`` until a signal lands in ``stop``, then take what its subscriptions
    still hold, for at most ``limit_s``.  Messages a publisher saw acknowledged are in
    the reader's queue, not yet handled; a plain shutdown drops them.

    The drain cancels the node's timers and ends at the first wait of ``quiet_s`` that
    finds nothing: a call that returned without a new message (``node.drain_count()``)
    and after waiting the whole ``quiet_s``.  Both are needed on a starved CPU, where one
    callback can take longer than ``quiet_s`` of wall time, and where the time source's
    own ``/clock`` callback handles a message the count does not see."""
    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    while not stop and rclpy.ok(context=node.context):
        executor.spin_once(timeout_sec=0.1)
    for timer in list(node.timers):
        timer.cancel()
    end = time.monotonic() + limit_s
    while time.monotonic() < end and rclpy.ok(context=node.context):
        before, t0 = node.drain_count(), time.monotonic()
        executor.spin_once(timeout_sec=quiet_s)
        if node.drain_count() == before and time.monotonic() - t0 >= quiet_s:
            break
    executor.remove_node(node)


def _exit_if_stuck(code: int, after_s: float = DESTROY_TIMEOUT_S) -> None:
    """Exit with ``code`` if tearing the node down takes longer than ``after_s``: Fast DDS
    2.14 can spin forever in ``DomainParticipant::set_listener`` while destroying a
    participant after a peer vanished (seen when a runner was SIGKILLed).  Everything
    that matters (bag, statistics) is written by ``on_shutdown`` before this point."""
    import threading

    timer = threading.Timer(after_s, os._exit, args=(code,))
    timer.daemon = True
    timer.start()
