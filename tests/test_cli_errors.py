"""Bad input at the command line gets one clear sentence and a non-zero exit code,
never a traceback."""

import subprocess
import sys

import pytest


def run(module, *args):
    p = subprocess.run([sys.executable, "-m", module, *args], capture_output=True, text=True, timeout=120)
    return p.returncode, p.stdout + p.stderr


@pytest.mark.parametrize("module", ["tss_bringup.simulate", "tss_planner.cli"])
def test_unknown_scenario(module):
    code, out = run(module, "--scenario", "no-such-scenario")
    assert code == 2 and "no scenario named 'no-such-scenario'" in out and "default" in out
    assert "Traceback" not in out


def test_scenario_with_a_typo(tmp_path):
    f = tmp_path / "typo.yaml"
    f.write_text("base: smoke\ntether:\n  diametr_m: 0.002\n")
    code, out = run("tss_bringup.simulate", "--scenario", str(f), "--out", str(tmp_path / "b"))
    assert code == 2 and "unknown key(s) ['diametr_m']" in out and "Traceback" not in out


def test_scenario_with_an_out_of_range_value(tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text("base: smoke\nplanner:\n  tension_min_n: 1.0\n  tension_max_n: 0.1\n")
    code, out = run("tss_planner.cli", "--scenario", str(f))
    assert code == 2 and "tension_min_n must not exceed tension_max_n" in out and "Traceback" not in out


def test_bag_info_on_a_missing_or_damaged_bag(tmp_path):
    code, out = run("tss_bringup.bag", "info", str(tmp_path / "absent"))
    assert code == 1 and "no metadata.yaml" in out and "Traceback" not in out
    (tmp_path / "junk").mkdir()
    (tmp_path / "junk" / "junk_0.mcap").write_bytes(b"\x89MCAP0\r\n garbage")
    code, out = run("tss_bringup.bag", "recover", str(tmp_path / "junk"))
    assert code == 1 and "nothing to recover" in out and "Traceback" not in out


def tss(*args, env=None):
    import os

    from rosproc import ROOT

    p = subprocess.run([str(ROOT / "tss"), *args], capture_output=True, text=True, timeout=120,
                       env=dict(os.environ, **(env or {})))
    return p.returncode, p.stdout, p.stderr


def test_an_unknown_subcommand_fails_before_any_set_up(tmp_path):
    # A venv path that does not exist: set-up would try to create it, so it must not start.
    code, out, err = tss("frobnicate", env={"TSS_VENV": str(tmp_path / "no-venv")})
    assert code == 2 and "unknown command 'frobnicate'" in err and "[setup]" not in err
    assert not (tmp_path / "no-venv").exists()


@pytest.mark.parametrize("args, code", [(["--help"], 0), (["-h"], 0), ([], 2), (["nope"], 2)])
def test_node_help_exits_0_and_a_bad_node_2(args, code):
    got, out = run("tss_bringup.node", *args)
    assert got == code and "usage: ./tss node" in out and "live" in out
    assert ("unknown node 'nope'" in out) == (args == ["nope"])
