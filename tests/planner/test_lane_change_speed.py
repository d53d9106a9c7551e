"""GridConfig.lane_change_speed: the ego's speed over its lane-change step, "keep" (the
default) or "match" (toward the target lane's stream, v_des), in the grid, both search
engines, the humans' model of the ego, the planner options and the episode's controller."""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pytest
from cosim_helpers import SCENARIOS, copy_scenario
from test_mcts_engines import BELIEFS, CONFIGS, GATE, STATES, _pair, _same

from planner import levelk
from planner.budget import Budget
from planner.decision import Decision, DecisionInfo
from planner.grid import EgoAction, GridConfig, GridState, HumanAction, step
from planner.levelk import QTables, cache_key, load_or_build
from planner.opponents import select_opponents
from planner.pairspace import PairSpace, pair_step
from qlk_cosim.sim import control
from qlk_cosim.sim.control import next_targets
from qlk_cosim.sim.episode import EpisodeConfig, run
from qlk_cosim.sim.geometry import grid_config_for
from qlk_cosim.sim.planners import PlannerOptionError, check_planner_kwargs, make_planner
from qlk_cosim.sim.planners import planner_grid as grid_of
from qlk_cosim.sim.scenario import load_scenario

MATCH = GridConfig(lane_change_speed="match")


@pytest.fixture(scope="module")
def match_tables(qtable_cache: Path) -> QTables:
    return load_or_build(MATCH, k_max=2, cache_dir=qtable_cache)


def _after(cfg: GridConfig, v: int, action: EgoAction, stream_v: int = -1) -> int:
    """The ego's speed (steps) after ``action`` from the nudge at ``v``, nobody about."""
    return step(cfg, 0, v, cfg.nudge_units, 60, (), action, (), stream_v).ego_v


def test_a_matching_lane_change_speeds_a_slower_ego_up_toward_the_stream() -> None:
    keep = GridConfig()
    assert MATCH.v_des == 5 and MATCH.ego_accel_step == 3
    assert [_after(keep, v, EgoAction.LANE_CHANGE, 9) for v in (1, 5, 9)] == [1, 5, 9]
    # toward the stream by at most the accel step (3); never slower
    stream = [_after(MATCH, v, EgoAction.LANE_CHANGE, 8) for v in (1, 6, 8, 10)]
    assert stream == [4, 8, 8, 10]
    # the stream unknown (-1): toward v_des
    assert [_after(MATCH, v, EgoAction.LANE_CHANGE) for v in (1, 4, 7)] == [4, 5, 7]
    for action in (EgoAction.ACCEL, EgoAction.DECEL, EgoAction.KEEP, EgoAction.INDICATE):
        assert _after(MATCH, 4, action, 9) == _after(keep, 4, action, 9)


def test_a_matching_lane_change_moves_sideways_on_the_speed_it_had() -> None:
    keep = GridConfig()
    nudge = MATCH.nudge_units

    def lat_after(cfg: GridConfig, v: int) -> int:
        return step(cfg, 0, v, nudge, 60, (), EgoAction.LANE_CHANGE, (), 8).ego_lat

    # a standing ego cannot start it, though the step speeds it up to 3
    assert lat_after(MATCH, 0) == nudge and _after(MATCH, 0, EgoAction.LANE_CHANGE, 8) == 3
    # from 2 (to 5): the reach of 2, as under keep
    assert lat_after(MATCH, 2) == lat_after(keep, 2) < lat_after(keep, 5)
    # the reach tables follow: from rest it needs as many steps to merge as under keep
    assert MATCH.steps_to_merge[nudge][0] == keep.steps_to_merge[nudge][0]


def test_match_search_matches_the_egos_lane_change_on_the_humans_model_of_keep() -> None:
    search = GridConfig(lane_change_speed="match-search")
    assert cache_key(search, 2) == cache_key(GridConfig(), 2) != cache_key(MATCH, 2)
    assert _after(search, 1, EgoAction.LANE_CHANGE, 8) == _after(MATCH, 1, EgoAction.LANE_CHANGE, 8)
    assert search.ego_matches and MATCH.ego_matches and not GridConfig().ego_matches


