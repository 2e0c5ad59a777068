"""`./tss bench --scale` rows: elements as asked (30 m each, 667 for 20 km), walls and
real-time factors consistent with the simulated time (no timing verdict)."""

from __future__ import annotations

import pytest

from tss_dynamics import scale


def test_scale_rows_are_consistent():
    rows = scale.scale(sim_seconds=0.2, counts=(2, 4))
    assert [r["elements"] for r in rows] == [2, 4, 667]
    for r in rows:
        assert r["steps"] == 4 and r["wall_s"] > 0.0
        assert r["wall_per_step_s"] == pytest.approx(r["wall_s"] / r["steps"], rel=1e-12)
        assert r["real_time_factor"] == pytest.approx(0.2 / r["wall_s"], rel=1e-9)
    assert rows[0]["per_element_vs_first"] == pytest.approx(1.0)
    assert "667" in scale.table(rows)
