"""Numbers for the tables of the reports (reproduction, studies, comparisons)."""

from __future__ import annotations

import math


def fmt_quantity(x, unit: str = "", sig: int = 3) -> str:
    """A number for the table: ``sig`` significant figures, whole numbers from 10^sig up."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    a = abs(x)
    if a == 0:
        s = "0"
    elif a >= 10 ** sig:
        s = f"{x:.0f}"
    elif a >= 1e-3:
        s = f"{x:.{sig}g}"
    else:
        s = f"{x:.2e}"
    return f"{s} {unit}".strip()
