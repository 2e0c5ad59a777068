"""``./tss compare``: ANCF-ALE against the lumped-mass model on a slack case, read back
from the two bags (issue 12, item 4).

The case: a 100 m tether along the local vertical, the subsatellite separating at
0.2 m/s while the winch pays out 0.5 m/s for 20 s and then stops within 1 s; the tether
is slack from the start, snaps taut at about 49 s (a 33 N impact) and rebounds slack.
The models share no code beyond the orbit field, so each is the other's reference:
the four metrics agree within the tool's 10 % (the snap peak, the first slack episode
after the stop, the largest shortfall L - d after the stop, the total slack time).
"""

import json
import math

import pytest
import yaml

from tss_bringup.analysis.bagdata import load_bag
from tss_bringup.analysis.model_compare import METRICS, TOLERANCE, compare_models, main
from tss_bringup.analysis.slack_metrics import compare

CASE = {"base": "default", "end_time_s": 100.0,
        "initial": {"length_m": 100.0, "separation_rate_m_s": 0.2},
        "tether": {"youngs_modulus_pa": 1.0e11, "damping_n_s": 100.0, "element_length_m": 25.0,
                   "insert_length_m": 37.5},
        "deployment": {"kind": "table", "table": [[0.0, 0.5], [20.0, 0.5], [21.0, 0.0]]}}


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    d = tmp_path_factory.mktemp("compare")
    path = d / "snap.yaml"
    path.write_text(yaml.safe_dump(CASE))
    return compare_models(str(path), d / "out", log=None), d / "out"


def test_both_models_fly_into_readable_bags(study):
    res, out = study
    for model in ("ancf", "lumped"):
        r = res["results"][model]
        assert r["success"], r["message"]
        bag = load_bag(r["bag"])
        assert bag.model == model and bag.t[-1] == pytest.approx(100.0)
        assert r["metrics"]["t_stop_s"] == pytest.approx(21.0, abs=0.2)
    assert {p.name for p in out.iterdir()} >= {"compare.md", "compare.json", "compare.png"}
    assert json.loads((out / "compare.json").read_text())["models"] == ["ancf", "lumped"]


@pytest.mark.parametrize("key", METRICS)
def test_the_models_agree_on_the_slack_metrics(study, key):
    res, _ = study
    v = res["verdict"][key]
    assert math.isfinite(v["default"]) and math.isfinite(v["finest"]), v
    assert v["converged"], (key, v)


def test_the_snap_is_a_real_one(study):
    """Guards the comparison against agreeing on nothing: a slack episode of tens of
    seconds after the stop, ended by a snap of tens of newtons."""
    m = study[0]["results"]["lumped"]["metrics"]
    assert 20.0 < m["first_slack_s"] < 40.0 and m["first_snap_peak_n"] > 10.0 and m["shortfall_first_m"] > 5.0


def test_a_deviation_beyond_the_tolerance_is_a_disagreement():
    def run(v):
        return {"metrics": {k: v for k in METRICS}}

    close = compare({"a": run(1.09 * 100.0), "b": run(100.0)}, "a", "b", TOLERANCE, METRICS)
    far = compare({"a": run(1.11 * 100.0), "b": run(100.0)}, "a", "b", TOLERANCE, METRICS)
    assert all(v["converged"] for v in close.values())
    assert not any(v["converged"] for v in far.values())


def test_one_model_is_refused(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["default", "--models", "ancf"])
    assert exc.value.code == 2 and "two or more" in capsys.readouterr().err
