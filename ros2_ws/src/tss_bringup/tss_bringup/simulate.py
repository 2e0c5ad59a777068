"""``./tss simulate``: run a scenario offline (no DDS) into a rosbag2 MCAP bag.

The bag holds the same topics and types as a mission on the ROS graph:
``/clock``, ``/tss/tether/state``, ``/tss/tether/nodes``, ``/tss/tether/markers``,
``/tss/master/state``, ``/tss/subsatellite/state``, ``/tss/winch/command`` and, when
the deployment comes from a plan, ``/tss/plan`` (latched; a feedback re-plan adds its
new plan there at the re-plan's time).  The state messages are
encoded from the snapshot arrays by :mod:`tss_dynamics.cdr`, the bytes the dynamics
node publishes; the winch commands go one message per horizon of
``winch.horizon_s`` of control periods and ``/clock`` at every horizon start and
state instant (:mod:`tss_dynamics.horizon`), as on the ROS graph; log time =
simulation time.  The bag is written by a child process
(:class:`~tss_bringup.bag_process.BagWriterProcess`), beside the simulation.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
from pathlib import Path

import numpy as np

from rclpy.serialization import serialize_message

from tss_bringup.bag_process import BagWriterProcess
from tss_bringup.planning import make_law, replanner, resolve_deployment
from tss_bringup.progress import Progress
from tss_common import ros
from tss_common.scenario import SettingsError, load_scenario
from tss_dynamics import cdr, convert, dispersion
from tss_dynamics.runner import run


STATE_KEYS = ("t", "deployed_length", "deployment_velocity", "distance", "in_plane_angle",
              "tension_master", "tension_subsatellite", "slack_elements")
"""The tether-state fields :func:`record_states` keeps."""


def record_states(scenario, end_time: float | None = None, progress=None):
    """One offline run without a bag: its tether-state arrays and its run summary.

    A ``plan`` deployment is solved first (:func:`tss_bringup.planning.make_law`).

    Parameters
    ----------
    scenario : Scenario
    end_time : float, optional
        Final simulation time [s]; default ``scenario.end_time_s``.
    progress : callable(fraction, text), optional
        As for :func:`tss_dynamics.runner.run`.

    Returns
    -------
    (dict of ndarray, RunSummary)
        One array per :data:`STATE_KEYS` entry, sampled at ``scenario.output.rate_hz``.
    """
    rec = {k: [] for k in STATE_KEYS}

    def snap(s):
        for k in STATE_KEYS:
            rec[k].append(getattr(s, k))

    summary = run(scenario, on_snapshot=snap, progress=progress, end_time=end_time,
                  law=make_law(scenario))
    return {k: np.asarray(v, dtype=float) for k, v in rec.items()}, summary


def default_bag_path(root: Path, scenario_name: str, model: str) -> Path:
    base = root / "bags" / f"sim-{scenario_name}-{model}"
    path, k = base, 1
    while path.exists():
        k += 1
        path = Path(f"{base}-{k}")
    return path


def simulate(scenario, bag_path: Path, model_name: str | None = None, end_time: float | None = None,
             progress=None) -> dict:
    """Run ``scenario`` with the named model and write everything into ``bag_path``.

    Returns
    -------
    dict
        Summary: bag path, messages per topic, final length, peak tension, slack
        events, wall time, and the failure message if the solver failed.
    """
    model_name = model_name or scenario.model
    scenario, plan_msg = resolve_deployment(scenario, bag_path.parent / f"{bag_path.name}-plan.csv")
    scenario = dataclasses.replace(scenario, model=model_name)
    law = make_law(scenario)
    writer = BagWriterProcess(bag_path, custom_data={"scenario": scenario.name, "model": model_name,
                                                     "producer": "tss simulate",
                                                     **dispersion.custom_data(scenario, law.velocity(0.0))})
    try:
        for topic, msgtype in ros.TOPICS.items():
            if topic == ros.PLAN and plan_msg is None:
                continue
            writer.add_topic(topic, msgtype, latched=topic in ros.LATCHED_TOPICS)
        if plan_msg is not None:
            writer.write(ros.PLAN, 0, serialize_message(plan_msg))
        writer.write(ros.VIEW_FRAME_TOPIC, 0, serialize_message(convert.view_frame_transform()))

        sizes, period = convert.SATELLITE_MARKER_SIZE_M, scenario.winch.control_period_s
        last_clock = [-1]

        def write_clock(ns):
            if ns != last_clock[0]:
                writer.write(ros.CLOCK, ns, cdr.clock_ns(ns))
                last_clock[0] = ns

        def on_horizon(cmds):
            ns = convert.time_ns(cmds[0].t)
            write_clock(ns)
            writer.write(ros.WINCH_COMMAND, ns, cdr.horizon_command(cmds, period))

        def on_snapshot(snap):
            ns = convert.time_ns(snap.t)
            writer.write_snapshot(ns, snap, sizes)
            write_clock(ns)

        def on_replan(t, new_law):  # published on /tss/plan as the winch node does
            writer.write(ros.PLAN, convert.time_ns(t), serialize_message(
                convert.law_profile_message(new_law, scenario.initial.length_m, stamp=t)))

        summary = run(scenario, on_snapshot=on_snapshot, on_horizon=on_horizon,
                      progress=progress, end_time=end_time, law=law,
                      replanner=replanner(scenario), on_replan=on_replan)
        if summary.controller_events:
            writer.custom_data.update(dispersion.custom_data(scenario, law.velocity(0.0),
                                                             summary.controller_events))
    finally:
        writer.close()
    out = summary_dict(summary)
    out.update({"bag": str(bag_path), "scenario": scenario.name, "model": model_name,
                "messages": writer.counts})
    return out


def summary_dict(summary) -> dict:
    out = {k: v for k, v in dataclasses.asdict(summary).items()
           if k not in ("rejections", "controller_events")}
    out["failure"] = summary.failure
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="tss simulate", description=__doc__.split("\n")[0])
    ap.add_argument("--scenario", default="default", help="shipped scenario name or YAML file")
    ap.add_argument("--model", choices=("ancf", "dumbbell", "analytic", "lumped"), help="default: the scenario's")
    ap.add_argument("--out", type=Path, help="bag directory to create (default bags/sim-<scenario>-<model>)")
    ap.add_argument("--end-time", type=float, help="override the scenario's end time [s]")
    ap.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    args = ap.parse_args(argv)
    try:
        scenario = load_scenario(args.scenario)
    except SettingsError as exc:
        print(f"tss simulate: {exc}", file=sys.stderr)
        return 2
    model = args.model or scenario.model
    root = Path(os.environ.get("TSS_ROOT", "."))
    bag = args.out or default_bag_path(root, scenario.name, model)
    prog = Progress(f"simulate {scenario.name} ({model})")
    try:
        out = simulate(scenario, bag, model, args.end_time, progress=prog)
    except (SettingsError, ValueError, RuntimeError) as exc:
        print(f"\ntss simulate: {exc}", file=sys.stderr)
        return 1
    prog.done(f"t = {out['final_time']:.1f} s")
    if args.json:
        print(json.dumps(out))
    else:
        print(f"bag: {out['bag']}")
        for topic, n in sorted(out["messages"].items()):
            print(f"  {topic:28s} {n:8d}")
        for k in ("final_time", "final_length", "peak_tension", "slack_events", "wall_time_s"):
            if k in out:
                print(f"{k}: {out[k]}")
        if out.get("failure"):
            print(f"run ended early: {out['failure']}")
    return 1 if out.get("failure") else 0


if __name__ == "__main__":
    sys.exit(main())
