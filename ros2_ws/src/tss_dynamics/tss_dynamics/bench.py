"""Speed benchmark of the ANCF-ALE model: ``python -m tss_dynamics.bench [--json] [--case NAME]``.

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

Both are driven like the runner drives a model: one :meth:`AncfModel.advance` per winch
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

from tss_dynamics.ancf import AncfModel
from tss_dynamics.scenario import load_scenario

CASES = ("station_keeping_600m", "deployment_mission")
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
            from tss_dynamics.deployment import ProfileLaw
            law = ProfileLaw.read_csv(profile).velocity
        else:
            law = _stand_in_velocity
        duration = sc.end_time_s
    else:
        raise ValueError(f"unknown benchmark case {name!r}; choose one of {list(CASES)}")
    if sim_seconds is not None:
        if not sim_seconds > 0.0:
            raise ValueError(f"sim_seconds must be positive, got {sim_seconds}")
        duration = float(sim_seconds)
    return sc, law, duration


def _drive(model: AncfModel, law, duration: float, period: float) -> None:
    k = 0
    while model.t < duration - 1e-9:
        t0 = k * period
        t1 = min((k + 1) * period, duration)
        v0 = float(law(t0))
        acc = (float(law(t1)) - v0) / (t1 - t0)
        model.advance(t1, v0, acc)
        k += 1


def run_case(name: str, profile: str | None = None, sim_seconds: float | None = None) -> dict:
    """Run one case and return its figures (see the module docstring).

    Returns
    -------
    dict
        ``name``, ``elements`` (at the end), ``dof``, ``dt`` [s], ``sim_seconds``,
        ``wall_seconds`` (compilation excluded), ``real_time_factor``, ``steps``,
        ``newton_iterations``, ``jacobians``, ``tolerance``, ``insertions``,
        ``warmup_seconds``, ``final_distance_m``, ``final_tension_n``.
    """
    sc, law, duration = case_setup(name, profile, sim_seconds)
    period = sc.winch.control_period_s
    tw = time.perf_counter()
    warm = AncfModel(sc, initial_velocity=float(law(0.0)))
    _drive(warm, law, min(duration, 20.0 * period), period)
    warmup = time.perf_counter() - tw
    model = AncfModel(sc, initial_velocity=float(law(0.0)))
    t0 = time.perf_counter()
    _drive(model, law, duration, period)
    wall = time.perf_counter() - t0
    snap = model.snapshot()
    return {
        "name": name, "elements": model.layout.n_elements, "dof": model.dof,
        "dt": sc.integrator.step_s, "sim_seconds": duration, "wall_seconds": wall,
        "real_time_factor": duration / wall if wall > 0 else math.inf,
        "steps": model.steps, "newton_iterations": model.newton_iterations,
        "jacobians": model.jacobian_evaluations, "tolerance": sc.integrator.newton_tolerance,
        "insertions": model.insertions, "warmup_seconds": warmup,
        "final_distance_m": snap.distance, "final_tension_n": snap.tension_subsatellite,
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tss_dynamics.bench", description=__doc__.split("\n")[0])
    parser.add_argument("--json", action="store_true", help="one JSON object per line")
    parser.add_argument("--case", choices=CASES, action="append",
                        help="run only this case (repeatable); default: all")
    parser.add_argument("--profile", metavar="CSV", default=None,
                        help="deployment_mission follows this planner profile CSV (./tss plan --out)")
    parser.add_argument("--sim-seconds", type=float, default=None,
                        help="override the simulated duration of every case [s]")
    args = parser.parse_args(argv)
    for name in args.case or CASES:
        res = run_case(name, profile=args.profile, sim_seconds=args.sim_seconds)
        if args.json:
            print(json.dumps(res), flush=True)
        else:
            print(f"{res['name']}: {res['elements']} elements, {res['dof']} DOF, "
                  f"h = {res['dt']} s, {res['sim_seconds']:.0f} s simulated in "
                  f"{res['wall_seconds']:.2f} s wall = {res['real_time_factor']:.0f}x real "
                  f"time; {res['steps']} steps, {res['newton_iterations']} Newton iterations "
                  f"({res['jacobians']} Jacobians), tolerance {res['tolerance']:g}; "
                  f"{res['insertions']} insertions (compile/warm-up "
                  f"{res['warmup_seconds']:.1f} s, excluded)", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
