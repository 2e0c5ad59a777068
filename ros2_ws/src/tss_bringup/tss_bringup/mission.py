"""``./tss mission``: planner, dynamics, winch controller and recorder as ROS 2 processes.

There is no ``ros2 launch`` in the pip environment, so this runner starts the four
nodes itself (``launch/mission.launch.py`` does the same on a stock install), shows a
progress line from ``tss/tether/state``, waits for the dynamics node to reach the
scenario's end time, stops the others with SIGINT (the recorder closes its bag), and
prints a summary read back from the bag.

Guarantees (README, "Guarantees"):

* Before any node starts, the scenario is validated and the bag path checked
  (:mod:`tss_bringup.outcome`); a bad one is one line and exit code 2.
* Every run has a ROS domain of its own (a free ``ROS_DOMAIN_ID`` from
  ``domain_coordinator`` unless ``--domain-id`` is given) and a run id: its nodes are
  named ``<role>_run_<id>`` and stop the run when a node of another run publishes on
  one of its topics (:mod:`tss_common.ros`).
* The nodes' topic names are relative: ``--namespace NS`` puts a run's topics under
  ``/NS`` (``/NS/tss/...``, ``/NS/clock``), so runs in different namespaces can share a
  domain; the recorder strips the namespace, so every bag has ``/tss/...`` and ``/clock``.
* Parameters reach the nodes verbatim through generated parameter files.
* The nodes die with the runner (kernel parent-death signal); SIGINT / SIGTERM of the
  runner stop the run and still print the summary.
* The wait for the plan follows the planner: solving, refused (its reason), or dead.
* A run that fails in any way exits non-zero with the reason in the summary and in
  the bag's ``custom_data`` (``outcome``, ``failure``).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import re
import signal
import subprocess
import sys
import time
from datetime import datetime
from pathlib import Path

import domain_coordinator
import yaml

from tss_bringup.bagio import BagError, bag_topics, iter_raw_messages, read_messages_mcap, update_custom_data
from tss_bringup.mission_nodes import NODE_NAMES, NODES
from tss_bringup.monitor import Monitor
from tss_bringup.outcome import MissionError, judge, planned_final_length, preflight
from tss_common import topics
from tss_common.ros import (FOREIGN_TRAFFIC_EXIT, STACK_DUMP_SIGNAL, ForeignTraffic, new_run_id,
                            run_node_name)
from tss_common.settings import SettingsError
from tss_dynamics import cdr, dispersion
from tss_dynamics.models import MISSION_MODELS

CLOCK_REMAP = (topics.CLOCK, "clock")
"""Every mission node's remapping: rclpy's sim-time subscription (absolute ``/clock``) to the
``clock`` of the node's namespace, which the dynamics node publishes (``/clock`` in the root one)."""
INTERRUPTED = {signal.SIGINT: 130, signal.SIGTERM: 143}
"""Exit codes of a run stopped by a signal to the runner."""


def check_namespace(namespace: str) -> str:
    """``namespace`` (``run_a``, ``/fleet/run_a``) as an absolute ROS namespace, ``''`` for
    the root one (none given); :class:`MissionError` when it is not a ROS namespace."""
    ns = namespace.strip("/")
    if ns and not re.fullmatch(r"[A-Za-z_]\w*(/[A-Za-z_]\w*)*", ns, flags=re.ASCII):
        raise MissionError(f"--namespace {namespace!r} is not a ROS namespace: use names of letters, digits "
                           f"and underscores, each starting with a letter or underscore, separated by '/'")
    return f"/{ns}" if ns else ""


def node_identity(name: str, run_id: str = "", namespace: str = "") -> dict:
    """The ROS node name, namespace and remappings the ``name`` node of run ``run_id`` in
    ``namespace`` (:func:`check_namespace`) starts with: the runner's command line and the
    launch file's ``Node`` both take them from here."""
    return {"name": run_node_name(NODE_NAMES[name], run_id) if run_id else NODE_NAMES[name],
            "namespace": namespace or "/", "remappings": [CLOCK_REMAP]}


