"""Profile CSV: exact format, round trip and clear errors on malformed files."""

import numpy as np
import pytest

from tss_common.profile import HEADER, Profile, read_profile_csv, sample_times, write_profile_csv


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
