"""Command line and benchmark entry points, run in-process."""

import json

from tss_common.profile import read_profile_csv
from tss_planner import bench, cli

JSON_KEYS = {"success", "message", "objective", "cost", "final_state_error_m", "solve_time_s",
             "build_time_s",
             "iterations", "collocation_points", "solver_status", "solver_statuses",
             "start_time_s"}


def test_json_summary_and_exit_code(capsys):
    # (optimal: its switch passes cost seconds; test_reference.py checks that objective)
    assert cli.main(["--objective", "improved", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == JSON_KEYS and out["success"] and out["objective"] == "improved"
    assert out["final_state_error_m"] < 0.1


def test_out_writes_csv_and_png(tmp_path, capsys):
    csv = tmp_path / "plan.csv"
    assert cli.main(["--out", str(csv)]) == 0
    text = capsys.readouterr().out
    assert "OK" in text and "peak swing" in text
    png = csv.with_suffix(".png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    prof = read_profile_csv(csv)
    assert prof.metadata["scenario"] == "default" and prof.t[-1] > 0


def test_failed_plan_and_bad_scenario_exit_non_zero(tmp_path, capsys):
    short = tmp_path / "short.yaml"
    short.write_text("name: short\nplanner:\n  duration_s: 20.0\n")
    assert cli.main(["--scenario", str(short), "--json", "--out", str(tmp_path / "x.csv")]) == 1
    out = json.loads(capsys.readouterr().out)
    assert out["success"] is False and "cannot be reached" in out["message"]
    assert not (tmp_path / "x.csv").exists()
    assert cli.main(["--scenario", "no-such-scenario"]) == 2
    assert "no-such-scenario" in capsys.readouterr().err


def test_bench_reports_both_objectives():
    rows = bench.run()
    assert [r["objective"] for r in rows] == ["optimal", "improved"]
    for r in rows:
        assert r["success"] and r["final_state_error_m"] < bench.TARGET_ERROR_M
        assert r["cold_solve_time_s"] > 0 and r["warm_solve_time_s"] > 0
        assert r["solver_status"] in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
        assert r["solver_statuses"][-1] == r["solver_status"] and r["cost"] > 0
