"""Shipped scenario files: they load, validate, document every key and say what they claim.

References: the ``Scenario`` dataclass defaults (``default.yaml`` must list every key
with the same values and a comment), each file's ``base`` (overrides must differ from
it) and the paper's stated parameters (Sec. 5.1.1, 5.1.2, 5.3).
"""

import math
import re

import pytest
import yaml

from tss_common.scenario import (Scenario,
    SettingsError,
    available_scenarios,
    find_scenario,
    load_scenario)
from tss_common.settings import as_dict

SHIPPED = ["default", "smoke", "paper-5.1.1", "paper-5.1.1-dumbbell-L0-0.01",
           "paper-5.1.1-dumbbell-L0-1", "paper-5.1.2", "paper-5.2.1-optimal",
           "paper-5.2.2-improved", "paper-5.3-optimal", "paper-5.3-improved",
           "retrieval-open-loop", "retrieval-closed-loop", "deployment-dispersed-open-loop",
           "deployment-dispersed-closed-loop", "retrieval-ancf-open-loop",
           "retrieval-ancf-closed-loop", "retrieval-lumped-open-loop",
           "retrieval-lumped-closed-loop", "deployment-dispersed-light-open-loop",
           "deployment-dispersed-light-closed-loop", "deployment-dispersed-winch-error-open-loop",
           "deployment-dispersed-winch-error-closed-loop"]
NOT_IN_FILES = {"name", "source"}  # name: from the file name; source: set by the loader


def leaves(tree, prefix=""):
    out = {}
    for key, value in tree.items():
        path = f"{prefix}.{key}" if prefix else key
        if isinstance(value, dict):
            out.update(leaves(value, path))
        else:
            out[path] = value
    return out


def test_all_expected_scenarios_are_shipped():
    assert set(SHIPPED) <= set(available_scenarios())


@pytest.mark.parametrize("name", SHIPPED)
def test_every_shipped_scenario_loads_and_validates(name):
    sc = load_scenario(name)
    assert isinstance(sc, Scenario) and sc.name == name and sc.description
    assert sc.source.endswith(f"{name}.yaml")
    doc = yaml.safe_load(find_scenario(name).read_text())
    if name != "default":
        assert doc.get("base"), f"{name}.yaml should build on another scenario with base:"


def test_default_lists_every_key_with_its_default_and_a_comment():
    path = find_scenario("default")
    doc = yaml.safe_load(path.read_text())
    tree = {k: v for k, v in as_dict(Scenario()).items() if k not in NOT_IN_FILES}
    want = leaves(tree)
    have = leaves(doc)
    assert set(have) == set(want), (sorted(set(want) - set(have)), sorted(set(have) - set(want)))
    loaded = as_dict(load_scenario("default"))
    for key, default in want.items():
        if key == "description":
            continue
        node = loaded
        for part in key.split("."):
            node = node[part]
        assert node == default, f"default.yaml {key} = {node!r} differs from the code's {default!r}"
    # every key line carries a comment (unit and meaning)
    lines = path.read_text().splitlines()
    for key in {k.split(".")[-1] for k in want}:
        hits = [ln for ln in lines if re.match(rf"\s*{re.escape(key)}:", ln)]
        assert hits, f"{key} missing in default.yaml"
        assert all("#" in ln for ln in hits), f"{key} has no comment in default.yaml"


@pytest.mark.parametrize("name", [n for n in SHIPPED if n != "default"])
def test_files_override_only_what_differs_from_their_base(name):
    doc = yaml.safe_load(find_scenario(name).read_text())
    base = as_dict(load_scenario(doc["base"]))
    mine = leaves({k: v for k, v in doc.items() if k not in ("base", "description")})
    base_leaves = leaves(base)
    same = [k for k, v in mine.items() if base_leaves.get(k) == v]
    assert not same, f"{name}.yaml repeats its base's values for {same}"


