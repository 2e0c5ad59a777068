"""winch_controller_node: streams the deployment profile to the winch, a horizon of periods per message.

At start it obtains the deployment law: from the planner service (``source: planner``,
objective and constraints from the scenario's ``planner`` section, the objective
overridable by a parameter), from a profile CSV (``source: profile``) or from the
scenario's own ``deployment`` section (``source: scenario``).  A profile is published
latched on ``/tss/plan``.  Then it streams the commands on ``/tss/winch/command`` one
horizon per message (``horizon_s`` of control periods stamped at the first one,
``tss_msgs/msg/WinchCommand.msg``), up to ``lead_horizons`` horizons ahead of the
control period ``/clock`` is in, so a lockstep dynamics node is deterministic and waits
only when its horizon runs out (a feedback controller would send a horizon of its
feedback period with no lead).  A constant or table law is published on ``/tss/plan`` too, sampled at
1 Hz (objective ``constant`` / ``table``, tension and angles empty), so the bag always
holds the profile that was flown.  Commands outside the velocity/acceleration limits or not finite are
refused and logged, never sent; the hold command goes out instead.

Parameters (defaults in ``config/winch.yaml``)
-----------------------------------------------
scenario, source, objective, profile_file, service_name, service_timeout_s (for the
service to appear; 0 = no limit), plan_timeout_s (for the answer, from the start of the
wait; 0 = no limit);
the plan request initial_length_m, final_length_m, duration_s, tension_min_n,
tension_max_n (defaults: the scenario's ``initial`` and ``planner`` sections);
control_period_s, velocity_min_m_s, velocity_max_m_s, acceleration_max_m_s2
(defaults: the scenario's ``winch`` section); horizon_s (default the scenario's
``winch.horizon_s``), lead_horizons, end_time_s (0 = the scenario's; no command
beyond it); min_subscribers, stats_file.
"""

from __future__ import annotations

import dataclasses
import json
import time

from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from tss_msgs.msg import DeploymentProfile, WinchCommand
from tss_msgs.srv import PlanDeployment

from tss_dynamics import cdr, convert, horizon
from tss_dynamics.deployment import DeploymentError, ProfileLaw, WinchController, make_law
from tss_dynamics.guard import guard_node
from tss_dynamics.scenario import load_scenario
from tss_dynamics.spin import run_node

COMMAND_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5000,
                         reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
CLOCK_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                       reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
"""Only the latest /clock matters to the stream: a backlog of older ones would make the
winch send one horizon per clock it works through and fall behind the dynamics."""
LATCHED_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                         reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


