"""Gauss pseudospectral deployment planner for tethered satellites (physics.md §2, §5, §7).

Plain Python (NumPy, SciPy, CasADi/IPOPT); no ROS imports but the node's, and it never
imports tss_dynamics (the profile format and the dumbbell equations are tss_common's).
Modules, one per job:

``problem``       :class:`~tss_planner.problem.DeploymentProblem` from a Scenario or
                  explicit SI values; scaled dumbbell and objective.
``collocation``   Legendre–Gauss nodes, weights, Lagrange/Bernstein operators.
``mesh``          hp mesh, geometric clustering, ph refinement.
``transcription`` Base :class:`~tss_planner.transcription.Transcription`, Program, Solution.
``gpm``           :class:`~tss_planner.gpm.GaussPseudospectral` transcription.
``verify``        Forward integration of the SI dumbbell, final-state error.
``planner``       ``plan(...) -> PlanResult`` and ``plan_request(...)`` for the service.
``cli``, ``bench``, ``plot``  Entry points (``python -m tss_planner.cli``, ``.bench``).

Example::

    from tss_common.profile import write_profile_csv
    from tss_planner.planner import plan
    result = plan("default", objective="improved")
    if result.success:
        write_profile_csv("plan.csv", result)
"""