def test_paper_parameters():
    s511 = load_scenario("paper-5.1.1")
    assert s511.tether.tension_ignored and s511.initial.length_m == 0.0
    assert s511.deployment.kind == "constant" and s511.deployment.velocity_m_s == 0.2
    assert s511.initial.in_plane_angle_rad == 0.0  # along z
    assert 5668.0 < s511.end_time_s < 5800.0       # one orbit
    assert load_scenario("paper-5.1.1-dumbbell-L0-0.01").initial.length_m == 0.01
    assert load_scenario("paper-5.1.1-dumbbell-L0-1").model == "dumbbell"
    s512 = load_scenario("paper-5.1.2")
    assert s512.initial.length_m == 600.0 and s512.deployment.velocity_m_s == 0.0
    assert math.degrees(s512.initial.in_plane_angle_rad) == pytest.approx(9.7, abs=1e-9)
    assert load_scenario("paper-5.2.1-optimal").planner.objective == "optimal"
    default, improved = as_dict(load_scenario("default")), as_dict(load_scenario("paper-5.2.2-improved"))
    for d in (default, improved):
        d.pop("name"), d.pop("description"), d.pop("source"), d.pop("base")
    assert improved == default
    for name, objective in (("paper-5.3-optimal", "optimal"), ("paper-5.3-improved", "improved")):
        s = load_scenario(name)
        assert s.master.rigid and s.subsatellite.rigid and s.planner.objective == objective
        assert s.master.attachment_offset_m == [0.0, 0.0, 0.2]
        assert s.subsatellite.attachment_offset_m == [0.0, 0.0, -0.2]
    dflt = load_scenario("default")
    assert (dflt.model, dflt.initial.length_m, dflt.planner.final_length_m,
            dflt.planner.duration_s, dflt.end_time_s, dflt.deployment.kind,
            dflt.planner.objective) == ("ancf", 10.0, 600.0, 3000.0, 10000.0, "plan", "improved")


def test_smoke_needs_no_planner_and_pays_out_90_m():
    s = load_scenario("smoke")
    assert s.deployment.kind in ("constant", "table") and s.output.rate_hz == 2.0
    rows = s.deployment.table
    paid = sum(0.5 * (t1 - t0) * (v0 + v1) for (t0, v0), (t1, v1) in zip(rows, rows[1:]))
    assert s.initial.length_m + paid + rows[-1][1] * (s.end_time_s - rows[-1][0]) == pytest.approx(100.0)


def test_bad_key_gives_a_clear_settings_error(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("base: smoke\ntether:\n  diametr_m: 0.002\n")
    with pytest.raises(SettingsError, match=r"tether: unknown key\(s\) \['diametr_m'\]"):
        load_scenario(str(bad))
    bad.write_text("base: smoke\ninitial:\n  length_m: -1\n")
    with pytest.raises(SettingsError, match=r"initial.length_m: must be >= 0"):
        load_scenario(str(bad))
    bad.write_text("base: smoke\nmodel: beads\n")
    with pytest.raises(SettingsError, match="model: must be one of"):
        load_scenario(str(bad))
    with pytest.raises(SettingsError, match="no scenario named 'nope'"):
        load_scenario("nope")


@pytest.mark.parametrize("written", ["1e9", "1.0e9", "1.0E9", "1.0e+9", "1e+09", "+1e9", "10e8"])
def test_numbers_with_any_exponent_form_are_floats(tmp_path, written):
    # YAML 1.1 (PyYAML) reads 1e9 and 1.0e9 as strings; the scenario loader reads them as 1e9.
    f = tmp_path / "mine.yaml"
    f.write_text(f"base: smoke\ntether:\n  youngs_modulus_pa: {written}\n")
    assert load_scenario(str(f)).tether.youngs_modulus_pa == 1.0e9


def test_a_word_is_still_not_a_number(tmp_path):
    f = tmp_path / "mine.yaml"
    f.write_text("base: smoke\ntether:\n  youngs_modulus_pa: e9\n")
    with pytest.raises(SettingsError, match="youngs_modulus_pa: expected a number, got 'e9'"):
        load_scenario(str(f))
