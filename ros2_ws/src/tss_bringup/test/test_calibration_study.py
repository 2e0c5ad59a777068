"""The calibration study's closed-form pieces, in :mod:`tss_bringup.analysis.transients`
(the study itself runs in ``./tss reproduce --calibration-study``)."""

import math

import pytest

from tss_bringup.analysis.transients import PAPER_STATION_KEEPING, match_score, rebound_height


def test_match_score_is_zero_on_the_paper_and_adds_squared_log_ratios():
    paper = [ref for _, ref in PAPER_STATION_KEEPING]
    assert match_score(paper) == 0.0
    # a factor 2 off in one number, either way, adds ln(2)^2
    assert match_score([2.0 * paper[0], paper[1], paper[2]]) == pytest.approx(math.log(2.0) ** 2)
    assert match_score([paper[0], paper[1] / 2.0, paper[2]]) == pytest.approx(math.log(2.0) ** 2)
    assert match_score([paper[0], paper[1], 0.0]) == math.inf
    with pytest.raises(ValueError, match="3 values needed"):
        match_score([1.0, 2.0])


def test_rebound_height_of_the_spring_mass_picture():
    # T_f <= 2 T_eq: the tether never unloads, no bounce
    assert rebound_height(0.18, 0.09, 600.0, 2.356e4) == 0.0
    # T_f = 3 T_eq: h = 3 T_eq * T_eq * L / (2 EA T_eq) = 1.5 T_eq L / EA
    assert rebound_height(0.27, 0.09, 600.0, 2.356e4) == pytest.approx(1.5 * 0.09 * 600.0 / 2.356e4)
    with pytest.raises(ValueError, match="positive"):
        rebound_height(0.27, 0.0, 600.0, 2.356e4)
