"""`./tss bench --pipeline` on a tiny scenario: the three walls, their ratios (consistent
with the walls), the elements and the simulated time, as a table and as JSON."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from tss_bringup.pipeline_bench import pipeline, table

KEYS = {"core_s", "simulate_s", "mission_s", "simulate_ratio", "mission_ratio", "elements", "sim_seconds",
        "core_cpu_s", "simulate_cpu_s", "mission_cpu_s", "simulate_cpu_ratio", "mission_cpu_ratio"}


def test_pipeline_walls_and_ratios(module_domain):
    res = pipeline("smoke", end_time=20.0, domain_id=module_domain)
    assert KEYS <= set(res) and not res["failure"], res
    assert res["sim_seconds"] == pytest.approx(20.0)
    assert res["elements"] >= 1
    for k in ("core_s", "simulate_s", "mission_s"):
        assert res[k] > 0.0
    assert res["simulate_ratio"] == pytest.approx(res["simulate_s"] / res["core_s"], rel=1e-12)
    assert res["mission_ratio"] == pytest.approx(res["mission_s"] / res["core_s"], rel=1e-12)
    assert res["mission_cpu_ratio"] == pytest.approx(res["mission_cpu_s"] / res["core_cpu_s"], rel=1e-12)
    assert 0.0 < res["simulate_model_s"] < res["simulate_s"]   # the model's share of simulate
    assert res["simulate_model_ratio"] == pytest.approx(res["simulate_s"] / res["simulate_model_s"], rel=1e-12)
    assert res["mission_cpu_s"] > 0.0  # the node processes are counted
    cpu = res["mission_node_cpu_s"]    # each node's own figure, within the mission's total
    assert set(cpu) == {"dynamics", "winch", "recorder"} and min(cpu.values()) > 0.0, cpu
    assert sum(cpu.values()) <= res["mission_cpu_s"], (cpu, res["mission_cpu_s"])
    text = table(res)
    assert "simulate" in text and f"{res['mission_ratio']:.2f}" in text


def test_cli_refuses_an_unknown_scenario_in_one_sentence():
    out = subprocess.run([sys.executable, "-m", "tss_bringup.bench", "--pipeline", "--scenario", "no-such"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode != 0
    assert "no-such" in out.stderr and "Traceback" not in out.stderr
    with pytest.raises(json.JSONDecodeError):
        json.loads(out.stdout or "x")