class WinchNode(Node):
    """Thin ROS wrapper of :class:`tss_dynamics.deployment.WinchController`."""

    def __init__(self, **node_kwargs):
        super().__init__("winch_controller", **node_kwargs)
        self.declare_parameter("scenario", "default")
        self.scenario = load_scenario(self.get_parameter("scenario").value)
        w = self.scenario.winch
        self.declare_parameter("source", "planner")
        self.declare_parameter("objective", "")
        self.declare_parameter("profile_file", "")
        self.declare_parameter("service_name", "/tss/plan_deployment")
        self.declare_parameter("service_timeout_s", 60.0)
        self.declare_parameter("plan_timeout_s", 600.0)
        self.declare_parameter("control_period_s", w.control_period_s)
        self.declare_parameter("velocity_min_m_s", w.velocity_min_m_s)
        self.declare_parameter("velocity_max_m_s", w.velocity_max_m_s)
        self.declare_parameter("acceleration_max_m_s2", w.acceleration_max_m_s2)
        pl = self.scenario.planner
        self.declare_parameter("initial_length_m", self.scenario.initial.length_m)
        self.declare_parameter("final_length_m", pl.final_length_m)
        self.declare_parameter("duration_s", pl.duration_s)
        self.declare_parameter("tension_min_n", pl.tension_min_n)
        self.declare_parameter("tension_max_n", pl.tension_max_n)
        self.declare_parameter("min_subscribers", 0)
        self.declare_parameter("stats_file", "")
        self.declare_parameter("horizon_s", 0.0)
        self.declare_parameter("lead_horizons", 50)
        self.declare_parameter("end_time_s", 0.0)
        p = self.get_parameter
        self.winch = dataclasses.replace(
            w, control_period_s=p("control_period_s").value, velocity_min_m_s=p("velocity_min_m_s").value,
            velocity_max_m_s=p("velocity_max_m_s").value, acceleration_max_m_s2=p("acceleration_max_m_s2").value)

        self.cmd_pub = self.create_publisher(WinchCommand, "/tss/winch/command", COMMAND_QOS)
        self.plan_pub = self.create_publisher(DeploymentProfile, "/tss/plan", LATCHED_QOS)
        self.create_subscription(Clock, "/clock", self.on_clock, CLOCK_QOS)
        self.controller: WinchController | None = None
        self.next_horizon = 0
        self.subscribed = False
        self.recent: dict[int, list] = {}  # horizons sent that the clock has not left
        self.last_clock_k = -1
        self.horizon = horizon.periods_per_horizon(p("horizon_s").value or w.horizon_s,
                                                   self.winch.control_period_s)
        self.lead = int(p("lead_horizons").value)
        end = p("end_time_s").value or self.scenario.end_time_s
        self.n_periods = horizon.period_count(end, self.winch.control_period_s)
        self.pending_k: int | None = None
        self.published = 0
        self.refused = 0
        self.first_refusal = ""
        self.failure = ""
        self.client = None
        self.future = None
        self.request_started = None
        self.plans_published = 0
        self.guard = guard_node(self, ["/clock"])
        self.timer = self.create_timer(0.05, self.on_setup)

    # -- obtaining the profile -------------------------------------------------------
    def on_setup(self) -> None:
        """Build the controller once (asynchronously when the planner service is used)."""
        if self.controller is not None:
            return
        source = self.get_parameter("source").value
        try:
            if source == "planner":
                self._request_plan()
            elif source == "profile":
                path = self.get_parameter("profile_file").value or self.scenario.deployment.profile_file
                law = ProfileLaw.read_csv(self.scenario.resolve_path(path))
                self._use(law, self._profile_msg_from_law(law))
            elif source == "scenario":
                law = make_law(self.scenario)
                msg = (self._profile_msg_from_law(law) if isinstance(law, ProfileLaw)
                       else self._profile_msg_sampled(law))
                self._use(law, msg)
            else:
                self._fail(f"unknown source {source!r}: use planner, profile or scenario")
        except DeploymentError as exc:
            self._fail(str(exc))

    def _request_plan(self) -> None:
        now = time.monotonic()
        if self.client is None:
            self.client = self.create_client(PlanDeployment, self.get_parameter("service_name").value)
            self.request_started = now
        if self.future is not None:
            self._watch_request(now)
            return
        if not self.client.service_is_ready():
            limit = self.get_parameter("service_timeout_s").value
            if limit > 0.0 and now - self.request_started > limit:
                self._fail("the planner service did not appear; is planner_node running?")
            return
        p = self.get_parameter
        req = PlanDeployment.Request(
            initial_length=p("initial_length_m").value, final_length=p("final_length_m").value,
            duration=p("duration_s").value, tension_min=p("tension_min_n").value,
            tension_max=p("tension_max_n").value,
            objective=p("objective").value or self.scenario.planner.objective, collocation_points=0)
        self.get_logger().info(f"requesting a '{req.objective}' plan {req.initial_length} m -> "
                               f"{req.final_length} m in {req.duration} s")
        self.future = self.client.call_async(req)
        self.future.add_done_callback(self.on_plan)

    def _watch_request(self, now: float) -> None:
        """The planner is solving: fail with what happened if it vanished or took too long."""
        if self.future.done():
            return
        if not self.client.service_is_ready():
            self._fail("the planner service went away while solving the plan request "
                       "(did planner_node die?)")
        limit = self.get_parameter("plan_timeout_s").value
        if limit > 0.0 and now - self.request_started > limit:
            self._fail(f"no plan {limit:g} s after the winch started asking: the planner was still "
                       f"solving (plan_timeout_s, `./tss mission --plan-timeout`)")

    def on_plan(self, future) -> None:
        res = future.result()
        if res is None or not res.success:
            self._fail(f"the planner refused: {res.message if res else 'no answer'}")
            return
        prof = res.profile
        law = ProfileLaw(list(prof.time), list(prof.velocity), list(prof.acceleration),
                         metadata={"objective": prof.objective}, source="planner service")
        self.get_logger().info(f"plan received: cost {res.cost:.6g}, final-state error "
                               f"{res.final_state_error:.3g} m, solved in {res.solve_time:.2f} s")
        self._use(law, prof)

    def _profile_msg_from_law(self, law: ProfileLaw):
        return convert.law_profile_message(law, self.scenario.initial.length_m)

    def _profile_msg_sampled(self, law):
        """The profile a constant or table law flies, sampled at 1 Hz to the law's last
        breakpoint (a table) or the scenario's end (a constant velocity), so the profile
        ends where the deployment does; tension and angles are not known without a plan
        and are left empty."""
        import numpy as np

        t_end = law.end_time if law.end_time > 0.0 else self.scenario.end_time_s
        t = np.arange(0.0, np.floor(t_end) + 1.0, 1.0)
        length = self.scenario.initial.length_m + np.asarray(law.displacement(t), dtype=float)
        return convert.profile_message(0.0, law.kind, t, length, law.velocity(t), law.acceleration(t),
                                       [], [], [], float("nan"), float("nan"))

    def _use(self, law, profile_msg) -> None:
        self.controller = WinchController(law, self.winch)
        if profile_msg is not None:
            self.plan_pub.publish(profile_msg)
            self.plans_published += 1
        self.get_logger().info(f"streaming commands every {self.winch.control_period_s} s of simulation time")
        if self.pending_k is not None:
            self._send(self.pending_k)

    # -- streaming -------------------------------------------------------------------
    def on_clock(self, msg: Clock) -> None:
        """Stream the horizons up to ``lead_horizons`` ahead of the clock's period."""
        t = msg.clock.sec + 1e-9 * msg.clock.nanosec
        k = int(t / self.winch.control_period_s + 1e-9)
        if self.controller is None:
            self.pending_k = k
            return
        self._send(k)

    def _send(self, k: int) -> None:
        """Send every horizon not yet sent up to the lead; a clock repeated while the
        dynamics waits (it lost nothing but may have joined late) re-sends k's horizon."""
        if not self.subscribed:
            need = int(self.get_parameter("min_subscribers").value)
            if self.cmd_pub.get_subscription_count() < need:
                self.pending_k = k
                return
            self.subscribed = True   # matched once: the stream starts and never waits again
        self.pending_k = None
        m = horizon.horizon_index(k, self.horizon)
        if k == self.last_clock_k and m in self.recent:
            self._publish_horizon(m, self.recent[m])
        self.last_clock_k = k
        last = min(m + self.lead, horizon.horizon_index(self.n_periods - 1, self.horizon))
        while self.next_horizon <= last:
            cmds = self._horizon_commands(self.next_horizon)
            self._publish_horizon(self.next_horizon, cmds)
            self.recent[self.next_horizon] = cmds
            self.next_horizon += 1
        for h in [h for h in self.recent if h < m]:
            del self.recent[h]

    def _horizon_commands(self, m: int) -> list:
        """The applied commands of horizon m, in period order; refusals logged (hold sent)."""
        cmds = []
        for k in horizon.horizon_periods_of(m, self.horizon, self.n_periods):
            cmd = self.controller.command(k)
            if not cmd.accepted:
                self.refused += 1
                self.first_refusal = self.first_refusal or f"t = {cmd.t:.3f} s: {cmd.reason}"
                self.get_logger().error(
                    f"command for t = {cmd.t:.3f} s refused ({cmd.reason}); sending hold "
                    f"velocity {cmd.velocity:.6g} m/s instead")
            unsafe = self.controller.limiter.check(cmd.velocity, cmd.acceleration, cmd.duration)
            if unsafe:  # the hold itself would break a limit: never sent
                self._fail(f"internal error: the command for t = {cmd.t:.3f} s breaks a limit ({unsafe})")
            cmds.append(cmd)
        return cmds

    def _publish_horizon(self, m: int, cmds: list) -> None:
        self.cmd_pub.publish(cdr.horizon_command(cmds, self.winch.control_period_s))
        self.published += 1

    def _fail(self, why: str) -> None:
        self.failure = why
        self.get_logger().error(why)
        raise SystemExit(1)

    def on_shutdown(self) -> None:
        """Write the statistics file and let the last commands be acknowledged."""
        stats = self.get_parameter("stats_file").value
        if stats:
            with open(stats, "w") as f:
                json.dump({"node": "winch", "published": {"/tss/winch/command": self.published,
                                                          "/tss/plan": self.plans_published},
                           "refused": self.refused, "first_refusal": self.first_refusal,
                           "failure": self.failure}, f)
        if self.context.ok():
            self.cmd_pub.wait_for_all_acked(Duration(seconds=2.0))


def main(args=None) -> int:
    return run_node(WinchNode, args, "winch_controller_node")


if __name__ == "__main__":
    raise SystemExit(main())
