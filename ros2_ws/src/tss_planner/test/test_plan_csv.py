"""A solved plan written as a profile CSV (tss_common.profile) reads back to the same
samples and the plan's summary (the format's own checks: tss_common/test/test_profile.py)."""

import numpy as np
import pytest

from tss_common.profile import HEADER, read_profile_csv, write_profile_csv


def test_round_trip_of_a_plan(default_plans, tmp_path):
    result = default_plans["improved"]
    path = write_profile_csv(tmp_path / "sub" / "plan.csv", result)
    lines = path.read_text().splitlines()
    meta_lines = [ln for ln in lines if ln.startswith("#")]
    assert all(ln.startswith("# ") and ": " in ln for ln in meta_lines)
    assert lines[len(meta_lines)] == HEADER
    assert HEADER == ("t_s,length_m,velocity_m_s,acceleration_m_s2,tension_n,theta_rad,"
                      "theta_dot_rad_s")
    back = read_profile_csv(path)
    orig = result.profile
    assert len(back) == len(orig) == len(lines) - len(meta_lines) - 1
    for name in ("t", "length", "velocity", "acceleration", "tension", "theta", "theta_dot"):
        a, b = getattr(orig, name), getattr(back, name)
        assert np.allclose(a, b, rtol=1e-11, atol=1e-14 * max(1.0, np.max(np.abs(a)))), name
    meta = back.metadata
    assert meta["objective"] == "improved" and meta["scenario"] == "test-defaults"
    assert meta["cost"] == pytest.approx(result.cost, rel=1e-15)
    assert meta["final_state_error_m"] == pytest.approx(result.final_state_error_m, rel=1e-15)
    assert meta["success"] is True and meta["collocation_points"] == 96
