"""The paper's attitude claim (Zhang et al. 2022, Sec. 5.3; physics.md §6) on bags.

Rigid satellites with 0.2 m attachment offsets, flown offline by
``tss_bringup.simulate.simulate`` with the ANCF-ALE tether.  The scenarios run to
10 000 s; here they end at ``END_53_S``: the tumbling under the optimal profile starts
during the deployment (the subsatellite is turned beyond 90 deg by 3000 s, the master by
3363 s; 18 Dec 2026), so its run ends 600 s into station keeping, at 3600 s; 1500 s of
station keeping show the improved run's attitudes only oscillating, to 4500 s.  (To
4500 s the optimal run took 169 s of wall against the improved run's 16.5 s, its slack
station keeping most of it.)  Its own module (not ``test_paper_claims``) so that a parallel
``./tss test`` flies these runs beside the Sec. 5.2 ones.
"""

from __future__ import annotations

import numpy as np
import pytest

from tss_bringup.analysis.bagdata import load_bag
from tss_bringup.analysis.transients import attitude_angle_deg
from tss_bringup.simulate import simulate
from tss_common.scenario import load_scenario

pytestmark = pytest.mark.long_module

END_53_S = {"paper-5.3-optimal": 3600.0, "paper-5.3-improved": 4500.0}
"""End of each shortened Sec. 5.3 run [s] (scenarios: 10 000 s)."""


def attitude_pair(tmp_path_factory) -> dict:
    out = {}
    for name, end_s in END_53_S.items():
        path = tmp_path_factory.mktemp(name) / "ancf"
        summary = simulate(load_scenario(name), path, "ancf", end_s)
        assert not summary["failure"], summary["failure"]
        out[name] = load_bag(path)
    return out


@pytest.fixture(scope="module")
def attitude(tmp_path_factory):
    return attitude_pair(tmp_path_factory)


def test_attitude_tumbles_under_the_optimal_profile_only(attitude):
    """Sec. 5.3 (rigid satellites, 0.2 m attachment offsets): under the optimal profile
    the rebound's snap loads tumble the satellites (rotation from the orbital frame
    beyond 90 deg, body rates 10x those of the improved run); under the improved profile
    the attitudes only oscillate (below 30 deg in station keeping)."""
    opt, imp = attitude["paper-5.3-optimal"], attitude["paper-5.3-improved"]

    def rotation(bag, who, t_from=3000.0):
        body = getattr(bag, who)
        return float(np.max(attitude_angle_deg(body.quaternion[body.t >= t_from])))

    def peak_rate(bag, who):
        return float(np.max(np.linalg.norm(getattr(bag, who).angular_velocity, axis=1)))

    assert max(rotation(opt, w) for w in ("master", "subsatellite")) > 90.0
    assert max(rotation(imp, w) for w in ("master", "subsatellite")) < 30.0
    for who in ("master", "subsatellite"):
        assert peak_rate(opt, who) > 10.0 * peak_rate(imp, who), who
