"""winch_controller_node: streams the deployment profile to the winch, a horizon of periods per message.

At start it obtains the deployment law: from the planner service (``source: planner``,
objective and constraints from the scenario's ``planner`` section, the objective
overridable by a parameter), from a profile CSV (``source: profile``) or from the
scenario's own ``deployment`` section (``source: scenario``).  A profile is published
latched on ``tss/plan`` (and so is a feedback re-plan, once the controller tracks it).  Then it streams the commands on ``tss/winch/command`` one
horizon per message (``horizon_s`` of control periods stamped at the first one,
``tss_msgs/msg/WinchCommand.msg``), up to ``lead_horizons`` horizons ahead of the
control period ``clock`` is in, so a lockstep dynamics node is deterministic and waits
only when its horizon runs out (a feedback controller would send a horizon of its
feedback period with no lead).  A constant or table law is published on ``tss/plan`` too, sampled at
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
control_period_s, velocity_min_m_s, velocity_max_m_s, acceleration_max_m_s2, mode
(``open_loop`` | ``feedback``), feedback_rate_hz (defaults: the scenario's ``winch``
section); state_wait_s (feedback: the longest wall-time wait for the state of an output
instant before its command goes out); horizon_s (default the scenario's
``winch.horizon_s``), lead_horizons, end_time_s (0 = the scenario's; no command
beyond it); min_subscribers, stats_file.

Topic and service names are relative (``tss/...``, ``clock``): they resolve in the node's
namespace (``/tss/...`` and ``/clock`` in the root one).

Feedback (``mode: feedback``): the node subscribes to ``tss/tether/state`` and hands
each state to :class:`tss_dynamics.feedback.FeedbackController`, which holds the law.
A horizon is then at most one feedback period long and streamed with no lead, and a
horizon that starts at an output instant waits for that instant's state, as the
offline runner orders them.
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import time

import numpy as np
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from tss_msgs.msg import DeploymentProfile, TetherState, WinchCommand
from tss_msgs.srv import PlanDeployment

from tss_common import ros
from tss_common.ros import declare, guard_node, run_node
from tss_common.scenario import load_scenario
from tss_dynamics import cdr, convert, horizon
from tss_dynamics.deployment import DeploymentError, ProfileLaw, make_law
from tss_dynamics.feedback import FeedbackDesignError, make_controller, tether_measurement
from tss_dynamics.winch import WinchController

COMMAND_QOS = ros.qos(ros.STREAM_DEPTH)
CLOCK_QOS = ros.qos(1)
"""Only the latest /clock matters to the stream: a backlog of older ones would make the
winch send one horizon per clock it works through and fall behind the dynamics."""


def _law_of_profile(prof) -> ProfileLaw:
    """The law of a ``DeploymentProfile`` message (mission time), with its planned state."""
    cols = {"t_s": list(prof.time), "length_m": list(prof.length), "velocity_m_s": list(prof.velocity),
            "theta_rad": list(prof.in_plane_angle), "theta_dot_rad_s": list(prof.in_plane_rate)}
    return ProfileLaw(list(prof.time), list(prof.velocity), list(prof.acceleration),
                      metadata={"objective": prof.objective}, source="planner service",
                      columns={k: v for k, v in cols.items() if len(v) == len(prof.time)})


class WinchNode(Node):
    """Thin ROS wrapper of :class:`tss_dynamics.winch.WinchController`."""

    def __init__(self, **node_kwargs):
        super().__init__("winch_controller", **node_kwargs)
        self.scenario = load_scenario(declare(self, "scenario", "default",
                                              "shipped scenario name or scenario YAML path"))
        w = self.scenario.winch
        declare(self, "source", "planner", "where the profile comes from: planner (the service) | "
                "profile (a CSV) | scenario (its deployment)")
        declare(self, "objective", "", "planner objective: optimal | improved; empty = the scenario's")
        declare(self, "profile_file", "", "deployment profile CSV; empty = the scenario's profile_file")
        declare(self, "service_name", ros.relative(ros.PLAN_SERVICE), "planner service to ask for the plan (relative: "
                "in the node's namespace)")
        declare(self, "service_timeout_s", 60.0, "wall time to wait for the planner service; 0 = no limit",
                unit="s", low=0.0)
        declare(self, "plan_timeout_s", 600.0, "wall time the planner may take to solve; 0 = no limit",
                unit="s", low=0.0)
        declare(self, "control_period_s", w.control_period_s, "winch control period; default the "
                "scenario's", unit="s", low=0.0)
        declare(self, "velocity_min_m_s", w.velocity_min_m_s, "lowest pay-out velocity (negative "
                "retrieves); default the scenario's", unit="m/s")
        declare(self, "velocity_max_m_s", w.velocity_max_m_s, "highest pay-out velocity; default the "
                "scenario's", unit="m/s")
        declare(self, "acceleration_max_m_s2", w.acceleration_max_m_s2, "largest pay-out acceleration "
                "magnitude; default the scenario's", unit="m/s^2", low=0.0)
        declare(self, "mode", w.mode, "winch control: open_loop (stream the plan) | feedback (track the "
                "planned state from /tss/tether/state); default the scenario's winch.mode")
        declare(self, "feedback_rate_hz", w.feedback.rate_hz, "rate of the feedback corrections; default "
                "the scenario's winch.feedback.rate_hz", unit="Hz", low=0.0)
        declare(self, "state_wait_s", 2.0, "wall time a feedback command due at an output instant waits "
                "for that instant's tether state before falling back to the plan", unit="s", low=0.0)
        pl = self.scenario.planner
        declare(self, "initial_length_m", self.scenario.initial.length_m, "deployed length at the start "
                "of the plan; default the scenario's", unit="m", low=0.0)
        declare(self, "final_length_m", pl.final_length_m, "deployed length the plan ends at; default the "
                "scenario's", unit="m", low=0.0)
        declare(self, "duration_s", pl.duration_s, "duration of the plan; default the scenario's", unit="s",
                low=0.0)
        declare(self, "tension_min_n", pl.tension_min_n, "lowest tension the plan may ask; default the "
                "scenario's", unit="N")
        declare(self, "tension_max_n", pl.tension_max_n, "highest tension the plan may ask; default the "
                "scenario's", unit="N")
        declare(self, "min_subscribers", 0, "start once the command publisher has this many subscribers",
                low=0)
        declare(self, "stats_file", "", "JSON file of the messages published per topic, written at exit")
        declare(self, "horizon_s", 0.0, "simulation time one command message covers; 0 = the scenario's "
                "winch.horizon_s (feedback: at most one feedback period)", unit="s", low=0.0)
        declare(self, "lead_horizons", 50, "horizons streamed ahead of the /clock period (open loop; "
                "feedback streams none ahead)", low=0)
        declare(self, "end_time_s", 0.0, "last commanded time; 0 = the scenario's end_time_s", unit="s",
                low=0.0)
        p = self.get_parameter
        self.winch = dataclasses.replace(
            w, control_period_s=p("control_period_s").value, velocity_min_m_s=p("velocity_min_m_s").value,
            velocity_max_m_s=p("velocity_max_m_s").value, acceleration_max_m_s2=p("acceleration_max_m_s2").value,
            mode=p("mode").value,
            feedback=dataclasses.replace(w.feedback, rate_hz=p("feedback_rate_hz").value))
        self._check_winch()

        self.cmd_pub = self.create_publisher(WinchCommand, ros.relative(ros.WINCH_COMMAND), COMMAND_QOS)
        self.plan_pub = self.create_publisher(DeploymentProfile, ros.relative(ros.PLAN), ros.LATCHED_QOS)
        self.create_subscription(Clock, ros.relative(ros.CLOCK), self.on_clock, CLOCK_QOS)
        self.state_t = -1.0
        self.state_wait_since = None
        if self.winch.mode == "feedback":
            self.create_subscription(TetherState, ros.relative(ros.TETHER_STATE), self.on_state, COMMAND_QOS)
        self.controller: WinchController | None = None
        self.next_horizon = 0
        self.subscribed = False
        self.recent: dict[int, list] = {}  # horizons sent that the clock has not left
        self.last_clock_k = -1
        feedback = self.winch.mode == "feedback"
        self.horizon = horizon.periods_per_horizon(p("horizon_s").value or horizon.command_horizon_s(self.winch),
                                                   self.winch.control_period_s)
        self.lead = 0 if feedback else int(p("lead_horizons").value)  # feedback: from the latest state
        end = p("end_time_s").value or self.scenario.end_time_s
        self.n_periods = horizon.period_count(end, self.winch.control_period_s)
        self.pending_k: int | None = None
        self.published = 0
        self.refused = 0
        self.first_refusal = ""
        self.failure = ""
        self.client = None
        self.future = None
        self.replan_future = None
        self.request_started = None
        self.plans_published = 0
        self.guard = guard_node(self, [ros.relative(ros.CLOCK)])
        self.exit_code = None   # a failure in a future's callback (tss_common.ros.spin exits with it)
        self.timer = self.create_timer(0.05, self.on_setup)

    # -- obtaining the profile -------------------------------------------------------
    def on_setup(self) -> None:
        """Build the controller once (asynchronously when the planner service is used);
        the timer stops once it stands (it woke the node 20 times a second for nothing)."""
        if self.controller is not None:
            self.timer.cancel()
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
        with self._ending_in_callback():
            self._take_plan(future)

    @contextlib.contextmanager
    def _ending_in_callback(self):
        """A future's done callback must not raise (the EventsExecutor crashes on it,
        :func:`tss_common.ros.make_executor`): a failure (:meth:`_fail`) there ends the
        run through :attr:`exit_code`."""
        try:
            yield
        except SystemExit as exc:
            self.exit_code = int(exc.code or 0)

    def _take_plan(self, future) -> None:
        res = future.result()
        if res is None or not res.success:
            self._fail(f"the planner refused: {res.message if res else 'no answer'}")
            return
        self.get_logger().info(f"plan received: cost {res.cost:.6g}, final-state error "
                               f"{res.final_state_error:.3g} m, solved in {res.solve_time:.2f} s")
        self._use(_law_of_profile(res.profile), res.profile)

    # -- re-planning (feedback, winch.feedback.replan_threshold_rad) -------------------
    def _ask_replan(self) -> None:
        """The controller asked for a plan from the measured state: one request to the
        planner service (``from_state``), the stream held until it is answered (the
        offline runner's order: state, re-plan, then the next command)."""
        if self.replan_future is not None:
            return
        t, length, velocity, theta, theta_dot = self.controller.replan_request
        if self.client is None:
            self.client = self.create_client(PlanDeployment, self.get_parameter("service_name").value)
        if not self.client.service_is_ready():
            self.controller.replan_answer(None, "no planner service to re-plan with")
            return
        pl = self.scenario.planner
        req = PlanDeployment.Request(
            initial_length=length, final_length=pl.final_length_m, duration=pl.duration_s - t,
            tension_min=pl.tension_min_n, tension_max=pl.tension_max_n, objective=pl.objective,
            collocation_points=0, from_state=True, initial_velocity=velocity,
            initial_angle=theta, initial_angle_rate=theta_dot, start_time=t, strict=pl.strict)
        self.get_logger().info(f"re-plan requested at t = {t:.6g} s from L = {length:.6g} m, "
                               f"theta = {theta:.4g} rad")
        self.replan_future = self.client.call_async(req)
        self.replan_future.add_done_callback(self.on_replan)

    def on_replan(self, future) -> None:
        with self._ending_in_callback():
            self._take_replan(future)

    def _take_replan(self, future) -> None:
        res = future.result()
        if res is None or not res.success:
            self.controller.replan_answer(None, f"the planner refused: {res.message if res else 'no answer'}")
        else:
            self.controller.replan_answer(
                _law_of_profile(res.profile),
                f"re-planned from t = {res.profile.time[0]:.6g} s: cost {res.cost:.6g}, "
                f"final-state error {res.final_state_error:.3g} m")
            if self.controller.events[-1][1] == "replanned":  # tracked: the plan flown from now on
                self.plan_pub.publish(res.profile)
                self.plans_published += 1
        self.get_logger().info(f"re-plan answered: {self.controller.events[-1][1]}")
        self.replan_future = None
        if self.pending_k is not None:
            self._send(self.pending_k)

    def _profile_msg_from_law(self, law: ProfileLaw):
        return convert.law_profile_message(law, self.scenario.initial.length_m)

    def _profile_msg_sampled(self, law):
        """The profile a constant or table law flies, sampled at 1 Hz to the law's last
        breakpoint (a table) or the scenario's end (a constant velocity), so the profile
        ends where the deployment does; tension and angles are not known without a plan
        and are left empty."""

        t_end = law.end_time if law.end_time > 0.0 else self.scenario.end_time_s
        t = np.arange(0.0, np.floor(t_end) + 1.0, 1.0)
        length = self.scenario.initial.length_m + np.asarray(law.displacement(t), dtype=float)
        return ros.profile_message(0.0, law.kind, t, length, law.velocity(t), law.acceleration(t),
                                   [], [], [], float("nan"), float("nan"))

    def _use(self, law, profile_msg) -> None:
        try:
            self.controller = make_controller(law, dataclasses.replace(self.scenario, winch=self.winch))
        except FeedbackDesignError as exc:
            self._fail(f"winch.mode feedback: {exc}")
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

    def on_state(self, msg: TetherState) -> None:
        """Feedback: hand the measured state to the controller (the law is in
        :mod:`tss_dynamics.feedback`); a command waiting for this state goes out."""
        t = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
        self.state_t = t
        if self.controller is not None and hasattr(self.controller, "observe"):
            nodes = [(p.x, p.y, p.z) for p in msg.node_positions]
            rates = [(v.x, v.y, v.z) for v in msg.node_velocities]
            self.controller.observe(t, msg.deployed_length, msg.deployment_velocity,
                                    msg.in_plane_angle, msg.in_plane_angle_rate,
                                    tether_measurement(nodes, rates, msg.tension_master)
                                    if len(nodes) >= 2 and len(rates) == len(nodes) else None)
            if self.controller.replan_request is not None:
                self._ask_replan()
        if self.pending_k is not None and self.controller is not None:
            self._send(self.pending_k)

    def _awaits_state(self, k: int) -> bool:
        """Feedback: period k starts at an output instant whose state has not arrived yet
        (the offline runner's order: that state first, then the command).  Waits at most
        ``state_wait_s`` of wall time, then sends without it (the controller falls back to
        the plan after its state timeout)."""
        if not hasattr(self.controller, "observe"):
            return False
        t0 = k * self.winch.control_period_s
        out_dt = 1.0 / self.scenario.output.rate_hz
        if abs(t0 / out_dt - round(t0 / out_dt)) > 1e-6 or self.state_t >= t0 - 1e-9:
            self.state_wait_since = None
            return False
        now = time.monotonic()
        self.state_wait_since = self.state_wait_since or now
        return now - self.state_wait_since < self.get_parameter("state_wait_s").value

    def _send(self, k: int) -> None:
        """Send every horizon not yet sent up to the lead; a clock repeated while the
        dynamics waits (it lost nothing but may have joined late) re-sends k's horizon.
        Feedback: a horizon that starts at an output instant waits for its state."""
        if not self.subscribed:
            need = int(self.get_parameter("min_subscribers").value)
            if self.cmd_pub.get_subscription_count() < need:
                self.pending_k = k
                return
            self.subscribed = True   # matched once: the stream starts and never waits again
        if self.replan_future is not None or (
                self.next_horizon <= horizon.horizon_index(k, self.horizon)
                and self._awaits_state(self.next_horizon * self.horizon)):
            self.pending_k = k
            return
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
        periods = horizon.horizon_periods_of(m, self.horizon, self.n_periods)
        cmds = self.controller.horizon(periods.start, periods.stop)
        for cmd in cmds:
            if cmd.accepted:   # the limiter accepted it as sent
                continue
            self.refused += 1
            self.first_refusal = self.first_refusal or f"t = {cmd.t:.3f} s: {cmd.reason}"
            self.get_logger().error(
                f"command for t = {cmd.t:.3f} s refused ({cmd.reason}); sending hold "
                f"velocity {cmd.velocity:.6g} m/s instead")
            unsafe = self.controller.limiter.check(cmd.velocity, cmd.acceleration, cmd.duration)
            if unsafe:  # the hold itself would break a limit: never sent
                self._fail(f"internal error: the command for t = {cmd.t:.3f} s breaks a limit ({unsafe})")
        return cmds

    def _publish_horizon(self, m: int, cmds: list) -> None:
        self.cmd_pub.publish(cdr.horizon_command(cmds, self.winch.control_period_s))
        self.published += 1

    def _check_winch(self) -> None:
        if (self.winch.mode == "feedback"
                and self.winch.feedback.rate_hz * self.winch.control_period_s > 1.0 + 1e-9):
            self._fail(f"feedback_rate_hz = {self.winch.feedback.rate_hz:g} Hz exceeds the control "
                       f"rate {1.0 / self.winch.control_period_s:g} Hz")
        if self.winch.mode not in ("open_loop", "feedback"):
            self._fail(f"mode {self.winch.mode!r}: use open_loop or feedback")

    def _fail(self, why: str) -> None:
        self.failure = why
        self.get_logger().error(why)
        raise SystemExit(1)

    def on_shutdown(self) -> None:
        """Write the statistics file and let the last commands be acknowledged."""
        stats = self.get_parameter("stats_file").value
        if stats:
            with open(stats, "w") as f:
                json.dump({"node": "winch", "published": {ros.WINCH_COMMAND: self.published,
                                                          ros.PLAN: self.plans_published},
                           "refused": self.refused, "first_refusal": self.first_refusal,
                           "mode": self.winch.mode,
                           "controller_events": list(getattr(self.controller, "events", [])),
                           "failure": self.failure, "cpu_s": time.process_time()}, f)
        ros.flush_publishers(self, [self.cmd_pub])


def main(args=None) -> int:
    return run_node(WinchNode, args, "winch_controller_node")


if __name__ == "__main__":
    ros.exit_process(main())   # no interpreter teardown (tss_common.ros.exit_process)
