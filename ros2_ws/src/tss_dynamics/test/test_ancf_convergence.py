"""Convergence of the ANCF model in time step and in elements (printed tables).

Uses :mod:`tss_dynamics.validate` on the paper Sec. 5.1.2 geometry for 100 s.
References: the run with the finest step (h = 0.0125 s) and the finest mesh
(40 elements).  HHT-alpha is second order: halving h from 0.05 s must cut the errors
of the subsatellite position and of its end tension at least 2.5-fold; doubling the
elements from 5 must cut the mean-tension error at least 2.5-fold each time.
"""

from tss_dynamics.validate import element_table, format_table, step_table

SECONDS = 100.0


def test_convergence_in_time_step():
    rows = step_table((0.05, 0.025, 0.0125), elements=10, seconds=SECONDS)
    print("\n" + format_table(f"time step ({SECONDS:g} s, 10 elements)", "h [s]", rows, "final T [N]"))
    (_, e1, _, t1, _), (_, e2, _, t2, _), _ = rows
    assert e1 > 2.5 * e2 > 0.0
    assert t1 > 2.5 * t2 > 0.0


def test_convergence_in_elements():
    rows = element_table((5, 10, 20, 40), step=0.05, seconds=SECONDS)
    print("\n" + format_table(f"elements ({SECONDS:g} s, h = 0.05 s)", "elements", rows, "mean T [N]"))
    terr = [r[3] for r in rows[:-1]]
    assert terr[0] > 2.5 * terr[1] > 6.25 * terr[2] > 0.0
    assert max(r[1] for r in rows) < 1e-6      # the straight tether's end barely depends on the mesh
