"""Service round trip with planner_node in its own process and its own ROS domain:
a valid request is answered with a verified profile, each bad request with
success false and a reason, and the node keeps serving afterwards."""

import math
import time

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from tss_msgs.srv import PlanDeployment

from rosproc import wait_for_service


def call(planner, **fields):
    node, client, executor, proc = planner
    req = PlanDeployment.Request()
    base = dict(initial_length=10.0, final_length=600.0, duration=3000.0, tension_min=0.0,
                tension_max=0.4, objective="improved", collocation_points=0)
    base.update(fields)
    for k, v in base.items():
        setattr(req, k, v)
    future = client.call_async(req)
    end = time.monotonic() + 120.0
    while not future.done() and time.monotonic() < end:
        executor.spin_once(timeout_sec=0.2)
        assert proc.proc.poll() is None, "planner node died:\n" + proc.log()
    assert future.done(), "planner did not answer within 120 s"
    return future.result()


@pytest.fixture
def planner(start_node, ros_context):
    proc = start_node("tss_planner.planner_node", "planner", scenario="default")
    node = rclpy.create_node("plan_client", context=ros_context)
    client = node.create_client(PlanDeployment, "/tss/plan_deployment")
    executor = SingleThreadedExecutor(context=ros_context)
    executor.add_node(node)
    wait_for_service(client, proc)
    yield node, client, executor, proc
    node.destroy_node()


def test_round_trip_and_bad_requests_keep_the_node_serving(planner):
    proc = planner[3]
    ok = call(planner)
    assert ok.success, ok.message
    prof = ok.profile
    assert prof.objective == "improved" and len(prof.time) > 100
    assert prof.length[0] == pytest.approx(10.0, abs=1e-6)
    assert prof.length[-1] == pytest.approx(600.0, abs=0.1)
    assert ok.final_state_error < 0.1 and ok.iterations > 0 and ok.solve_time > 0
    assert ok.solver_status == "Solve_Succeeded" and ok.collocation_points > 0
    assert min(prof.tension) >= -1e-6 and max(prof.tension) <= 0.4 + 1e-6

    bad = [
        dict(tension_min=0.5, tension_max=0.1),
        dict(final_length=-5.0),
        dict(duration=0.0),
        dict(final_length=math.nan),
        dict(objective="fastest"),
        dict(final_length=60000.0, duration=300.0, tension_max=0.01),  # unreachable
    ]
    for fields in bad:
        r = call(planner, **fields)
        assert not r.success, fields
        assert len(r.message) > 20, (fields, r.message)
        assert len(r.profile.time) == 0
    again = call(planner, objective="optimal")
    assert again.success, again.message
    assert again.solver_status in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
    # a re-plan from a state off the vertical, at mission time 500 s
    state = dict(from_state=True, initial_length=100.0, initial_velocity=0.5,
                 initial_angle=0.1, initial_angle_rate=-1e-4, start_time=500.0, duration=2500.0)
    replan = call(planner, **state)
    assert replan.success, replan.message
    assert replan.profile.time[0] == pytest.approx(500.0) and replan.profile.time[-1] == 3000.0
    assert replan.profile.velocity[0] == pytest.approx(0.5, abs=1e-6)
    assert replan.profile.in_plane_angle[0] == pytest.approx(0.1, abs=1e-9)
    assert replan.profile.header.stamp.sec == 500
    assert proc.proc.poll() is None, "planner node died:\n" + proc.log()
