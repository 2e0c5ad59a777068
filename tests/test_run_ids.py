"""Strings that look like numbers reach the nodes as strings: a mission's run id (12 hex
digits, once ``55233222e300``, which rcl's parameter parser read as a double, so the
recorder refused its string parameter and the mission failed) and any string parameter
the runner writes into a node's parameter file."""

from __future__ import annotations

import re

import pytest
import rclpy

from tss_bringup.mission import write_params_file
from tss_common.ros import new_run_id, node_run_id, run_node_name


def test_run_ids_are_hex_and_never_read_as_numbers():
    for _ in range(5000):
        rid = new_run_id()
        assert re.fullmatch(r"[0-9a-f]{12}", rid) and rid[0] in "abcdf"
        assert node_run_id(run_node_name("recorder", rid)) == rid
        with pytest.raises(ValueError):
            float(rid)


def test_number_like_strings_arrive_as_strings(tmp_path):
    values = {"run_id": "55233222e300", "digits": "123456789012", "scenario": "2024",
              "flag": True, "rate": 1.5, "count": 3}
    path = write_params_file(tmp_path / "params.yaml", values)
    ctx = rclpy.Context()
    rclpy.init(args=["--ros-args", "--params-file", str(path)], context=ctx)
    try:
        node = rclpy.create_node("params_probe", context=ctx, start_parameter_services=False)
        try:
            got = {k: node.declare_parameter(k, type(v)()).value for k, v in values.items()}
        finally:
            node.destroy_node()
    finally:
        rclpy.shutdown(context=ctx)
    assert got == values
