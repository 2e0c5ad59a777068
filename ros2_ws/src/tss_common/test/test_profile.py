"""Profile CSV: exact format, round trip and clear errors on malformed files."""

import numpy as np
import pytest

from tss_common.profile import HEADER, Profile, read_profile_csv, sample_times, write_profile_csv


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


def test_round_trip_of_a_bare_profile(tmp_path):
    t = np.array([0.0, 0.5, 1.0])
    prof = Profile(t, 10 + t, np.ones(3), np.zeros(3), np.full(3, 0.1), np.zeros(3),
                   np.zeros(3), metadata={"objective": "optimal", "note": "two  words\nhere"})
    back = read_profile_csv(write_profile_csv(tmp_path / "p.csv", prof))
    assert np.array_equal(back.columns(), prof.columns())
    assert back.metadata == {"objective": "optimal", "note": "two words here"}


@pytest.mark.parametrize("text, match", [
    ("# a: 1\n1,2,3\n", "header lacks column"),
    ("# only metadata\n", "no header"),
    (HEADER + "\n", "no rows"),
    (HEADER + "\n0,1,2,3,4,5\n", "6 values for 7 columns"),
    (HEADER + "\n0,1,2,3,4,5,x\n", "not a number"),
    (HEADER + "\n1,1,2,3,4,5,6\n0,1,2,3,4,5,6\n", "increase"),
])
def test_malformed_files_are_refused(tmp_path, text, match):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(ValueError, match=match):
        read_profile_csv(path)
    with pytest.raises(ValueError, match="cannot read"):
        read_profile_csv(tmp_path / "missing.csv")


def test_sample_times_include_the_end():
    assert np.allclose(sample_times(3.0, 1.0), [0, 1, 2, 3])
    assert np.allclose(sample_times(2.5, 1.0), [0, 1, 2, 2.5])
    assert sample_times(3000.0, 1.0).size == 3001
