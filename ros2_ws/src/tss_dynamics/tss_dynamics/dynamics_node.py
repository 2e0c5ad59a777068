"""dynamics_node: integrates the tethered system and publishes its state.

Parameters (defaults in ``config/dynamics.yaml``)
-------------------------------------------------
scenario : str
    Shipped scenario name or YAML path.
model : str
    ``ancf`` | ``dumbbell`` | ``analytic`` | ``lumped``; empty = the scenario's.
publish_rate_hz : float
    State publication rate in simulation time; 0 = the scenario's ``output.rate_hz``.
real_time_factor : float
    Simulated seconds per wall second; 0 = as fast as possible.
lockstep : bool
    Integrate a control period only with the winch command stamped for it
    (deterministic runs faster than real time).  Commands come one per period or a
    horizon of ``winch.horizon_s`` per message (``tss_msgs/msg/WinchCommand.msg``);
    the node integrates as long as it holds commands and waits only when they run out
    (it first takes every command message queued for it: the executor hands over one
    per wait cycle).
command_timeout_s : float
    Wall time a lockstep period may wait for its command before the run ends (after the
    first command), and the wait for ``min_subscribers`` at the start.
first_command_timeout_s : float
    Wall time to wait for the first command (the winch may still be waiting for its
    plan); 0 = as long as it takes (the mission runner watches the planner and the
    winch and stops the run with the reason when either fails).
end_time_s : float
    0 = the scenario's ``end_time_s``.
exit_at_end : bool
    Shut the node down when the end time is reached (missions); else keep serving.
stats_file : str
    If set, a JSON file with the number of messages published per topic, at exit.
min_subscribers : int
    Start only when every state publisher has this many subscribers (e.g. the
    recorder), so that nothing is published before it can be recorded.

``/clock`` is published at every horizon start, every state publication and the end
(:func:`tss_dynamics.horizon.clock_due`), and repeated every 0.5 s of wall time while
waiting for a command.

The model starts at the pay-out velocity of the winch's first plan on ``tss/plan`` at
t = 0, as offline (``runner.run``: the law's velocity at t = 0), and publishes the state
at t = 0 before the first command, so that a feedback winch can start from it
(``winch.feedback.start_velocity: measured``); without a plan (commands alone, e.g.
``./tss replay --resimulate``) it starts at the first command's velocity.

Publishes ``clock``, ``tss/tether/state``, ``tss/tether/nodes``, ``tss/tether/markers``,
``tss/master/state``, ``tss/subsatellite/state``, ``tss/view_frame`` (and ``tf_static``);
subscribes ``tss/winch/command`` and ``tss/plan``.  The names are relative: ``/tss/...`` and ``/clock`` in
the root namespace, ``/<ns>/tss/...`` and ``/<ns>/clock`` in the namespace ``/<ns>``
(``--ros-args -r __ns:=/<ns>``); each can be remapped with ``--ros-args -r``.
"""

from __future__ import annotations

import json
import time
from collections import Counter

import numpy as np
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rosgraph_msgs.msg import Clock
from geometry_msgs.msg import PoseArray, TransformStamped
from tss_msgs.msg import DeploymentProfile, SatelliteState, TetherState, WinchCommand
from visualization_msgs.msg import MarkerArray

from tss_common import ros
from tss_common.ros import declare, guard_node, run_node, take_pending
from tss_common.scenario import load_scenario
from tss_dynamics import cdr, convert, horizon
from tss_dynamics.interface import SolverFailure
from tss_dynamics.models import make_model, model_class
from tss_dynamics.warm import load_kernels
from tss_dynamics.winch import WinchLimiter

TICK_BUDGET_S = 0.1
"""Wall time one timer callback may spend integrating before the executor runs again [s]
(each executor cycle rebuilds its wait set in Python: 0.02 s made it 1.3 of the 10 000 s
default mission's seconds; the commands come in by :meth:`DynamicsNode._take_queued`
within a tick, so only the guard, signals and late joiners wait for the next cycle)."""
STATE_QOS = ros.qos(ros.STREAM_DEPTH)


