"""``./tss mission``: planner, dynamics, winch controller and recorder as ROS 2 processes.

There is no ``ros2 launch`` in the pip environment, so this runner starts the four
nodes itself (``launch/mission.launch.py`` does the same on a stock install), shows a
progress line from ``/tss/tether/state``, waits for the dynamics node to reach the
scenario's end time, stops the others with SIGINT (the recorder closes its bag), and
prints a summary read back from the bag.

Every process gets the same ``ROS_DOMAIN_ID`` (``--domain-id``, default the
environment's or 0) and discovery stays on loopback.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import time
from datetime import datetime
from pathlib import Path

NODES = {
    "planner": "tss_planner.planner_node",
    "dynamics": "tss_dynamics.dynamics_node",
    "winch": "tss_dynamics.winch_node",
    "recorder": "tss_bringup.recorder_node",
}


def node_command(module: str, params: dict) -> list[str]:
    """Command line of a node: ``python -m module`` (or an executable path, such as an
    installed ``lib/<pkg>/<exe>``) with ``--ros-args -p name:=value`` for each parameter."""
    cmd = [module] if "/" in module else [sys.executable, "-m", module]
    cmd.append("--ros-args")
    for k, v in params.items():
        if isinstance(v, bool):
            v = "true" if v else "false"
        elif v == "":
            v = "''"
        cmd += ["-p", f"{k}:={v}"]
    return cmd


def mission_params(scenario: str, bag: Path, stats: Path, objective: str = "", model: str = "",
                   real_time_factor: float = 0.0, timeout_s: float = 30.0, source: str = "planner") -> dict:
    """Parameters of each node for one mission (the same values the launch file sets).

    ``source`` is where the winch controller takes its profile: ``planner`` (the
    service, for ``deployment.kind: plan``) or ``scenario`` (constant, table, profile).
    """
    return {
        "recorder": {"bag": str(bag), "stats_file": str(stats / "recorder.json"), "scenario": scenario,
                     "model": model},
        "planner": {"scenario": scenario},
        "dynamics": {"scenario": scenario, "model": model, "lockstep": True,
                     "real_time_factor": real_time_factor, "command_timeout_s": timeout_s,
                     "min_subscribers": 1, "stats_file": str(stats / "dynamics.json")},
        "winch": {"scenario": scenario, "source": source, "objective": objective,
                  "min_subscribers": 2, "service_timeout_s": timeout_s,
                  "stats_file": str(stats / "winch.json")},
    }


class Mission:
    """The four processes of one mission and their shutdown."""

    def __init__(self, params: dict, env: dict, log_dir: Path):
        self.params = params
        self.env = env
        self.log_dir = log_dir
        self.procs: dict[str, subprocess.Popen] = {}

    def start(self, name: str) -> None:
        log = open(self.log_dir / f"{name}.log", "w")
        self.procs[name] = subprocess.Popen(node_command(NODES[name], self.params[name]), env=self.env,
                                            stdout=log, stderr=subprocess.STDOUT, start_new_session=True)

    def alive(self, name: str) -> bool:
        return self.procs[name].poll() is None

    def stop(self, name: str, timeout: float = 15.0) -> int:
        p = self.procs.get(name)
        if p is None:
            return 0
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
            try:
                p.wait(timeout)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        return p.returncode

    def stop_all(self) -> dict:
        codes = {}
        for name in ("winch", "planner", "dynamics", "recorder"):
            codes[name] = self.stop(name)
        return codes


def watch_progress(env: dict, end_time: float, until, label: str) -> None:
    """Show a progress line from /tss/tether/state until ``until()`` is true."""
    os.environ.update({k: env[k] for k in ("ROS_DOMAIN_ID",) if k in env})
    import rclpy
    from rclpy.qos import QoSProfile
    from tss_msgs.msg import TetherState

    from tss_bringup.progress import Progress

    prog = Progress(label)
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node("mission_monitor", context=ctx)
    last = {}

    def on_state(msg):
        t = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
        last["t"] = t
        prog(t / end_time, f"t = {t:8.1f} s  L = {msg.deployed_length:7.2f} m  "
                           f"T = {msg.tension_master:7.4f} N  slack = {msg.slack_elements}")

    node.create_subscription(TetherState, "/tss/tether/state", on_state, QoSProfile(depth=100))
    executor = rclpy.executors.SingleThreadedExecutor(context=ctx)
    executor.add_node(node)
    try:
        while not until():
            executor.spin_once(timeout_sec=0.2)
    finally:
        prog.done(f"t = {last.get('t', 0.0):.1f} s")
        node.destroy_node()
        ctx.try_shutdown()


def summarize(bag: Path, stats: Path) -> dict:
    """Messages per topic, final length, peak tension and slack events, from the bag."""
    from tss_bringup.bagio import bag_topics, read_messages

    topics = bag_topics(bag)
    final_length = peak = 0.0
    slack_events = 0
    was_slack = False
    for m in read_messages(bag, ["/tss/tether/state"]):
        final_length = m.msg.deployed_length
        peak = max(peak, m.msg.tension_master, m.msg.tension_subsatellite)
        slack = m.msg.slack_elements > 0
        slack_events += int(slack and not was_slack)
        was_slack = slack
    published = {}
    for f in sorted(stats.glob("*.json")):
        published[f.stem] = json.loads(f.read_text())
    return {"bag": str(bag), "messages": {k: v.count for k, v in topics.items()},
            "final_length_m": final_length, "peak_tension_n": peak, "slack_events": slack_events,
            "nodes": published}


def run_mission(scenario_name: str, bag: Path, *, objective: str = "", model: str = "",
                domain_id: int | None = None, timeout_s: float = 30.0, show_progress: bool = True,
                real_time_factor: float = 0.0) -> dict:
    """Run one mission to the end and return its summary (see :func:`summarize`)."""
    from tss_dynamics.scenario import load_scenario

    scenario = load_scenario(scenario_name)
    bag = Path(bag).resolve()
    stats = bag.parent / f"{bag.name}.stats"
    stats.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ)
    if domain_id is not None:
        env["ROS_DOMAIN_ID"] = str(domain_id)
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    env.pop("_ROS_WHEELS_BOOTSTRAP_COMPLETE", None)
    source = "planner" if scenario.deployment.kind == "plan" else "scenario"
    model = model or scenario.model
    params = mission_params(scenario_name, bag, stats, objective, model, real_time_factor, timeout_s, source)
    m = Mission(params, env, stats)
    failure = ""
    try:
        m.start("recorder")
        m.start("planner")
        m.start("dynamics")
        m.start("winch")

        def finished():
            return not m.alive("dynamics") or not m.alive("winch") or not m.alive("recorder")

        if show_progress:
            watch_progress(env, scenario.end_time_s, finished, f"mission {scenario.name}")
        else:
            while not finished():
                time.sleep(0.2)
        for name in ("dynamics", "winch", "recorder"):
            code = m.procs[name].poll()
            if code not in (None, 0):
                failure = f"{name} node exited with code {code} (log: {stats / (name + '.log')})"
                break
        if not m.alive("dynamics") and not failure:
            m.procs["dynamics"].wait()
    finally:
        codes = m.stop_all()
    out = summarize(bag, stats)
    out["exit_codes"] = codes
    out["failure"] = failure
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="tss mission", description=__doc__.split("\n")[0])
    ap.add_argument("--scenario", default="default", help="shipped scenario name or YAML file")
    ap.add_argument("--bag", type=Path, help="bag directory (default bags/mission-<scenario>-<time>)")
    ap.add_argument("--objective", default="", choices=("", "optimal", "improved"),
                    help="planner objective (default: the scenario's)")
    ap.add_argument("--model", default="", choices=("", "ancf", "dumbbell", "lumped"), help="default: the scenario's")
    ap.add_argument("--domain-id", type=int, help="ROS_DOMAIN_ID for all nodes")
    ap.add_argument("--real-time-factor", type=float, default=0.0, help="0 = as fast as possible")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    root = Path(os.environ.get("TSS_ROOT", "."))
    stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
    name = Path(args.scenario).stem
    bag = args.bag or root / "bags" / f"mission-{name}-{stamp}"
    out = run_mission(args.scenario, bag, objective=args.objective, model=args.model,
                      domain_id=args.domain_id, real_time_factor=args.real_time_factor,
                      show_progress=not args.json)
    if args.json:
        print(json.dumps(out))
    else:
        print(f"bag: {out['bag']}")
        for topic, n in sorted(out["messages"].items()):
            print(f"  {topic:28s} {n:8d}")
        print(f"final length: {out['final_length_m']:.3f} m")
        print(f"peak tension: {out['peak_tension_n']:.4f} N")
        print(f"slack events: {out['slack_events']}")
        if out["failure"]:
            print(f"mission failed: {out['failure']}")
    return 1 if out["failure"] else 0


if __name__ == "__main__":
    sys.exit(main())
