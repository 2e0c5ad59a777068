"""``./tss node dynamics|planner|winch|recorder [--ros-args ...]``: one node by hand.

The pip environment has no ``ros2 run``; this runs the same entry point that
``ros2 run <package> <executable>`` runs on a stock install.
"""

import importlib
import sys

NODES = {
    "dynamics": ("tss_dynamics.dynamics_node", "ros2 run tss_dynamics dynamics_node"),
    "winch": ("tss_dynamics.winch_node", "ros2 run tss_dynamics winch_controller_node"),
    "planner": ("tss_planner.planner_node", "ros2 run tss_planner planner_node"),
    "recorder": ("tss_bringup.recorder_node", "ros2 run tss_bringup recorder_node"),
    "live": ("tss_bringup.live_view", "ros2 run tss_bringup live_view"),
}
USAGE = "usage: ./tss node dynamics|planner|winch|recorder|live [--ros-args -p name:=value ...]"


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] not in NODES:
        asked = bool(argv) and argv[0] in ("-h", "--help", "help")
        out = sys.stdout if asked else sys.stderr
        if argv and not asked:
            print(f"tss node: unknown node {argv[0]!r}", file=out)
        print(USAGE, file=out)
        for name, (_, stock) in NODES.items():
            print(f"  {name:9s} (stock install: {stock})", file=out)
        return 0 if asked else 2
    module = importlib.import_module(NODES[argv[0]][0])
    return int(module.main(args=[sys.argv[0]] + argv[1:]) or 0)


if __name__ == "__main__":
    sys.exit(main())
