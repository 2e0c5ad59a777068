"""Render the README's viewer preview from a bag with matplotlib.

The arrangement of ``tss-foxglove.json`` (3-D view left, end tensions and libration
angles right), drawn in the ``orbital_zup`` view frame with the transform the bag
recorded on ``/tss/view_frame``.  No viewer (Foxglove, RViz, PlotJuggler) runs on the
development machines, so this is a rendering of the bag's data, not a screenshot.

    source ros2_ws/install/setup.bash && python tools/render_viewer_preview.py BAG OUT.png
"""

from __future__ import annotations

import argparse
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from tss_bringup.bagio import read_messages  # noqa: E402
from tss_common import ros

SNAPSHOTS = 9  # tether shapes drawn across the run


def rotation(q) -> np.ndarray:
    """Rotation matrix of the unit quaternion ``q`` (x, y, z, w)."""
    x, y, z, w = q
    vx = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.eye(3) + 2.0 * w * vx + 2.0 * vx @ vx


def read(bag):
    """View rotation, tether states (t, nodes) and the series of the bag."""
    (tf,) = [m.msg for m in read_messages(bag, [ros.VIEW_FRAME_TOPIC])]
    r = tf.transform.rotation
    rot = rotation((r.x, r.y, r.z, r.w))
    t, shapes, series = [], [], {k: [] for k in ("tm", "ts", "th", "phi")}
    for m in read_messages(bag, ["/tss/tether/state"]):
        s = m.msg
        t.append(s.header.stamp.sec + 1e-9 * s.header.stamp.nanosec)
        shapes.append(np.array([[p.x, p.y, p.z] for p in s.node_positions]) @ rot.T)
        for key, value in (("tm", s.tension_master), ("ts", s.tension_subsatellite),
                           ("th", math.degrees(s.in_plane_angle)), ("phi", math.degrees(s.out_of_plane_angle))):
            series[key].append(value)
    return rot, np.array(t), shapes, {k: np.array(v) for k, v in series.items()}


def render(bag, out, title: str) -> None:
    rot, t, shapes, s = read(bag)
    fig = plt.figure(figsize=(13, 6.5), facecolor="#181820")
    ax3 = fig.add_subplot(1, 2, 1, projection="3d", facecolor="#181820")
    picks = np.linspace(0, len(shapes) - 1, SNAPSHOTS).astype(int)
    cmap = plt.get_cmap("viridis")
    for j, i in enumerate(picks):
        p = shapes[i]
        ax3.plot(p[:, 0], p[:, 1], p[:, 2], color=cmap(j / (SNAPSHOTS - 1)), lw=1.6,
                 label=f"t = {t[i]:.0f} s" if j in (0, SNAPSHOTS // 2, SNAPSHOTS - 1) else None)
    last = shapes[picks[-1]]
    ax3.scatter(*last[0], s=120, marker="s", color="#99b3ff", label="master")
    ax3.scatter(*last[-1], s=60, marker="s", color="#99b3ff", label="subsatellite")
    ax3.set_xlabel("x flight [m]")
    ax3.set_ylabel("y [m]")
    ax3.set_zlabel("z zenith [m]")
    for axis in (ax3.xaxis, ax3.yaxis, ax3.zaxis):
        axis.label.set_color("w")
        axis.set_tick_params(colors="w")
    allp = np.vstack(shapes)
    span = max(np.ptp(allp[:, 0]), np.ptp(allp[:, 2]), 1.0)
    ax3.set_xlim(allp[:, 0].min(), allp[:, 0].min() + span)
    ax3.set_ylim(-span / 2, span / 2)
    ax3.set_zlim(allp[:, 2].max() - span, allp[:, 2].max())
    ax3.view_init(elev=8, azim=-90)
    ax3.set_title(f"3-D: tether in frame {ros.VIEW_FRAME}", color="w")
    ax3.legend(loc="upper right", fontsize=8)
    axt = fig.add_subplot(2, 2, 2)
    axt.plot(t, s["tm"], lw=0.8, label="master end")
    axt.plot(t, s["ts"], lw=0.8, label="subsatellite end")
    axt.set_ylabel("tension [N]")
    axa = fig.add_subplot(2, 2, 4, sharex=axt)
    axa.plot(t, s["th"], lw=0.8, label="in-plane")
    axa.plot(t, s["phi"], lw=0.8, label="out-of-plane")
    axa.set_ylabel("angle [deg]")
    axa.set_xlabel("simulation time [s]")
    for ax in (axt, axa):
        ax.grid(alpha=0.3)
        ax.tick_params(colors="w")
        ax.xaxis.label.set_color("w")
        ax.yaxis.label.set_color("w")
        ax.legend(loc="upper right", fontsize=8)
    fig.suptitle(title, color="w")
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    fig.savefig(out, dpi=90, facecolor=fig.get_facecolor())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("bag")
    ap.add_argument("out")
    ap.add_argument("--title", default="")
    args = ap.parse_args(argv)
    render(args.bag, args.out, args.title or f"bag {args.bag}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
