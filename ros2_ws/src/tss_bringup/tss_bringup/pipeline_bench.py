"""``./tss bench --pipeline [--scenario NAME] [--json]``: the core, ``simulate`` and ``mission`` side by side.

One scenario is flown three ways in one run, and the walls are compared:

``core``
    the model alone, driven as :mod:`tss_dynamics.bench` drives it (one ``advance`` per
    winch control period with the controller's command; no snapshots, no messages),
    Numba compilation excluded by a short warm-up run first;
``simulate``
    :func:`tss_bringup.simulate.simulate`: the offline run into a bag, after a short
    warm-up run as for the core (kernels and message types loaded once per process);
``mission``
    :func:`tss_bringup.mission.run_mission`: the ROS graph (dynamics, winch, recorder
    and, for a planned scenario, planner processes), bag summary included.

A ``plan`` deployment is solved once beforehand (``plan_s``, not in any wall) and the
three fly that same profile (``deployment.kind: profile``), so the planner's time is
not mixed into the comparison.  The ratios are ``simulate_s / core_s`` and
``mission_s / core_s``; the CPU seconds (this process and, for the mission, its node
processes, all cores together) and their ratios come beside them, the steadier figure on
a shared machine.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

import yaml

from tss_bringup.mission import run_mission
from tss_bringup.planning import make_law, resolve_deployment
from tss_bringup.simulate import simulate
from tss_common.scenario import SettingsError, load_scenario
from tss_dynamics.horizon import command_horizon_s, period_count, periods_per_horizon
from tss_dynamics.models import make_model
from tss_dynamics.winch import WinchController

WARMUP_PERIODS = 20
"""Control periods of the warm-up run that compiles (or loads) the kernels."""


def _cpu() -> float:
    """CPU seconds of this process and of its finished children (the mission's nodes)."""
    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def fly_core(scenario, end_time: float | None = None) -> dict:
    """Time the model alone over the scenario: ``{"core_s", "elements", "sim_seconds"}``.

    The commands are those of :class:`~tss_dynamics.winch.WinchController` for the
    scenario's law, one per control period, computed a horizon (``winch.horizon_s``) at
    a time as the runner and the winch node compute them.
    """
    law = make_law(scenario)
    end = float(scenario.end_time_s if end_time is None else end_time)

    def drive(model, t_end):
        controller = WinchController(law, scenario.winch)
        period = controller.period
        per = periods_per_horizon(command_horizon_s(scenario.winch), period)
        n, k, cmds = period_count(t_end, period), 0, []
        while model.t < t_end - 1e-9 * period:
            if k % per == 0:
                cmds = controller.horizon(k, min(k + per, n), end_time=t_end)
            cmd = cmds[k % per]
            model.advance(min((k + 1) * period, t_end), cmd.velocity_at(model.t), cmd.acceleration)
            k += 1
        return model

    def fresh():
        return make_model(scenario, initial_velocity=float(law.velocity(0.0)),
                          initial_acceleration=float(law.acceleration(0.0)))

    drive(fresh(), min(end, WARMUP_PERIODS * scenario.winch.control_period_s))
    t0, c0 = time.perf_counter(), _cpu()
    model = drive(fresh(), end)
    wall, cpu = time.perf_counter() - t0, _cpu() - c0
    snap = model.snapshot()
    return {"core_s": wall, "core_cpu_s": cpu, "elements": int(len(snap.axial_force)),
            "sim_seconds": float(model.t)}


def flown_scenario_file(name: str, workdir: Path, end_time: float | None = None) -> tuple[Path, float]:
    """A scenario file that flies ``name`` with any plan solved once: (path, plan wall [s])."""
    scenario = load_scenario(name)
    t0 = time.perf_counter()
    resolved, _ = resolve_deployment(scenario, workdir / "plan.csv")
    plan_s = time.perf_counter() - t0 if scenario.deployment.kind == "plan" else 0.0
    base = scenario.source if scenario.source else name
    doc = {"base": str(base), "name": f"{scenario.name}-bench"}
    if resolved.deployment.kind == "profile" and scenario.deployment.kind == "plan":
        doc["deployment"] = {"kind": "profile", "profile_file": str(resolved.deployment.profile_file)}
    if end_time is not None:
        doc["end_time_s"] = float(end_time)
    path = workdir / "scenario.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path, plan_s


def pipeline(name: str = "default", end_time: float | None = None, domain_id: int | None = None,
             workdir: Path | None = None) -> dict:
    """Fly ``name`` through the core, ``simulate`` and ``mission``; the walls and ratios.

    Returns
    -------
    dict
        ``scenario``, ``core_s``, ``simulate_s``, ``mission_s`` [s], ``simulate_ratio``,
        ``mission_ratio`` [-], ``elements`` (at the end), ``sim_seconds`` [s],
        ``plan_s`` [s], the CPU seconds ``*_cpu_s`` and ratios ``*_cpu_ratio``,
        ``simulate_model_s`` (the wall ``simulate`` spent in the model's ``advance``) and
        ``simulate_model_ratio`` (``simulate_s`` over it),
        ``mission_stepping_s`` (the dynamics node's wall from its first to its last
        period) and ``mission_dynamics_cpu_s`` [s], ``mission_node_cpu_s`` (the CPU seconds
        of the dynamics, winch and recorder processes, from their statistics files; the
        rest of ``mission_cpu_s`` is the planner's and this process's: the runner, its
        monitor and the bag summary), ``load_average`` (the machine's 1,
        5 and 15 min load averages at the end), ``failure`` ('' when all three reached
        the end).
    """
    own = workdir is None
    tmp = tempfile.TemporaryDirectory(prefix="tss-pipeline-") if own else None
    work = Path(tmp.name) if own else Path(workdir)
    try:
        path, plan_s = flown_scenario_file(name, work, end_time)
        scenario = load_scenario(str(path))
        out = {"scenario": name, "plan_s": plan_s}
        out.update(fly_core(scenario))
        # warm, as the core is: a short run loads the kernels and message types first
        simulate(scenario, work / "simulate-warmup",
                 end_time=min(out["sim_seconds"], WARMUP_PERIODS * scenario.winch.control_period_s))
        t0, c0 = time.perf_counter(), _cpu()
        sim = simulate(scenario, work / "simulate")
        out["simulate_s"], out["simulate_cpu_s"] = time.perf_counter() - t0, _cpu() - c0
        out["simulate_model_s"] = float(sim["model_wall_s"])
        t0, c0 = time.perf_counter(), _cpu()
        mis = run_mission(str(path), work / "mission", domain_id=domain_id, show_progress=False)
        out["mission_s"], out["mission_cpu_s"] = time.perf_counter() - t0, _cpu() - c0
    finally:
        if tmp is not None:
            tmp.cleanup()
    out["simulate_ratio"] = out["simulate_s"] / out["core_s"]
    out["mission_ratio"] = out["mission_s"] / out["core_s"]
    out["simulate_cpu_ratio"] = out["simulate_cpu_s"] / out["core_cpu_s"]
    out["simulate_model_ratio"] = out["simulate_s"] / out["simulate_model_s"]
    out["mission_cpu_ratio"] = out["mission_cpu_s"] / out["core_cpu_s"]
    nodes = mis.get("nodes", {})
    dyn = nodes.get("dynamics", {})
    out["mission_dynamics_cpu_s"] = float(dyn.get("cpu_s", float("nan")))
    out["mission_node_cpu_s"] = {name: float(nodes.get(name, {}).get("cpu_s", float("nan")))
                                 for name in ("dynamics", "winch", "recorder")}
    out["mission_stepping_s"] = float(dyn.get("stepping_wall_s", float("nan")))
    out["mission_command_waits"] = int(dyn.get("waits", -1))
    failures = [f"simulate: {sim['failure']}" if sim.get("failure") else "",
                f"mission: {mis['failure']}" if mis.get("failure") else ""]
    out["failure"] = "; ".join(f for f in failures if f)
    out["load_average"] = list(os.getloadavg())   # the machine's load as the run ended (1, 5, 15 min)
    return out


def table(res: dict) -> str:
    """The three walls and their ratios to the core, one row each."""
    rows = [("core", res["core_s"], 1.0, res["core_cpu_s"], 1.0),
            ("simulate", res["simulate_s"], res["simulate_ratio"], res["simulate_cpu_s"], res["simulate_cpu_ratio"]),
            ("mission", res["mission_s"], res["mission_ratio"], res["mission_cpu_s"], res["mission_cpu_ratio"])]
    head = (f"pipeline benchmark: scenario {res['scenario']}, {res['sim_seconds']:.0f} s simulated, "
            f"{res['elements']} elements at the end (plan solved beforehand in {res['plan_s']:.1f} s)")
    if "load_average" in res:
        head += "; load average " + " / ".join(f"{x:.1f}" for x in res["load_average"]) + " (1, 5, 15 min)"
    lines = [head, f"  {'path':10s} {'wall [s]':>10s} {'x core':>8s} {'CPU [s]':>10s} {'x core':>8s}"]
    lines += [f"  {n:10s} {w:10.2f} {r:8.2f} {c:10.2f} {rc:8.2f}" for n, w, r, c, rc in rows]
    lines.append(f"  simulate: the model advanced for {res['simulate_model_s']:.2f} s of its {res['simulate_s']:.2f} s "
                 f"wall ({res['simulate_model_ratio']:.2f} x: what the outputs and commands add, measured in "
                 f"the same run, so the host's speed cancels)")
    lines.append(f"  mission: the dynamics node stepped for {res['mission_stepping_s']:.2f} s wall "
                 f"({res['mission_stepping_s'] / res['core_s']:.2f} x core) using {res['mission_dynamics_cpu_s']:.2f} s "
                 f"CPU in all, waiting {res['mission_command_waits']} times for a command; the rest of the wall is "
                 f"start-up, the end and the bag summary")
    cpu = res.get("mission_node_cpu_s", {})
    if cpu:
        rest = res["mission_cpu_s"] - sum(cpu.values())
        lines.append("  mission CPU [s] by process: " + ", ".join(f"{k} {v:.2f}" for k, v in cpu.items())
                     + f", planner and runner (monitor, bag summary) {rest:.2f}")
    if res.get("failure"):
        lines.append(f"  FAILED: {res['failure']}")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="tss bench --pipeline", description=__doc__.split("\n")[0])
    ap.add_argument("--scenario", default="default", help="shipped scenario name or YAML file")
    ap.add_argument("--end-time", type=float, help="override the scenario's end time [s]")
    ap.add_argument("--json", action="store_true", help="only the JSON object")
    args = ap.parse_args(argv)
    try:
        res = pipeline(args.scenario, args.end_time)
    except (SettingsError, ValueError, RuntimeError) as exc:
        print(f"tss bench --pipeline: {exc}", file=sys.stderr)
        return 1
    if not args.json:
        print(table(res))
    print(json.dumps(res))
    return 1 if res["failure"] else 0


if __name__ == "__main__":
    sys.exit(main())
