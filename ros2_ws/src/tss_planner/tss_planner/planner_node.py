"""planner_node: serves ``tss_msgs/srv/PlanDeployment`` with the Gauss pseudospectral planner.

Parameters (defaults in ``config/planner.yaml``)
-------------------------------------------------
scenario : str
    Scenario that supplies the physical parameters (orbit, masses) and the planner
    defaults (weights, mesh, tolerance).
service_name : str
    Name of the service (default ``tss/plan_deployment``: relative, in the node's namespace).

A request plans from the scenario's initial state, or (``from_state``) from the start
state and mission time it carries, so a running mission can ask for a re-plan; the
response carries IPOPT's own status.  Requests are served one at a time in arrival order: a request that arrives while a
solve runs is queued (single-threaded executor), never dropped.  Bad or infeasible
requests return ``success: false`` with the reason; the node keeps serving.
"""

from __future__ import annotations

from rclpy.node import Node
from tss_msgs.srv import PlanDeployment

from tss_common import ros
from tss_common.ros import declare, run_node
from tss_common.scenario import load_scenario


class PlannerNode(Node):
    """Thin ROS wrapper of :func:`tss_planner.planner.plan_request`."""

    def __init__(self, **node_kwargs):
        super().__init__("planner", **node_kwargs)
        self.scenario = load_scenario(declare(self, "scenario", "default",
                                              "shipped scenario name or scenario YAML path"))
        name = declare(self, "service_name", ros.relative(ros.PLAN_SERVICE), "name of the plan_deployment service "
                       "(relative: in the node's namespace)")
        self.srv = self.create_service(PlanDeployment, name, self.on_request)
        self.served = 0
        self.get_logger().info(f"serving {name} for scenario '{self.scenario.name}' "
                               f"(requests are queued and solved one at a time)")

    def on_request(self, request: PlanDeployment.Request, response: PlanDeployment.Response):
        """Solve one request; never raises (a failure is a ``success: false`` response)."""
        self.served += 1
        # CasADi and SciPy (1.1 s of CPU to import) at the first request: a mission that
        # plans nothing starts its planner without them, beside the other nodes' start
        from tss_planner.planner import plan_request

        try:
            state = {}
            if request.from_state:  # a re-plan from the state of a running mission
                state = dict(initial_velocity=request.initial_velocity,
                             initial_angle=request.initial_angle,
                             initial_angle_rate=request.initial_angle_rate)
            result = plan_request(self.scenario, request.initial_length, request.final_length,
                                  request.duration, request.tension_min, request.tension_max,
                                  request.objective or None, int(request.collocation_points),
                                  start_time=request.start_time, strict=True if request.strict else None,
                                  **state)
            fill_response(response, result)
        except Exception as exc:  # a bug must not take the service down
            self.get_logger().error(f"planner crashed on request {self.served}: {exc!r}")
            response.success = False
            response.message = f"internal planner error: {exc}"
            return response
        text = (f"request {self.served} ({result.objective or request.objective}): "
                f"success={result.success}, status {result.solver_status}, cost {result.cost:.6g}, "
                f"final-state error {result.final_state_error_m:.3g} m, {result.iterations} iterations, "
                f"{result.solve_time_s:.3f} s, {result.collocation_points} points: {result.message}")
        if result.success:
            self.get_logger().info(text)
        else:
            self.get_logger().warning(text)
        return response


def fill_response(response: PlanDeployment.Response, result) -> None:
    """Copy a :class:`~tss_planner.planner.PlanResult` into the service response."""
    response.success = bool(result.success)
    response.message = result.message
    response.cost = float(result.cost)
    response.final_state_error = float(result.final_state_error_m)
    response.solve_time = float(result.solve_time_s)
    response.iterations = int(result.iterations)
    response.solver_status = str(result.solver_status)
    response.collocation_points = int(result.collocation_points)
    if result.success and result.profile is not None:
        p = result.profile
        start = result.problem.start_time_s if result.problem is not None else 0.0
        response.profile = ros.profile_message(
            start, result.objective, p.t, p.length, p.velocity, p.acceleration, p.tension,
            p.theta, p.theta_dot, result.cost, result.final_state_error_m)


def main(args=None) -> int:
    return run_node(PlannerNode, args, "planner_node")


if __name__ == "__main__":
    ros.exit_process(main())   # no interpreter teardown (tss_common.ros.exit_process)