class DynamicsNode(Node):
    """Thin ROS wrapper of a :class:`~tss_dynamics.interface.TetherModel`."""

    def __init__(self, qos: QoSProfile = STATE_QOS, **node_kwargs):
        super().__init__("dynamics", **node_kwargs)
        declare(self, "scenario", "default", "shipped scenario name or scenario YAML path")
        declare(self, "model", "", "ancf | dumbbell | analytic | lumped; empty = the scenario's")
        declare(self, "publish_rate_hz", 0.0, "state publication rate in simulation time; 0 = the "
                "scenario's output.rate_hz", unit="Hz", low=0.0)
        declare(self, "real_time_factor", 0.0, "simulated seconds per wall second; 0 = as fast as possible",
                low=0.0)
        declare(self, "lockstep", True, "wait each control period for the winch command stamped for it")
        declare(self, "command_timeout_s", 10.0, "wall time a lockstep period (and the wait for "
                "min_subscribers) may wait before the run ends", unit="s", low=0.0)
        declare(self, "first_command_timeout_s", 60.0, "wall time to wait for the first command; "
                "0 = as long as it takes", unit="s", low=0.0)
        declare(self, "end_time_s", 0.0, "simulation end time; 0 = the scenario's end_time_s", unit="s",
                low=0.0)
        declare(self, "exit_at_end", True, "shut the node down at the end time, else keep serving")
        declare(self, "stats_file", "", "JSON file of the messages published per topic, written at exit")
        declare(self, "min_subscribers", 0, "start once every state publisher has this many subscribers",
                low=0)

        p = self.get_parameter
        self.scenario = load_scenario(p("scenario").value)
        self.model_name = p("model").value or self.scenario.model
        self.model = None  # built at the first plan's (else the first command's) velocity at t = 0
        self.plan_velocity = None   # the first plan's pay-out velocity at t = 0 [m/s]
        self.period = self.scenario.winch.control_period_s
        rate = p("publish_rate_hz").value or self.scenario.output.rate_hz
        self.publish_every = max(1, int(round(1.0 / (rate * self.period))))
        self.rtf = float(p("real_time_factor").value)
        self.lockstep = bool(p("lockstep").value)
        self.timeout = float(p("command_timeout_s").value)
        self.first_timeout = float(p("first_command_timeout_s").value)
        self.end_time = p("end_time_s").value or self.scenario.end_time_s
        self.n_periods = horizon.period_count(self.end_time, self.period)
        self.horizon = horizon.periods_per_horizon(horizon.command_horizon_s(self.scenario.winch), self.period)
        self.limiter = WinchLimiter(self.scenario.winch)

        types = {ros.CLOCK: Clock, ros.TETHER_STATE: TetherState, ros.TETHER_NODES: PoseArray,
                 ros.TETHER_MARKERS: MarkerArray, ros.MASTER_STATE: SatelliteState,
                 ros.SUBSATELLITE_STATE: SatelliteState}
        # keyed by the bag's names; relative on the wire (ros.relative: in the node's namespace)
        self.pub = {topic: self.create_publisher(cls, ros.relative(topic), qos) for topic, cls in types.items()}
        self.cmd_sub = self.create_subscription(WinchCommand, ros.relative(ros.WINCH_COMMAND), self.on_command, qos)
        self.plan_sub = self.create_subscription(DeploymentProfile, ros.relative(ros.PLAN), self.on_plan,
                                                 ros.LATCHED_QOS)
        self.guard = guard_node(self, [ros.relative(t) for t in (ros.WINCH_COMMAND, *self.pub)])
        self.stats_written = False
        self.counts: Counter = Counter()
        self._publish_view_frame()
        self.rejected = 0
        self.waits = 0                   # times the stepping stopped for want of a command
        self.commands: dict[int, tuple[float, float]] = {}
        self.current = (0.0, 0.0)
        self.k = 0                       # next control period to integrate
        self.waiting_since = None
        self.wall_start = None
        self.finished = False
        self.failure = ""
        self.exit_code = None            # set at the end of the run: tss_common.ros.spin exits with it
        self.last_clock_wall = 0.0
        self.get_logger().info(
            f"scenario '{self.scenario.name}', model {self.model_name}, {self.n_periods} control periods of "
            f"{self.period} s, lockstep={self.lockstep}, real_time_factor={self.rtf}")
        self.started = False
        model_class(self.model_name)  # its imports now, while the other nodes start, not after the first command
        self._load_kernels()
        self.timer = self.create_timer(0.001, self.on_tick)

    # -- callbacks -----------------------------------------------------------------
    def _load_kernels(self) -> None:
        """The model's compiled kernels, loaded now (:func:`tss_dynamics.warm.load_kernels`)
        while discovery runs in Fast DDS's threads; a model that cannot be built at rest is
        left to the real build, which reports why."""
        try:
            took = load_kernels(self.scenario, self.model_name)
        except (SolverFailure, ValueError, ArithmeticError) as exc:
            self.get_logger().debug(f"kernels not preloaded: {exc}")
            return
        self.get_logger().debug(f"kernels loaded in {took:.2f} s")

    def on_command(self, msg: WinchCommand) -> None:
        """Store a single command or each period of a horizon (``WinchCommand.msg``), and
        every command message queued behind it (:meth:`_take_queued`)."""
        self._store_message(msg)
        self._take_queued()
        if self.waiting_since is not None and self.k in self.commands:
            self.on_tick()   # it was waiting for this: step now, not at the next timer tick

    def _take_queued(self) -> None:
        """Store the command messages waiting in the subscription's queue: the executor
        delivers one per wait cycle, while one tick integrates many horizons, so without
        this the node would stop at every horizon for the next one although the winch
        streamed it long before (:func:`tss_common.ros.take_pending`)."""
        for msg in take_pending(self.cmd_sub):
            self._store_message(msg)

    def _store_message(self, msg: WinchCommand) -> None:
        if self.guard is not None:
            self.guard.check_topic(self.guard.topics[0])
        t = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
        k0 = int(round(t / self.period))
        if self._store_horizon(k0, msg.velocities, msg.accelerations):
            return
        try:
            periods = horizon.unpack(k0, msg.velocity, msg.acceleration, msg.velocities, msg.accelerations)
        except ValueError as exc:
            self.get_logger().error(f"winch command at t = {t:.3f} s ignored: {exc}")
            return
        for k, velocity, acceleration in periods:
            self._store_command(k, velocity, acceleration)

    def _store_horizon(self, k0: int, velocities, accelerations) -> bool:
        """Store a whole horizon from period ``k0`` at once when every period is new and the
        limiter accepts every command (:meth:`WinchLimiter.submit_horizon`: the verdicts of
        :meth:`_store_command`, one by one, without its per-command Python work); False
        otherwise (nothing stored: the caller goes period by period)."""
        n = len(velocities)
        if n == 0 or k0 < self.k or any(k in self.commands for k in range(k0, k0 + n)):
            return False
        v, a = [float(x) for x in velocities], [float(x) for x in accelerations]
        if not self.limiter.submit_horizon((k0 + n - 1) * self.period, v, a, self.period):
            return False
        self.commands.update(zip(range(k0, k0 + n), zip(v, a)))
        return True

    def on_plan(self, msg: DeploymentProfile) -> None:
        """The first plan's velocity at t = 0 starts the model (re-plans are the winch's)."""
        if self.plan_velocity is None and len(msg.velocity):
            self.plan_velocity = float(np.interp(0.0, msg.time, msg.velocity))
            self.on_tick()

    def _store_command(self, k: int, velocity: float, acceleration: float) -> None:
        """Store the command of period k after the limit check: a non-finite or
        over-limit command is rejected, logged, and the winch holds the velocity it had
        reached for that period (the run goes on).  Repeats are ignored."""
        if k < self.k or k in self.commands:
            return  # a repeat of a period already integrated or stored
        cmd = self.limiter.submit(k * self.period, velocity, acceleration, self.period)
        if not cmd.accepted:
            self.rejected += 1
            self.get_logger().error(f"winch command at t = {k * self.period:.3f} s rejected ({cmd.reason}); "
                                    f"holding {cmd.velocity:.6g} m/s")
        self.commands[k] = (cmd.velocity, cmd.acceleration)

    def on_tick(self) -> None:
        """Advance control periods while their commands (lockstep) and the wall clock allow,
        for at most :data:`TICK_BUDGET_S` of wall time, then let the executor deliver."""
        if self.finished:
            return
        now = time.monotonic()
        if not self.started:
            self._start(now)
            return
        if self.model is None and self.plan_velocity is not None:
            self._build_model(self.plan_velocity)   # and publish the state at t = 0
        deadline = now + TICK_BUDGET_S
        while not self.finished and self._step_one(now) and time.monotonic() < deadline:
            pass

    def _step_one(self, now: float) -> bool:
        """Integrate period k if its command is here (lockstep); False when it must wait."""
        if self.k >= self.n_periods:
            self._finish("end time reached")
            return False
        if self.rtf > 0.0 and time.monotonic() < self.wall_start + self.k * self.period / self.rtf:
            return False
        if self.k not in self.commands:
            self._take_queued()
        if self.k in self.commands:  # lockstep: the command stamped for this period
            self.current = self.commands.pop(self.k)
        elif self.lockstep or self.k == 0 and not self.commands:
            self._wait_for_command(now)
            return False
        self.waiting_since = None
        if self.model is None:
            self._build_model(self.current[0])
        t_end = min((self.k + 1) * self.period, self.end_time)
        try:
            self.model.advance(t_end, *self.current)
        except SolverFailure as exc:
            self._finish(f"solver failure at t = {self.model.t:.3f} s: {exc}", error=True)
            return False
        self.k += 1
        if self.k % self.publish_every == 0 or self.k >= self.n_periods:
            self._publish_state()
        if horizon.clock_due(self.k, self.horizon, self.publish_every, self.n_periods):
            self._publish_clock(self.k * self.period)
        return True

    def _wait_for_command(self, now: float) -> None:
        """No command for period k yet: time out, or repeat the clock for late joiners."""
        limit = self.first_timeout if self.k == 0 else self.timeout
        if self.waiting_since is None:
            self.waiting_since = now
            self.waits += 1
        elif limit > 0.0 and now - self.waiting_since > limit:
            self._finish(self._timeout_reason(limit), error=True)
        elif now - self.last_clock_wall > 0.5:   # late joiners: repeat the clock
            self._publish_clock(self.k * self.period)

    # -- helpers -------------------------------------------------------------------
    def _timeout_reason(self, limit: float) -> str:
        if self.k == 0:   # no command yet (the model may already stand, from the plan)
            return (f"no first winch command within {limit:g} s (first_command_timeout_s): the winch "
                    f"controller is not running or is still waiting for its plan")
        return (f"no winch command for t = {self.k * self.period:.3f} s within {limit:g} s "
                f"(command_timeout_s, lockstep): the winch controller stopped sending")

    def _start(self, now: float) -> None:
        """Publish the initial state once the required subscribers are matched."""
        need = int(self.get_parameter("min_subscribers").value)
        if self.waiting_since is None:
            self.waiting_since = now
        if any(pub.get_subscription_count() < need for pub in self.pub.values()):
            if now - self.waiting_since > self.timeout:
                self._finish(f"fewer than {need} subscriber(s) on the state topics after {self.timeout} s",
                             error=True)
            return
        self.started = True
        self.waiting_since = None
        self.wall_start = now
        self._publish_clock(0.0)

    def _build_model(self, initial_velocity: float) -> None:
        """The model, started with the pay-out velocity at t = 0 ``initial_velocity``
        [m/s] (the first plan's, else the first command's), and its state at t = 0."""
        self.model = make_model(self.scenario, self.model_name, initial_velocity=initial_velocity)
        self.wall_start = time.monotonic()
        self._publish_state()

    def _publish_view_frame(self) -> None:
        """Latch the z-up view frame (:func:`tss_dynamics.convert.view_frame_transform`)."""
        self.view_pub = self.create_publisher(TransformStamped, ros.relative(ros.VIEW_FRAME_TOPIC), ros.LATCHED_QOS)
        self.view_pub.publish(convert.view_frame_transform())
        self.counts[ros.VIEW_FRAME_TOPIC] += 1
        try:  # /tf_static for RViz where tf2_msgs exists (a stock install; not the pip wheels)
            tf = convert.view_frame_tf()
        except ImportError:
            return
        self.tf_pub = self.create_publisher(type(tf), "tf_static", ros.LATCHED_QOS)  # /tf_static in the root namespace
        self.tf_pub.publish(tf)

    def _publish(self, topic: str, msg) -> None:
        self.pub[topic].publish(msg)
        self.counts[topic] += 1

    def _publish_clock(self, t: float) -> None:
        self._publish(ros.CLOCK, cdr.clock(t))
        self.last_clock_wall = time.monotonic()

    def _publish_state(self) -> None:
        """The state messages, encoded from the snapshot arrays (:mod:`tss_dynamics.cdr`)."""
        for topic, data in cdr.snapshot_messages(self.model.snapshot(), convert.SATELLITE_MARKER_SIZE_M):
            self._publish(topic, data)

    def _finish(self, why: str, error: bool = False) -> None:
        self.finished = True
        self.failure = why if error else ""
        t = self.model.t if self.model is not None else 0.0
        if error:
            self.get_logger().error(f"run ended at t = {t:.3f} s: {why}")
        else:
            self.get_logger().info(f"run ended at t = {t:.3f} s: {why}")
        self._write_stats()
        self._drain()
        if self.get_parameter("exit_at_end").value:
            self.exit_code = 1 if error else 0   # not raised through the executor (tss_common.ros.spin)

    def _drain(self) -> None:
        """Deliver everything before going away: wait until every publisher's samples are
        acknowledged, all publishers in turn, for up to ``command_timeout_s`` (at least
        5 s) in all; a reader still behind (a loaded recorder taking its topics in turn)
        otherwise loses what it has not taken when the writers go."""
        ros.flush_publishers(self, self.pub.values(), max(5.0, self.timeout))

    def _write_stats(self) -> None:
        stats = self.get_parameter("stats_file").value
        if stats and not self.stats_written:
            self.stats_written = True
            t = self.model.t if self.model is not None else 0.0
            failure = self.failure or ("" if self.finished else f"stopped at t = {t:.3f} s before the end")
            with open(stats, "w") as f:
                json.dump({"node": "dynamics", "published": dict(self.counts), "failure": failure,
                           "rejected_commands": self.rejected, "t_end": t, "cpu_s": time.process_time(), "waits": self.waits,
                           "stepping_wall_s": self._stepping_wall()}, f)

    def _stepping_wall(self) -> float:
        """Wall seconds from the model's start to now (0 before it) [s]."""
        return time.monotonic() - self.wall_start if self.model is not None else 0.0

    def on_shutdown(self) -> None:
        """Statistics also when stopped by a signal or by foreign traffic."""
        self._write_stats()


def main(args=None) -> int:
    return run_node(DynamicsNode, args, "dynamics_node")


if __name__ == "__main__":
    ros.exit_process(main())   # no interpreter teardown (tss_common.ros.exit_process)