def test_the_match_tables_key_names_the_version_of_their_rule(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # tables of an earlier form of the rule, under the same config, are not loaded
    before = cache_key(MATCH, 2)
    monkeypatch.setattr(levelk, "LANE_CHANGE_RULE", levelk.LANE_CHANGE_RULE - 1)
    assert cache_key(MATCH, 2) != before
    assert cache_key(GridConfig(), 2) == cache_key(GridConfig(lane_change_speed="match-search"), 2)


def test_an_unknown_lane_change_speed_is_refused_by_name() -> None:
    with pytest.raises(ValueError, match="lane_change_speed"):
        GridConfig(lane_change_speed="faster")
    why = "lane_change_speed: must be one of keep, match, match-search"
    with pytest.raises(PlannerOptionError, match=why):
        check_planner_kwargs("qlk", {"lane_change_speed": "faster"})
    with pytest.raises(PlannerOptionError, match="lane_change_speed"):
        check_planner_kwargs("cv-mpc", {"lane_change_speed": "match"})
    check_planner_kwargs("qlk-noig", {"lane_change_speed": "match"})


def test_the_option_sets_the_planners_grid(qtable_cache: Path, match_tables: QTables) -> None:
    planner = make_planner("qlk", 0, lane_change_speed="match")
    grid = grid_of(planner)
    assert grid is not None and grid.lane_change_speed == "match"
    assert grid_of(make_planner("qlk-noig", 0)).lane_change_speed == "keep"  # type: ignore[union-attr]


def test_the_humans_model_sees_the_matching_ego(tables: QTables, match_tables: QTables) -> None:
    # level 0 plans against a frozen other: the level-0 human's values do not depend on the
    # ego's dynamics; the level-0 ego's do, and so do the humans that answer it and its
    # successors
    assert np.array_equal(tables.human[0], match_tables.human[0])
    assert not np.array_equal(tables.ego[0], match_tables.ego[0])
    for k in (1, 2):
        assert not np.array_equal(tables.human[k], match_tables.human[k])


def test_in_the_pair_game_a_matching_ego_speeds_up_toward_the_human() -> None:
    space = PairSpace.build(MATCH)
    nudge = MATCH.nudge_units
    ve = np.array([2, 2, 2, 7])
    comp = {
        "lat": np.full(4, nudge),
        "ve": ve,
        "rel": np.array([-12, -12, 0, -12]),
        "hv": np.array([8, 3, 8, 4]),
        "d": np.full(4, 30),
        "absent": np.array([False, False, True, False]),
    }
    out = pair_step(space, comp, EgoAction.LANE_CHANGE, HumanAction.KEEP)
    assert out["lat1"][0] > nudge  # moving: the lane change starts
    # the human's 8 (+3, the accel step), its 3, v_des 5 where it is absent, never slower
    assert list(out["ve1"]) == [5, 3, 5, 7]
    # sideways on the speed it had at the step's start, as under keep
    keep = pair_step(PairSpace.build(GridConfig()), comp, EgoAction.LANE_CHANGE, HumanAction.KEEP)
    assert list(out["lat1"]) == list(keep["lat1"])
    assert list(keep["ve1"]) == list(ve)


@pytest.mark.parametrize(
    "state",
    [
        "one, nudged",
        "one, from rest",
        "two",
        "fast beside a slower stream",
        "slow beside a faster stream",
    ],
)
@pytest.mark.parametrize("config", ["default", "lane changes aborted where the RSS gap is short"])
def test_engines_build_the_same_tree_when_the_lane_change_matches_the_stream(
    match_tables: QTables, state: str, config: str
) -> None:
    s = STATES[state]
    opp = select_opponents(s)
    for i, (belief, gate) in enumerate(((BELIEFS["uniform"], GATE), (BELIEFS["level 2"], None))):
        py, cc = _pair(match_tables, CONFIGS[config], 21 + i, gate)
        beliefs = {v: belief for v in opp}
        _same(
            py.search(s, opp, beliefs, Budget(rollouts=1200)),
            cc.search(s, opp, beliefs, Budget(rollouts=1200)),
        )


def test_the_controller_speeds_up_toward_the_stream_on_a_matching_lane_change() -> None:
    grid = grid_config_for(load_scenario(SCENARIOS / "one_vehicle.sumocfg"))
    match = replace(grid, lane_change_speed="match")
    t = control.Targets(speed=4.0)
    assert next_targets(t, EgoAction.LANE_CHANGE, 0, grid, 9).speed == 4.0
    assert next_targets(t, EgoAction.LANE_CHANGE, 0, match, 9).speed == 7.0  # +3, the accel step
    assert next_targets(t, EgoAction.LANE_CHANGE, 0, match, 6).speed == 6.0
    assert next_targets(t, EgoAction.LANE_CHANGE, 0, match, 2).speed == 4.0  # never slower
    assert next_targets(t, EgoAction.LANE_CHANGE, 0, match).speed == 5.0  # unknown: v_des
    assert next_targets(t, EgoAction.KEEP, 0, match, 9).speed == 4.0
    assert next_targets(t, EgoAction.LANE_CHANGE, 0, match, 9).lateral == grid.lane_width


@dataclass
class _CruiseThenChange:
    """Speeds up to ``cruise`` (speed steps), then changes lanes; plans on ``grid``."""

    grid: GridConfig
    cruise: int = 2

    def reset(self) -> None:
        pass

    def act(self, state: GridState) -> Decision:
        if state.ego_lat == 0 and state.ego_v < self.cruise:
            return Decision(EgoAction.ACCEL, DecisionInfo(rollouts=1))
        return Decision(EgoAction.LANE_CHANGE, DecisionInfo(rollouts=1))


@pytest.mark.sumo
def test_in_sumo_a_slow_ego_crosses_faster_under_match(tmp_path: Path) -> None:
    # no human: the target lane's stream is unknown, so a matching ego speeds up toward
    # v_des (5 m/s on the paper road) as it crosses; the default keeps its 3 m/s
    path = copy_scenario(tmp_path, "one_vehicle", drop="h[0-9]")
    grid = grid_config_for(load_scenario(path))
    cfg = EpisodeConfig(trace=True, max_time=20.0)
    crossing: dict[str, float] = {}
    for mode in ("keep", "match"):
        planner = _CruiseThenChange(replace(grid, lane_change_speed=mode))
        r = run(path, planner, mode, 0, cfg).episode
        assert r.outcome == "merge"
        first = next(i for i, row in enumerate(r.trace) if row["action"] == "LANE_CHANGE")
        assert r.trace[first]["ego_speed"] < 3.5
        assert r.merge_speed is not None
        crossing[mode] = r.merge_speed
    assert crossing["keep"] < 3.5
    assert crossing["match"] > crossing["keep"] + 1.0
