"""The mission runner's own node: progress from ``tss/tether/state``, the plan's arrival,
and the runs' foreign-traffic check (:mod:`tss_bringup.mission`)."""

from __future__ import annotations

import time

import rclpy
from rclpy.signals import SignalHandlerOptions
from tss_msgs.msg import DeploymentProfile, TetherState

from tss_bringup.progress import Progress
from tss_common.ros import LATCHED_QOS, RunGuard, make_executor, qos, run_node_name, take_pending
from tss_dynamics import cdr


class Monitor:
    """The runner's own node (a node of the run, in its namespace): progress, the plan's
    arrival, and the same foreign-traffic check as the nodes."""

    def __init__(self, env: dict, run_id: str, namespace: str, end_time: float, label: str, show: bool,
                 planning: bool = False):
        self.end_time = end_time
        self.prog = Progress(label) if show else None
        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx, domain_id=int(env.get("ROS_DOMAIN_ID", "0")),
                   signal_handler_options=SignalHandlerOptions.NO)  # the runner handles signals
        self.node = rclpy.create_node(run_node_name("mission_monitor", run_id) if run_id else "mission_monitor",
                                      namespace=namespace or None, context=self.ctx)
        self.last_t = 0.0
        self.plan_received = False
        self.planning = planning
        self.started = time.monotonic()
        # raw: the stamp is read from the bytes; a state is decoded only for a progress line
        self.state_sub = self.node.create_subscription(TetherState, "tss/tether/state", self.on_state, qos(100),
                                                       raw=True)
        self.node.create_subscription(DeploymentProfile, "tss/plan", self.on_plan, LATCHED_QOS)
        self.guard = RunGuard(self.node, ["tss/winch/command", "tss/tether/state", "clock"]) if run_id else None
        # the nodes' executor (events: dispatched in C++), not the SingleThreadedExecutor,
        # which rebuilt its wait set for each of the 10 000 states of a default run (7 s
        # of the runner's CPU, on a machine the nodes share)
        self.executor = make_executor(self.ctx)
        self.executor.add_node(self.node)

    def on_plan(self, msg) -> None:
        self.plan_received = True

    def on_state(self, data: bytes) -> None:
        """The latest queued state (serialized CDR): its stamp and, when a progress line is
        due, its scalars, read from the bytes (:mod:`tss_dynamics.cdr`)."""
        data = ([data] + take_pending(self.state_sub))[-1]
        t = cdr.header_stamp(data)
        self.last_t = t
        if self.prog is not None and self.prog.due():
            length, tension, _, slack = cdr.tether_state_figures(data)
            self.prog(t / self.end_time, f"t = {t:8.1f} s  L = {length:7.2f} m  "
                                         f"T = {tension:7.4f} N  slack = {slack}")

    def spin(self, duration: float, caught: list) -> None:
        """Spin for about ``duration`` s (less if a signal is ``caught``); raise
        ForeignTraffic if another run's publisher is seen."""
        end = time.monotonic() + duration
        while time.monotonic() < end and not caught:
            self.executor.spin_once(timeout_sec=0.05)
        if self.guard is not None:
            self.guard.check()
        if self.prog is not None and self.planning and not self.plan_received and self.last_t == 0.0:
            self.prog(0.0, f"waiting for the plan: the planner is solving "
                           f"({time.monotonic() - self.started:.0f} s)")

    def close(self) -> None:
        if self.prog is not None:
            self.prog.done(f"t = {self.last_t:.1f} s")
        self.node.destroy_node()
        self.ctx.try_shutdown()
