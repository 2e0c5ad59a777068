"""A plan does not depend on the BLAS thread count (tss_planner.blas_threads)."""

import json
import os
import subprocess
import sys

import pytest

from tss_planner.blas_threads import loaded_openblas, openblas_thread_functions, pin_openblas_threads

MAPS_LINES = [
    "7f00-7f10 r-xp 00000000 08:01 11 /usr/lib/libc.so.6",
    "7f10-7f20 r-xp 00000000 08:01 12 /site/casadi/libcasadi-tp-openblas.so.0",
    "7f20-7f30 r--p 00100000 08:01 12 /site/casadi/libcasadi-tp-openblas.so.0",
    "7f30-7f40 rw-p 00000000 00:00 0",
    "7f40-7f50 r-xp 00000000 08:01 13 /site/numpy.libs/libscipy_openblas64_-32a4.so",
    "7f50-7f60 r--p 00000000 08:01 14 /data/openblas-notes.txt",
]


def test_the_loaded_openblas_libraries_are_read_from_the_maps(tmp_path):
    maps = tmp_path / "maps"
    maps.write_text("\n".join(MAPS_LINES) + "\n")
    assert loaded_openblas(str(maps)) == ["/site/casadi/libcasadi-tp-openblas.so.0",
                                          "/site/numpy.libs/libscipy_openblas64_-32a4.so"]
    assert loaded_openblas(str(tmp_path / "missing")) == []


class FakeLibrary:
    def __init__(self, *names):
        for name in names:
            setattr(self, name, name)


def test_every_openblas_naming_of_the_thread_functions_is_found():
    for prefix, suffix in (("", ""), ("", "64_"), ("scipy_", ""), ("scipy_", "64_")):
        lib = FakeLibrary(f"{prefix}openblas_set_num_threads{suffix}",
                          f"{prefix}openblas_get_num_threads{suffix}")
        assert openblas_thread_functions(lib) == (f"{prefix}openblas_set_num_threads{suffix}",
                                          f"{prefix}openblas_get_num_threads{suffix}")
    assert openblas_thread_functions(FakeLibrary("openblas_set_num_threads_local")) is None


def test_a_thread_count_below_one_is_refused():
    with pytest.raises(ValueError, match="at least 1"):
        pin_openblas_threads(0)


def _plan_with_threads(n: int, out) -> tuple[float, list[str]]:
    env = dict(os.environ, OPENBLAS_NUM_THREADS=str(n), OMP_NUM_THREADS=str(n))
    proc = subprocess.run([sys.executable, "-m", "tss_planner.cli", "--scenario", "paper-5.2.1-optimal",
                           "--json", "--out", str(out)], env=env, capture_output=True, text=True,
                          timeout=300, check=True)
    cost = json.loads(proc.stdout.strip().splitlines()[-1])["cost"]
    rows = [line for line in out.read_text().splitlines() if not line.startswith("#")]
    return cost, rows


def test_the_same_plan_with_one_and_two_blas_threads(tmp_path):
    # Before the pin, OpenBLAS with two threads moved this plan's cost in its last digits
    # (1.1695613993218392 against ...403 with one) and so every flown sample.
    one = _plan_with_threads(1, tmp_path / "one.csv")
    two = _plan_with_threads(2, tmp_path / "two.csv")
    assert one[0] == two[0]
    assert one[1] == two[1]
