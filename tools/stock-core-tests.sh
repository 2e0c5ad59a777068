#!/usr/bin/env bash
# The ROS-free core's unit tests against the Python packages of a stock Ubuntu 24.04 +
# ROS 2 Jazzy install (requirements/stock-noble.txt: numpy 1.26.4, scipy 1.11.4,
# matplotlib 3.6.3, ...), in a second venv that has no ROS at all. Run by .ci/run.
#
#   tools/stock-core-tests.sh [pytest args]
#
# Environment: TSS_STOCK_VENV (default <repo>/.venv-stock), TSS_STOCK_PYTHON (default
# python3.11: matplotlib 3.6.3 has no CPython 3.12 wheel on PyPI).
# The selection is by path: the unit tests of tss_common (but those of its ROS module,
# tss_common.ros), tss_dynamics and tss_planner and the bag-free metrics of tss_bringup. A ROS import in any of them fails here, loudly.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="${TSS_STOCK_VENV:-$ROOT/.venv-stock}"
REQ="$ROOT/requirements/stock-noble.txt"
STAMP="$VENV/.tss-stock-stamp"
hash="$(sha256sum "$REQ" | cut -c1-32)"
if [[ ! -x "$VENV/bin/python" ]]; then
  "${TSS_STOCK_PYTHON:-python3.11}" -m venv "$VENV"
fi
if [[ "$(cat "$STAMP" 2>/dev/null)" != "$hash" ]]; then
  echo "[stock] installing requirements/stock-noble.txt into $VENV" >&2
  "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check -r "$REQ"
  echo "$hash" > "$STAMP"
fi
SRC="$ROOT/ros2_ws/src"
export PYTHONPATH="$SRC/tss_common:$SRC/tss_dynamics:$SRC/tss_planner:$SRC/tss_bringup"
export NUMBA_CACHE_DIR="$ROOT/.cache/numba-stock" MPLBACKEND=Agg
"$VENV/bin/python" -c 'import numpy, scipy, matplotlib, numba, casadi, yaml
print("[stock] numpy", numpy.__version__, "scipy", scipy.__version__, "matplotlib",
      matplotlib.__version__, "numba", numba.__version__, "casadi", casadi.__version__)
for ros in ("rclpy", "tss_msgs"):
    try:
        __import__(ros)
    except ImportError:
        continue
    raise SystemExit(f"[stock] {ros} is importable: the stock core venv must have no ROS")'
cd "$ROOT"
exec "$VENV/bin/python" -m pytest -p no:cacheprovider \
  "$SRC/tss_common/test" --ignore="$SRC/tss_common/test/test_ros.py" "$SRC/tss_dynamics/test" "$SRC/tss_planner/test" "$SRC/tss_bringup/test/test_metrics.py" "$@"
