"""bench.level_gap: the level gap of an observed action and the summary's bins."""

from __future__ import annotations

import pytest

from bench.level_gap import HumanGap, level_gap, main, summary
from qlk_cosim.experiments.belief_accuracy import Belief

KS = (1, 1, 2, 2)


def test_level_gap_is_zero_where_the_levels_predict_the_same_mix():
    rows = ((0.2, 0.3, 0.5), (0.4, 0.1, 0.5), (0.4, 0.1, 0.5), (0.2, 0.3, 0.5))
    assert level_gap(rows, KS) == pytest.approx(0.0)


def test_level_gap_is_the_total_variation_of_the_lambda_averaged_levels():
    # level 1 averages to (1, 0, 0); level 2 to (0, 0.5, 0.5)
    rows = ((1.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    assert level_gap(rows, KS) == pytest.approx(1.0)
    rows = ((0.5, 0.5, 0.0), (0.5, 0.5, 0.0), (0.5, 0.0, 0.5), (0.5, 0.0, 0.5))
    assert level_gap(rows, KS) == pytest.approx(0.5)


def _human(p_true: float, gaps: tuple[float, ...]) -> HumanGap:
    return HumanGap(Belief("qlk", 1, 3.0, p_true, "one_vehicle", "h0", len(gaps)), 1000, gaps)


def test_summary_bins_humans_by_their_informative_actions():
    humans = [
        _human(0.5, (0.0, 0.05)),  # none informative, stayed put
        _human(0.9, (0.3, 0.0)),  # one
        _human(0.2, (0.3, 0.4, 0.5)),  # three, wrong
        _human(0.95, (0.3, 0.4, 0.5, 0.2)),  # four, right
    ]
    text = summary(humans, 0.1)
    lines = {ln.split("|")[3].strip(): ln for ln in text.splitlines()[2:]}
    assert "25% (1)" in lines["0"] and "| 0% |" in lines["0"]
    assert "25% (1)" in lines["1-2"] and "100% [" in lines["1-2"]
    assert "50% (2)" in lines[">= 3"] and "50% [" in lines[">= 3"]
    assert "100% (4)" in lines["all"]


def test_human_row_counts_informative_actions_and_whether_the_belief_moved():
    row = _human(0.51, (0.05, 0.2, 0.1)).row(0.1)
    assert (row["n_observed"], row["n_informative"], row["moved"], row["accurate"]) == (3, 2, 0, 1)


def test_protocol_seeds_are_refused(capsys: pytest.CaptureFixture[str]):
    with pytest.raises(SystemExit) as e:
        main(["--first-seed", "0"])
    assert e.value.code == 2
    assert "tuning seeds" in capsys.readouterr().err
