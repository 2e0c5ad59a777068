"""Every parameter of every node says what it is (``ros2 param describe``): each node
is started as a process and asked through its standard parameter services, as the
ROS 2 CLI asks.  Every parameter has a description, a numeric range that holds its
value, is read-only (the nodes read their parameters once, at start), and is the set
documented with its default in the node's config YAML."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml

from rosproc import NodeProcess

SRC = Path(__file__).resolve().parents[1] / "ros2_ws" / "src"
#: rclpy declares these on every node itself
RCLPY_OWN = {"use_sim_time", "start_type_description_service"}
#: name suffix -> SI unit (longest suffix first)
UNITS = [("_m_s2", "m/s^2"), ("_m_s", "m/s"), ("_hz", "Hz"), ("_n", "N"), ("_m", "m"), ("_s", "s")]


def nodes(tmp_path):
    """module, node name, config file and parameters that keep the node waiting."""
    return [
        ("tss_dynamics.dynamics_node", "dynamics", "tss_dynamics/config/dynamics.yaml",
         {"scenario": "smoke", "first_command_timeout_s": 0.0}),
        ("tss_dynamics.winch_node", "winch_controller", "tss_dynamics/config/winch.yaml",
         {"scenario": "smoke", "service_name": "/nobody/serves/this", "service_timeout_s": 0.0}),
        ("tss_planner.planner_node", "planner", "tss_planner/config/planner.yaml", {"scenario": "smoke"}),
        ("tss_bringup.recorder_node", "recorder", "tss_bringup/config/recorder.yaml",
         {"bag": str(tmp_path / "bag")}),
        ("tss_bringup.live_view", "live_view", "tss_bringup/config/live_view.yaml", {"port": 0}),
    ]


def documented_parameters(path: Path, name: str) -> tuple[dict, set]:
    """The parameters a config YAML sets for node ``name``, and those it documents as
    comments (``# key: value``: taken from the scenario unless set)."""
    text = path.read_text()
    active = yaml.safe_load(text)[name]["ros__parameters"]
    derived = set(re.findall(r"^ {4}# ([a-z_0-9]+): ", text, flags=re.M))
    return active, derived


def call(node, ctx, srv_type, name, request, proc, timeout=120.0):
    import rclpy

    client = node.create_client(srv_type, name)
    from rosproc import wait_for_service

    wait_for_service(client, proc, timeout)
    future = client.call_async(request)
    executor = rclpy.executors.SingleThreadedExecutor(context=ctx)
    executor.add_node(node)
    executor.spin_until_future_complete(future, timeout_sec=timeout)
    executor.remove_node(node)
    assert future.done(), f"{name} did not answer:\n{proc.log()}"
    return future.result()


def test_every_node_parameter_is_described(tmp_path, ros_domain, ros_context):
    import rclpy
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import DescribeParameters, GetParameters, ListParameters, SetParameters

    procs = [(name, config, NodeProcess(module, params, ros_domain, tmp_path / f"{name}.log"))
             for module, name, config, params in nodes(tmp_path)]
    me = rclpy.create_node("describer", context=ros_context)
    try:
        for name, config, proc in procs:
            listed = call(me, ros_context, ListParameters, f"/{name}/list_parameters",
                          ListParameters.Request(), proc).result.names
            own = sorted(set(listed) - RCLPY_OWN)
            active, derived = documented_parameters(SRC / config, name)
            documented = sorted(set(active) | derived)
            assert own == documented, f"{name}: declared {own}, documented {documented}"
            described = call(me, ros_context, DescribeParameters, f"/{name}/describe_parameters",
                             DescribeParameters.Request(names=own), proc).descriptors
            values = call(me, ros_context, GetParameters, f"/{name}/get_parameters",
                          GetParameters.Request(names=own), proc).values
            for d, v in zip(described, values):
                assert d.name and d.description.strip(), f"{name}.{d.name} has no description"
                assert d.read_only, f"{name}.{d.name}"
                for rng, value in ((d.floating_point_range, v.double_value), (d.integer_range, v.integer_value)):
                    if rng:
                        assert rng[0].from_value <= value <= rng[0].to_value, f"{name}.{d.name}"
                unit = next((u for suffix, u in UNITS if d.name.endswith(suffix)), None)
                if unit:  # the unit its name announces ends its description
                    assert d.description.endswith(f"[{unit}]"), f"{name}.{d.name}: {d.description}"
            # read-only: ros2 param set is refused, with the reason
            req = SetParameters.Request(parameters=[Parameter(
                name="stats_file", value=ParameterValue(type=ParameterType.PARAMETER_STRING, string_value="x"))])
            if "stats_file" in own:
                (res,) = call(me, ros_context, SetParameters, f"/{name}/set_parameters", req, proc).results
                assert not res.successful and "read-only" in res.reason.lower().replace("read only", "read-only")
    finally:
        me.destroy_node()
        for _, _, proc in procs:
            proc.stop()


def test_a_value_out_of_range_is_one_sentence_and_exit_2(tmp_path, ros_domain):
    proc = NodeProcess("tss_dynamics.dynamics_node", {"scenario": "smoke", "command_timeout_s": -1.0},
                       ros_domain, tmp_path / "dyn.log")
    assert proc.proc.wait(120) == 2, proc.log()
    assert "parameter command_timeout_s must lie in [0.0, inf]" in proc.log()
    assert "Traceback" not in proc.log()


def test_the_shipped_winch_config_keeps_the_scenario_values(tmp_path, ros_domain, ros_context):
    """A copy of config/winch.yaml passed to a node flying another scenario takes that
    scenario's winch limits and plan request (issue 15: the file used to pin the default
    scenario's values over the one named)."""
    import rclpy
    from rcl_interfaces.srv import GetParameters

    scenario = tmp_path / "other.yaml"
    scenario.write_text("base: smoke\ninitial: {length_m: 12.5}\n"
                        "planner: {final_length_m: 80.0, duration_s: 200.0, tension_max_n: 0.3}\n"
                        "winch: {control_period_s: 0.2, velocity_max_m_s: 3.0, velocity_min_m_s: -2.0,\n"
                        "        acceleration_max_m_s2: 0.5}\n")
    config = SRC / "tss_dynamics/config/winch.yaml"
    expected = {"initial_length_m": 12.5, "final_length_m": 80.0, "duration_s": 200.0,
                "tension_max_n": 0.3, "control_period_s": 0.2, "velocity_max_m_s": 3.0,
                "velocity_min_m_s": -2.0, "acceleration_max_m_s2": 0.5}
    proc = NodeProcess("tss_dynamics.winch_node",
                       {"scenario": str(scenario), "service_name": "/nobody/serves/this",
                        "service_timeout_s": 0.0}, ros_domain, tmp_path / "winch.log", [config])
    me = rclpy.create_node("asker", context=ros_context)
    try:
        values = call(me, ros_context, GetParameters, "/winch_controller/get_parameters",
                      GetParameters.Request(names=list(expected)), proc).values
        assert {k: v.double_value for k, v in zip(expected, values)} == pytest.approx(expected)
    finally:
        me.destroy_node()
        proc.stop()
