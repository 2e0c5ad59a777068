"""The one ``main()`` of every node: init, spin, clean shutdown, exit code.

rclpy's own signal handlers turn SIGINT and SIGTERM into a context shutdown, which
wakes the executor even while it blocks in ``rcl_wait``; the node's ``on_shutdown()``
(if it has one: the recorder closes its bag, the winch writes its statistics) runs on
the way out in every case.  A bad scenario or parameter is one line on stderr and exit
code 2; a node that ends its run with ``SystemExit(code)`` exits with that code.
"""

from __future__ import annotations

import sys

import rclpy
from rclpy.executors import ExternalShutdownException

from tss_dynamics.settings import SettingsError


def run_node(node_class, args=None, name: str | None = None) -> int:
    """Create ``node_class()`` and spin it until shutdown; return the exit code."""
    rclpy.init(args=args)
    node = None
    code = 0
    try:
        node = node_class()
        rclpy.spin(node)
    except SystemExit as exc:
        code = int(exc.code or 0)
    except (SettingsError, ValueError) as exc:
        print(f"{name or node_class.__name__}: {exc}", file=sys.stderr)
        code = 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            hook = getattr(node, "on_shutdown", None)
            if hook is not None:
                hook()
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return code