def _yaml_value(v) -> str:
    """A parameter value as YAML that parses back to exactly ``v`` (strings quoted)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v)  # a JSON string is a YAML double-quoted scalar
    return repr(v)


def write_params_file(path: Path, params: dict) -> Path:
    """A ``--params-file`` for any node name (``/**``), values written verbatim: strings
    double-quoted, as rcl's parser would otherwise read ``1e3`` or ``2024`` as numbers."""
    lines = ["/**:", "  ros__parameters:"]
    lines += [f"    {k}: {_yaml_value(v)}" for k, v in params.items()]
    path.write_text("\n".join(lines) + "\n")
    return path


def node_command(module: str, params: dict, params_file: Path | None = None,
                 identity: dict | None = None) -> list[str]:
    """Command line of a node: ``python -m module`` (or an executable path, such as an
    installed ``lib/<pkg>/<exe>``) with ``--ros-args``: the parameters in ``params_file``
    when given (written from ``params``), else as ``-p name:=value`` with every string
    quoted so that it arrives verbatim; ``identity`` (:func:`node_identity`) sets the
    node's name, namespace and remappings."""
    cmd = [module] if "/" in module else [sys.executable, "-m", module]
    cmd.append("--ros-args")
    if params_file is not None:
        cmd += ["--params-file", str(write_params_file(params_file, params))]
    else:
        for k, v in params.items():
            cmd += ["-p", f"{k}:={_yaml_value(v)}"]
    if identity is not None:
        cmd += ["-r", f"__node:={identity['name']}", "-r", f"__ns:={identity['namespace']}"]
        for src, dst in identity["remappings"]:
            cmd += ["-r", f"{src}:={dst}"]
    return cmd


def mission_params(scenario: str, bag: Path, stats: Path, objective: str = "", model: str = "",
                   real_time_factor: float = 0.0, timeout_s: float = 30.0, source: str = "planner",
                   plan_timeout_s: float = 600.0, run_id: str = "") -> dict:
    """Parameters of each node for one mission (the same values the launch file sets).

    ``source`` is where the winch controller takes its profile: ``planner`` (the
    service, for ``deployment.kind: plan``) or ``scenario`` (constant, table, profile).
    ``timeout_s`` bounds every wait once the run flies; ``plan_timeout_s`` bounds the
    wait for the plan, the planner's start included (0 = no limit).  The planner's
    death is the runner's to see, so no other wait before the first command is bounded.
    """
    timeout_s, plan_timeout_s = float(timeout_s), float(plan_timeout_s)
    return {
        "recorder": {"bag": str(bag), "stats_file": str(stats / "recorder.json"), "scenario": scenario,
                     "model": model, "run_id": run_id},
        "planner": {"scenario": scenario},
        "dynamics": {"scenario": scenario, "model": model, "lockstep": True,
                     "real_time_factor": float(real_time_factor), "command_timeout_s": timeout_s,
                     "first_command_timeout_s": 0.0, "min_subscribers": 1,
                     "stats_file": str(stats / "dynamics.json")},
        "winch": {"scenario": scenario, "source": source, "objective": objective,
                  "min_subscribers": 2, "service_timeout_s": 0.0, "plan_timeout_s": plan_timeout_s,
                  "stats_file": str(stats / "winch.json")},
    }


def mission_setup(scenario_name: str, bag, *, objective: str = "", model: str = "", timeout_s: float = 30.0,
                  plan_timeout_s: float = 600.0, real_time_factor: float = 0.0, run_id: str = ""):
    """Everything a mission's nodes are started with, checked before any starts: the one
    definition ``./tss mission`` and ``launch/mission.launch.py`` both use.

    Returns
    -------
    tuple
        ``(scenario, bag, stats, params)``: the loaded scenario, the absolute bag path,
        the statistics directory beside it (not yet created) and the parameters of each
        node (:func:`mission_params`, the recorder's ``scenario_file`` added).

    Raises
    ------
    SettingsError, MissionError
        A bad scenario, or a bag path in use (:func:`tss_bringup.outcome.preflight`).
    """
    bag = Path(bag).absolute()
    stats = bag.parent / f"{bag.name}.stats"
    scenario = preflight(scenario_name, bag, stats, model)
    source = "planner" if scenario.deployment.kind == "plan" else "scenario"
    params = mission_params(scenario_name, bag, stats, objective, model or scenario.model, real_time_factor,
                            timeout_s, source, plan_timeout_s, run_id)
    params["recorder"]["scenario_file"] = scenario.source
    return scenario, bag, stats, params


def dds_env() -> dict:
    """Environment that keeps DDS on loopback: the Fast DDS profile
    ``tools/fastdds_loopback.xml`` (every socket on 127.0.0.1, no multicast), which
    ``ROS_AUTOMATIC_DISCOVERY_RANGE=SYSTEM_DEFAULT`` leaves to itself; without the
    profile file, the rmw's ``LOCALHOST`` range."""
    profile = os.environ.get("FASTRTPS_DEFAULT_PROFILES_FILE") or str(
        Path(os.environ.get("TSS_ROOT", Path(__file__).resolve().parents[3])) / "tools" / "fastdds_loopback.xml")
    if not Path(profile).is_file():
        return {"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    return {"FASTRTPS_DEFAULT_PROFILES_FILE": profile, "ROS_AUTOMATIC_DISCOVERY_RANGE": "SYSTEM_DEFAULT",
            "RMW_IMPLEMENTATION": os.environ.get("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")}


NODE_STOP_S = 15.0
"""Wall time a node may take to end after SIGINT before it is killed [s]."""
RECORDER_STOP_S = 45.0
"""The same for the recorder, which drains its queues (up to 20 s) and closes the bag [s]."""


STACK_DUMP_WAIT_S = 1.0
"""Wall time a node that has not ended in time gets to write its stacks before the kill [s]."""


def dump_stacks(proc: subprocess.Popen) -> None:
    """Ask a node that did not end after SIGINT for every thread's Python stack in its log
    (:data:`tss_common.ros.STACK_DUMP_SIGNAL`), so that the failure that follows can be
    read from the log, and give it :data:`STACK_DUMP_WAIT_S` to write it."""
    try:
        proc.send_signal(STACK_DUMP_SIGNAL)
        proc.wait(STACK_DUMP_WAIT_S)
    except (OSError, subprocess.TimeoutExpired):
        pass


def describe_exit(code: int) -> str:
    return f"was killed by signal {-code}" if code < 0 else f"exited with code {code}"


class Mission:
    """The four processes of one mission, their supervision and their shutdown."""

    def __init__(self, params: dict, env: dict, log_dir: Path, run_id: str = "", namespace: str = ""):
        self.params = params
        self.env = env
        self.log_dir = log_dir
        self.run_id = run_id
        self.namespace = namespace
        self.procs: dict[str, subprocess.Popen] = {}

    def start(self, name: str) -> None:
        log = open(self.log_dir / f"{name}.log", "w")
        cmd = node_command(NODES[name], self.params[name], self.log_dir / f"{name}.params.yaml",
                           node_identity(name, self.run_id, self.namespace))
        self.procs[name] = subprocess.Popen(cmd, env=self.env, stdout=log, stderr=subprocess.STDOUT,
                                            start_new_session=True)

    def alive(self, name: str) -> bool:
        return name in self.procs and self.procs[name].poll() is None

    def log_reason(self, name: str, lines: int = 3) -> str:
        """The node's last error lines (what it said before it went), for the terminal."""
        text = self._log_lines(name)
        errors = [ln.strip() for ln in text if "ERROR" in ln or "error" in ln.lower() or "Error" in ln]
        return " | ".join((errors or text)[-lines:])

    def _log_lines(self, name: str) -> list[str]:
        try:
            return (self.log_dir / f"{name}.log").read_text(errors="replace").splitlines()
        except OSError:
            return []

    def _with_log(self, name: str, what: str) -> str:
        """``what``, with the node's log path and its last error lines when it said any."""
        reason = self.log_reason(name)
        return f"{what} (log {self.log_dir / (name + '.log')}): {reason}" if reason else what

    def node_failure(self, plan_received: bool) -> str:
        """Why the run cannot go on: a node that exited before the dynamics ended it."""
        for name in ("planner", "winch", "recorder", "dynamics"):
            p = self.procs.get(name)
            code = p.poll() if p is not None else None
            if code is None or name == "dynamics" and code == 0:
                continue
            what = f"{name} node {describe_exit(code)}"
            if name == "planner":
                what += (" after delivering the plan" if plan_received
                         else " while the winch waited for its plan (mid-solve)")
            return self._with_log(name, what)
        return ""

    def exit_failure(self, codes: dict) -> str:
        """Why the run failed, read from the exit codes of its stopped nodes: a node that
        stopped the run for foreign traffic says so in its log, even when it went only
        after the dynamics ended (before the count of recorded messages is judged)."""
        for name in ("recorder", "winch", "planner", "dynamics"):
            code = codes.get(name, 0)
            if code == FOREIGN_TRAFFIC_EXIT:
                reason = self.log_line(name, "stopping the run: ")
                return f"foreign traffic: {reason}" if reason else f"foreign traffic: seen by the {name} node"
        for name in ("recorder", "winch", "planner", "dynamics"):
            code = codes.get(name, 0)
            if code:
                return self._with_log(name, f"{name} node {describe_exit(code)} when stopped")
        return ""

    def log_line(self, name: str, marker: str) -> str:
        """The rest of the first line of the node's log that contains ``marker``."""
        for line in self._log_lines(name):
            if marker in line:
                return line.split(marker, 1)[1].strip()
        return ""

    def stop(self, names: tuple, timeout: float = 15.0) -> dict:
        """SIGINT to every named node still running, then wait for each (a node still
        there after ``timeout`` s writes its threads' stacks into its log,
        :func:`dump_stacks`, and is killed); their exit codes (0 for one not started)."""
        procs = {name: self.procs.get(name) for name in names}
        for p in procs.values():
            if p is not None and p.poll() is None:
                p.send_signal(signal.SIGINT)
        deadline = time.monotonic() + timeout
        for p in procs.values():
            if p is None:
                continue
            try:
                p.wait(max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                dump_stacks(p)
                p.kill()
                p.wait()
        return {name: 0 if p is None else p.returncode for name, p in procs.items()}

    def stop_all(self) -> dict:
        """Stop the nodes that publish what is recorded together (each waits until the
        recorder has acknowledged its samples, :func:`tss_common.ros.flush_publishers`),
        then the recorder (it first takes what is queued for it,
        :func:`tss_common.ros.spin_then_drain`), then the live view."""
        codes = self.stop(("winch", "planner", "dynamics"), NODE_STOP_S)
        codes.update(self.stop(("recorder",), RECORDER_STOP_S))
        codes.update(self.stop(("live",), NODE_STOP_S))
        return codes


def summarize(bag: Path, stats: Path, seen: dict | None = None) -> dict:
    """Messages per topic, final length, peak tension and slack events, from the bag.

    ``seen`` (a dict, optional) receives what the same pass read for the verdict: the
    first winch command's velocity (``first_command_velocity``, None without one) and the
    plans in bag order (``plans``).  The states and commands are read raw and only their
    scalars decoded (:func:`tss_dynamics.cdr.tether_state_figures`): decoding the node
    arrays of every state took seconds at the end of a long mission."""
    seen = {} if seen is None else seen
    seen.update(first_command_velocity=None, plans=[])
    published = {}
    for f in sorted(stats.glob("*.json")):
        published[f.stem] = json.loads(f.read_text())
    out = {"bag": str(bag), "messages": {}, "final_length_m": 0.0, "peak_tension_n": 0.0,
           "slack_events": 0, "nodes": published}
    try:
        in_bag = bag_topics(bag)
    except BagError as exc:
        out["bag_error"] = str(exc)
        return out
    final_length = peak = 0.0
    slack_events = 0
    was_slack = False
    # file order: each topic's messages as the recorder received them (no sort by log time)
    for topic, _, data in iter_raw_messages(bag, [topics.TETHER_STATE, topics.WINCH_COMMAND],
                                            log_time_order=False):
        if topic == topics.WINCH_COMMAND:
            if seen["first_command_velocity"] is None:
                seen["first_command_velocity"] = cdr.winch_command_velocity(data)
            continue
        final_length, t_master, t_sub, slack_elements = cdr.tether_state_figures(data)
        peak = max(peak, t_master, t_sub)
        slack = slack_elements > 0
        slack_events += int(slack and not was_slack)
        was_slack = slack
    seen["plans"] = [m.msg for m in read_messages_mcap(bag, [topics.PLAN])]
    out.update({"messages": {k: v.count for k, v in in_bag.items()}, "final_length_m": final_length,
                "peak_tension_n": peak, "slack_events": slack_events})
    return out


@contextlib.contextmanager
def _signals_noted():
    """SIGINT and SIGTERM of the runner are noted (not raised: the run is stopped in
    order, and the summary printed); yields the list the signal number goes into."""
    caught: list[int] = []

    def handler(signum, frame):
        caught.append(signum)
        for s in INTERRUPTED:  # one is enough: the shutdown that follows must not be cut short
            signal.signal(s, signal.SIG_IGN)

    old = {s: signal.signal(s, handler) for s in INTERRUPTED}
    try:
        yield caught
    finally:
        for s, h in old.items():
            signal.signal(s, h)


@contextlib.contextmanager
def _domain(domain_id: int | None):
    """The given ROS domain, or a free one held for the run (``domain_coordinator``)."""
    if domain_id is not None:
        yield int(domain_id)
        return
    with domain_coordinator.domain_id() as did:
        yield int(did)


def _fly(m: Mission, monitor: Monitor, caught: list) -> str:
    """Start the nodes and supervise them until the dynamics ends, a node fails or a
    signal came; the failure or ''."""
    first = ("live",) if "live" in m.params else ()
    for name in first + ("recorder", "planner", "dynamics", "winch"):
        if not caught:
            m.start(name)
    while not caught:
        try:
            monitor.spin(0.05, caught)
        except ForeignTraffic as exc:
            return f"foreign traffic: {exc}"
        failure = m.node_failure(monitor.plan_received)
        if failure:
            return failure
        if not m.alive("dynamics"):
            return ""
    return f"interrupted by {signal.Signals(caught[0]).name} at t = {monitor.last_t:.1f} s"


def run_mission(scenario_name: str, bag: Path, *, objective: str = "", model: str = "",
                domain_id: int | None = None, timeout_s: float = 30.0, plan_timeout_s: float = 600.0,
                show_progress: bool = True, real_time_factor: float = 0.0,
                live: dict | None = None, namespace: str = "") -> dict:
    """Run one mission to the end and return its summary (see :func:`summarize`), with
    ``failure`` (``''`` on success), ``exit_codes``, ``run_id``, ``domain_id`` and
    ``namespace``.

    ``live``: parameters of a live-view node to start too (``./tss mission --live``).
    ``namespace``: the ROS namespace of the run's topics (:func:`check_namespace`; none:
    ``/tss/...`` and ``/clock``).

    Raises
    ------
    SettingsError, MissionError
        Before any node starts: a bad scenario, or a bag path in use.
    """
    run_id = new_run_id()
    namespace = check_namespace(namespace)
    scenario, bag, stats, params = mission_setup(
        scenario_name, bag, objective=objective, model=model, timeout_s=timeout_s,
        plan_timeout_s=plan_timeout_s, real_time_factor=real_time_factor, run_id=run_id)
    stats.mkdir(parents=True, exist_ok=True)
    source = params["winch"]["source"]
    failure, codes = "", {}
    with _domain(domain_id) as did:
        env = dict(os.environ, ROS_DOMAIN_ID=str(did), TSS_RUNNER_PID=str(os.getpid()))
        env.update(dds_env())
        env.pop("_ROS_WHEELS_BOOTSTRAP_COMPLETE", None)
        if live is not None:
            params["live"] = live
        m = Mission(params, env, stats, run_id, namespace)
        monitor = None
        with _signals_noted() as caught:
            try:
                monitor = Monitor(env, run_id, namespace, scenario.end_time_s, f"mission {scenario.name}",
                                  show_progress, source == "planner")
                failure = _fly(m, monitor, caught)
            finally:
                codes = m.stop_all()
                if monitor is not None:
                    monitor.close()
            failure = failure or m.exit_failure(codes)
            interrupted = caught[0] if caught else 0
    out = _conclude(scenario, bag, stats, failure, codes, run_id, did, interrupted)
    out["namespace"] = namespace or "/"
    return out


def _conclude(scenario, bag, stats, failure, codes, run_id, did, interrupted) -> dict:
    """Summary, verdict, and the verdict written into the bag's custom_data."""
    seen: dict = {}
    out = summarize(bag, stats, seen)
    if "bag_error" not in out:
        try:
            out["planned_final_length_m"] = planned_final_length(scenario, bag, seen["plans"])
        except BagError as exc:
            out["bag_error"] = str(exc)
    failure = failure or (f"the bag is not readable: {out['bag_error']}" if "bag_error" in out else "")
    out["failure"] = judge(scenario, out, failure)
    out.update({"exit_codes": codes, "run_id": run_id, "domain_id": did, "interrupted": interrupted})
    if (bag / "metadata.yaml").is_file():
        update_custom_data(bag, {"outcome": "failed" if out["failure"] else "success",
                                 "failure": out["failure"], "run_id": run_id,
                                 **_dispersion_data(scenario, seen.get("first_command_velocity"), out)})
    return out


def _dispersion_data(scenario, v0: float | None, out) -> dict:
    """The bag's ``dispersion`` / ``winch_mode`` / ``controller_events`` entries (the
    ejection relative to the first winch command ``v0`` [m/s], the plan's initial
    velocity; the events from the winch node's statistics)."""
    events = out.get("nodes", {}).get("winch", {}).get("controller_events", [])
    return dispersion.custom_data(scenario, v0, events)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="tss mission", description=__doc__.split("\n")[0])
    ap.add_argument("--scenario", default="default", help="shipped scenario name or YAML file")
    ap.add_argument("--bag", type=Path, help="new bag directory (default bags/mission-<scenario>-<time>)")
    ap.add_argument("--objective", default="", choices=("", "optimal", "improved"),
                    help="planner objective (default: the scenario's)")
    ap.add_argument("--model", default="", choices=("",) + MISSION_MODELS, help="default: the scenario's")
    ap.add_argument("--domain-id", type=int, help="ROS_DOMAIN_ID for all nodes (default: a free one)")
    ap.add_argument("--namespace", default="", metavar="NS",
                    help="ROS namespace of the run's topics: /NS/tss/..., /NS/clock (default: none, "
                         "/tss/... and /clock); runs in different namespaces may share a domain")
    ap.add_argument("--timeout", type=float, default=30.0,
                    help="wall seconds a wait may take once the run flies (a lockstep command, the "
                         "subscribers) (default 30)")
    ap.add_argument("--plan-timeout", type=float, default=600.0,
                    help="wall seconds the planner may take to start and solve; 0 = no limit "
                         "(default 600)")
    ap.add_argument("--real-time-factor", type=float, default=0.0, help="0 = as fast as possible")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--live", nargs="?", type=int, const=8765, metavar="PORT",
                    help="stream to Foxglove on ws://127.0.0.1:PORT (default 8765; README, Viewers)")
    args = ap.parse_args(argv)
    root = Path(os.environ.get("TSS_ROOT", "."))
    stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
    name = Path(args.scenario).stem
    bag = args.bag or root / "bags" / f"mission-{name}-{stamp}"
    try:
        out = run_mission(args.scenario, bag, objective=args.objective, model=args.model,
                          domain_id=args.domain_id, timeout_s=args.timeout, plan_timeout_s=args.plan_timeout,
                          real_time_factor=args.real_time_factor, show_progress=not args.json,
                          live=None if args.live is None else {"port": args.live}, namespace=args.namespace)
    except (SettingsError, MissionError) as exc:
        print(f"tss mission: {exc}", file=sys.stderr)
        return 2
    print_summary(out, args.json)
    if args.live is not None and out["exit_codes"].get("live"):
        print(f"live view failed (log: {Path(out['bag']).parent / (Path(out['bag']).name + '.stats')}/live.log)",
              file=sys.stderr)
    if out["interrupted"]:
        return INTERRUPTED[out["interrupted"]]
    return 1 if out["failure"] else 0


def print_summary(out: dict, as_json: bool) -> None:
    if as_json:
        print(json.dumps(out))
        return
    ns = f", namespace {out['namespace']}" if out.get("namespace", "/") != "/" else ""
    print(f"bag: {out['bag']}  (run {out['run_id']}, ROS domain {out['domain_id']}{ns})")
    for topic, n in sorted(out["messages"].items()):
        print(f"  {topic:28s} {n:8d}")
    print(f"final length: {out['final_length_m']:.3f} m")
    print(f"peak tension: {out['peak_tension_n']:.4f} N")
    print(f"slack events: {out['slack_events']}")
    if out["failure"]:
        print(f"mission failed: {out['failure']}")


if __name__ == "__main__":
    sys.exit(main())
