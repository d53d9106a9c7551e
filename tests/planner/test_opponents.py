"""Opponent selection: the two nearest humans, unless both are on one side."""

from __future__ import annotations

from planner.grid import GridState, Human
from planner.opponents import select_opponents


def _state(*xs: int) -> GridState:
    return GridState(3, 0, 50, tuple(Human(f"h{i}", x, 3) for i, x in enumerate(xs)))


def test_no_humans_means_no_opponents() -> None:
    assert select_opponents(_state()) == ()


def test_a_single_human_is_the_opponent() -> None:
    assert select_opponents(_state(-7)) == ("h0",)


def test_nearest_ahead_and_behind_are_both_opponents() -> None:
    assert set(select_opponents(_state(9, -4, 15, -18))) == {"h0", "h1"}


def test_only_the_nearest_when_both_nearest_are_behind() -> None:
    assert select_opponents(_state(-4, -10, 16)) == ("h0",)


def test_only_the_nearest_when_both_nearest_are_ahead() -> None:
    assert select_opponents(_state(12, 5, -19)) == ("h1",)


def test_humans_in_the_ego_lane_are_not_opponents() -> None:
    s = GridState(3, 0, 50, (Human("a", 2, 3, lane=0), Human("b", -6, 3)))
    assert select_opponents(s) == ("b",)
