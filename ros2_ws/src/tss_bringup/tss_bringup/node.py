"""``./tss node dynamics|planner|winch|recorder [--ros-args ...]``: one node by hand.

The pip environment has no ``ros2 run``; this runs the same entry point that
``ros2 run <package> <executable>`` runs on a stock install.
"""

import importlib
import sys

from tss_bringup.mission_nodes import EXECUTABLES
from tss_bringup.mission_nodes import NODES as MODULES

NODES = {role: (MODULES[role], "ros2 run {} {}".format(*EXECUTABLES[role])) for role in MODULES}
"""``role -> (module, its stock-install command)``, from the mission runner's tables."""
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
