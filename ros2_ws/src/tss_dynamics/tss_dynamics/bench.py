"""Speed benchmarks of the tether models: ``python -m tss_dynamics.bench [--json] [--case NAME] [--model M]``.

Cases
-----
``station_keeping_600m``
    paper Sec. 5.1.2: 20 elements of 30 m, constant length 600 m, theta0 = 9.7 deg,
    theta0' = 0, unstretched start, h = 0.05 s, 1000 s, v = 0.
``deployment_mission``
    the default scenario's parameters (10 m -> 600 m in 3000 s, station keeping to
    10 000 s, h = 0.05 s) with a stand-in pay-out law instead of the planner's profile:
    ``v(t) = v0 (1 - t / 3000 s)`` for ``t < 3000 s`` and 0 after, ``v0 = 2 * 590 / 3000``
    m/s, so 590 m are paid out; the subsatellite is launched at ``v0``.
    ``--profile FILE`` follows a planner profile CSV instead (``./tss plan --scenario
    default --out FILE``; the core does not run the planner itself).
``abrupt_stop_1000m``
    the slack case ``slack-abrupt-stop-1000m`` as shipped (10 m elements / segments,
    0.37 m/s to ~1000 m, the winch stopped within 5 s at 2678 s, 7680 s in all: the
    tether goes slack and snaps taut).  Run with both models by default, one row each
    (``--model`` picks one); a model that fails is reported as a row with its message
    and the time it reached.

``--model`` (``ancf`` or ``lumped``, repeatable) selects the models of every case;
by default the first two cases run the ANCF-ALE model only and ``abrupt_stop_1000m``
both.

All are driven like the runner drives a model: one ``advance`` per winch
control period (``winch.control_period_s``), with the law's velocity at the start of
the period and the secant acceleration.  Numba compilation is excluded: a short warm-up
run of the same scenario is made (and timed separately) before the clock starts.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

from tss_common.scenario import load_scenario
from tss_dynamics.deployment import ProfileLaw, make_law
from tss_dynamics.interface import SolverFailure
from tss_dynamics.models import make_model

CASES = ("station_keeping_600m", "deployment_mission", "abrupt_stop_1000m")
BENCH_MODELS = ("ancf", "lumped")
DEFAULT_MODELS = {"station_keeping_600m": ("ancf",), "deployment_mission": ("ancf",),
                  "abrupt_stop_1000m": ("lumped", "ancf")}
DEPLOY_TIME_S = 3000.0
DEPLOY_LENGTH_M = 590.0


def _stand_in_velocity(t: float) -> float:
    """Linearly decreasing pay-out that delivers 590 m in 3000 s [m/s]."""
    v0 = 2.0 * DEPLOY_LENGTH_M / DEPLOY_TIME_S
    return v0 * (1.0 - t / DEPLOY_TIME_S) if t < DEPLOY_TIME_S else 0.0


def case_setup(name: str, profile: str | None = None, sim_seconds: float | None = None):
    """Scenario, velocity law ``v(t)`` and simulated duration of a benchmark case.

    Parameters
    ----------
    name : str
        One of :data:`CASES`.
    profile : str, optional
        ``deployment_mission`` only: follow this planner profile CSV.
    sim_seconds : float, optional
        Override the simulated duration [s] (shorter smoke runs).

    Returns
    -------
    (Scenario, callable, float)
    """
    if name == "station_keeping_600m":
        sc = load_scenario("paper-5.1.2", {"integrator": {"step_s": 0.05},
                                            "tether": {"element_length_m": 30.0}})
        law, duration = (lambda t: 0.0), 1000.0
    elif name == "deployment_mission":
        sc = load_scenario("default", {"integrator": {"step_s": 0.05}})
        if profile:
            law = ProfileLaw.read_csv(profile).velocity
        else:
            law = _stand_in_velocity
        duration = sc.end_time_s
    elif name == "abrupt_stop_1000m":
        sc = load_scenario("slack-abrupt-stop-1000m")
        law, duration = make_law(sc).velocity, sc.end_time_s
    else:
        raise ValueError(f"unknown benchmark case {name!r}; choose one of {list(CASES)}")
    if sim_seconds is not None:
        if not sim_seconds > 0.0:
            raise ValueError(f"sim_seconds must be positive, got {sim_seconds}")
        duration = float(sim_seconds)
    return sc, law, duration


def drive(model, law, duration: float, period: float) -> None:
    """Advance ``model`` to ``duration`` [s] one control period [s] at a time, with the
    velocity of ``law(t)`` [m/s] and the acceleration between period ends [m/s^2]."""
    k = 0
    while model.t < duration - 1e-9:
        t0 = k * period
        t1 = min((k + 1) * period, duration)
        v0 = float(law(t0))
        acc = (float(law(t1)) - v0) / (t1 - t0)
        model.advance(t1, v0, acc)
        k += 1


def run_case(name: str, profile: str | None = None, sim_seconds: float | None = None,
             model: str = "ancf") -> dict:
    """Run one case with one model and return its figures (see the module docstring).

    Returns
    -------
    dict
        ``name``, ``model``, ``success``, ``message`` (the failure, '' on success),
        ``elements`` (at the end), ``dof``, ``dt`` [s] (the ANCF step; 0 for the
        adaptive lumped model), ``sim_seconds`` (reached), ``wall_seconds``
        (compilation excluded), ``real_time_factor``, ``cpu_seconds`` (this process's
        CPU time over the same run: the wall time on a shared machine), ``steps``, ``newton_iterations``,
        ``jacobians``, ``tolerance``, ``insertions``, ``warmup_seconds``,
        ``final_distance_m``, ``final_tension_n``; the lumped model adds ``events``.
    """
    if model not in BENCH_MODELS:
        raise ValueError(f"unknown benchmark model {model!r}; choose one of {list(BENCH_MODELS)}")
    sc, law, duration = case_setup(name, profile, sim_seconds)
    period = sc.winch.control_period_s
    tw = time.perf_counter()
    warm = make_model(sc, model, initial_velocity=float(law(0.0)))
    try:
        drive(warm, law, min(duration, 20.0 * period), period)
    except SolverFailure:
        pass                 # the timed run below reports it
    warmup = time.perf_counter() - tw
    mod = make_model(sc, model, initial_velocity=float(law(0.0)))
    message = ""
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        drive(mod, law, duration, period)
    except SolverFailure as exc:
        message = str(exc)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    snap = mod.snapshot()
    lumped = model == "lumped"
    res = {
        "name": name, "model": model, "success": not message, "message": message,
        "elements": len(mod.lengths) if lumped else mod.layout.n_elements,
        "dof": 3 * (len(mod.lengths) + 1) if lumped else mod.dof,
        "dt": 0.0 if lumped else sc.integrator.step_s, "sim_seconds": mod.t,
        "wall_seconds": wall, "real_time_factor": mod.t / wall if wall > 0 else math.inf,
        "cpu_seconds": cpu,
        "steps": mod.steps, "newton_iterations": mod.newton_iterations,
        "jacobians": int(mod._stats[4]) if lumped else mod.jacobian_evaluations,
        "tolerance": sc.lumped.rtol if lumped else sc.integrator.newton_tolerance,
        "insertions": mod.insertions, "warmup_seconds": warmup,
        "final_distance_m": snap.distance, "final_tension_n": snap.tension_subsatellite,
    }
    if lumped:
        res["events"] = mod.events
    return res


def _line(res: dict) -> str:
    step = "adaptive steps" if res["model"] == "lumped" else f"h = {res['dt']} s"
    head = (f"{res['name']} [{res['model']}]: {res['elements']} elements, {res['dof']} DOF, "
            f"{step}, ")
    if not res["success"]:
        return (head + f"FAILED at t = {res['sim_seconds']:.1f} s after {res['wall_seconds']:.2f} s "
                f"wall: {res['message']}")
    tol = "rtol" if res["model"] == "lumped" else "tolerance"
    extra = f", {res['events']} slack/taut events" if "events" in res else ""
    return (head + f"{res['sim_seconds']:.0f} s simulated in {res['wall_seconds']:.2f} s wall = "
            f"{res['real_time_factor']:.0f}x real time ({res['cpu_seconds']:.2f} s CPU); "
            f"{res['steps']} steps, "
            f"{res['newton_iterations']} Newton iterations ({res['jacobians']} Jacobians), "
            f"{tol} {res['tolerance']:g}; {res['insertions']} insertions{extra} (compile/warm-up "
            f"{res['warmup_seconds']:.1f} s, excluded)")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tss_dynamics.bench", description=__doc__.split("\n")[0])
    parser.add_argument("--json", action="store_true", help="one JSON object per line")
    parser.add_argument("--case", choices=CASES, action="append",
                        help="run only this case (repeatable); default: all")
    parser.add_argument("--profile", metavar="CSV", default=None,
                        help="deployment_mission follows this planner profile CSV (./tss plan --out)")
    parser.add_argument("--sim-seconds", type=float, default=None,
                        help="override the simulated duration of every case [s]")
    parser.add_argument("--model", choices=BENCH_MODELS, action="append",
                        help="run only this model (repeatable); default: see the module doc")
    args = parser.parse_args(argv)
    for name in args.case or CASES:
        for model in args.model or DEFAULT_MODELS[name]:
            res = run_case(name, profile=args.profile, sim_seconds=args.sim_seconds, model=model)
            print(json.dumps(res) if args.json else _line(res), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
