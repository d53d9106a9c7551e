"""The compiled search engine against the Python reference, bit for bit.

Both engines draw their uniforms from the same seeded stream in the same order (blocks
of 4096, a new one after 4000, checked at every step) and do the arithmetic in the same
order, so for equal seeds and rollout budgets they build the same tree: the same chosen
action, per-action visit counts, values (exactly equal floats) and risks. A difference
in any rule (sampling, UCT, belief update, gate, gain, leaf value, backup, risk pass,
root reuse) shows up as unequal visits or values within a few hundred rollouts.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import planner.mcts_compiled as mc
from planner import belief as bl
from planner.agent import PlannerConfig, QlkPlanner
from planner.budget import Budget
from planner.gates import Gate
from planner.grid import GridState, Human, step
from planner.levelk import QTables
from planner.mcts import MCTS, MctsConfig
from planner.mcts_compiled import CompiledMCTS, make_tree
from planner.opponents import select_opponents
from planner.policy import PolicyTable, human_policy
from planner.rss import SafetyConfig
from planner.voi import VOI_MODES

STATES = {
    "no opponent": GridState(3, 0, 60, (Human("l", 14, 2, lane=0),)),
    "one, behind": GridState(2, 0, 40, (Human("a", -6, 3),)),
    "one, nudged": GridState(3, 1, 30, (Human("a", -3, 4),)),
    "one, from rest": GridState(0, 0, 100, (Human("a", -8, 3),)),
    "one, crossing": GridState(3, 3, 30, (Human("a", -9, 4),)),
    "two": GridState(2, 0, 40, (Human("a", -6, 3), Human("b", 7, 3))),
    "two and a third": GridState(
        3, 1, 30, (Human("a", -4, 4), Human("b", 8, 4), Human("c", -16, 3))
    ),
    "two, ego-lane leader": GridState(
        4, 0, 60, (Human("a", -5, 4), Human("b", 6, 3), Human("l", 12, 2, lane=0))
    ),
    "a stream past both window edges": GridState(
        1, 1, 30, tuple(Human(f"s{i}", x, 4) for i, x in enumerate((-17, -8, 2, 11, 19)))
    ),
    "a stream whose tail is sensed beyond the window": GridState(
        0,
        1,
        60,
        tuple(Human(f"s{i}", x, 4) for i, x in enumerate((-17, -10, -3, 4, 11, 18))),
        sensed=((-38, 4), (-31, 4), (-24, 4), (40, 5)),
        sensed_range=40,
    ),
    "fast beside a slower stream": GridState(
        8, 1, 80, tuple(Human(f"s{i}", x, 4) for i, x in enumerate((-14, -3, 8)))
    ),
    "slow beside a faster stream": GridState(
        1, 1, 60, tuple(Human(f"s{i}", x, 6) for i, x in enumerate((-16, -4, 9)))
    ),
    "standing too near the lane's end to merge": GridState(
        0, 1, 14, tuple(Human(f"s{i}", x, 4) for i, x in enumerate((-12, -4, 4)))
    ),
}
#: Beliefs over the 6 hypotheses (k = 1, 2 times lambda = 1, 3, 5): uniform, mostly
#: level 1, mostly level 2.
BELIEFS = {
    "uniform": bl.uniform(6),
    "level 1": (0.3, 0.3, 0.3, 0.04, 0.03, 0.03),
    "level 2": (0.02, 0.02, 0.06, 0.3, 0.3, 0.3),
}
CONFIGS = {
    "default": MctsConfig(),
    "lagrangian, no leaf value": MctsConfig(lagrangian=5.0, leaf_value=False, phi=3.0),
    "unconstrained, phi 0, H 6": MctsConfig(delta=None, phi=0.0, horizon=6),
    "max backup": MctsConfig(backup="max"),
    "max backup at depth 1": MctsConfig(backup="max1", phi=3.0),
    "gain weighted by each node's value of information": MctsConfig(node_vpi=True),
    "leaf valued against the opponents": MctsConfig(pair_leaf=True),
    "pair leaf alone, no bound": MctsConfig(pair_leaf=True, leaf_value=False, phi=3.0),
    "lane changes aborted where the RSS gap is short": MctsConfig(rss_abort=True),
    "aborted only for humans closing in at 2 m/s": MctsConfig(rss_abort=True, rss_min_closing=2.0),
    "leaf waits for the forecast's first RSS gap": MctsConfig(
        rss_abort=True, gap_forecast=12, forecast_match=False
    ),
    "RSS checks allow for the rounding": MctsConfig(rss_rounding=1.0),
    "a held lane change starts within the step once its gap opens": MctsConfig(rss_resume=True),
    "resumed, with the follower's own gap and the rounding": MctsConfig(
        rss=SafetyConfig(follower_gap=2.5, follower_headway=0.5), rss_rounding=0.5, rss_resume=True
    ),
    "a follower keeps its own gap behind the ego": MctsConfig(
        rss=SafetyConfig(follower_gap=2.5, follower_headway=0.5), rss_rounding=0.5
    ),
    "forecast's ego speeds up to the stream": MctsConfig(gap_forecast=12, forecast_either=False),
    "the better of the matching and the constant-speed forecasts": MctsConfig(gap_forecast=12),
    "the matching forecast slows a faster ego too": MctsConfig(gap_forecast=12, forecast_slow=True),
    "the braking forced on the follower is charged": MctsConfig(courtesy=0.5),
    "forced braking charged from 0 m/s^2": MctsConfig(courtesy=2.0, courtesy_free=0.0, phi=3.0),
    "forced braking with the IDM's gap term": MctsConfig(courtesy=0.5, courtesy_headway=1.0),
    "forced braking charged once the body overlaps": MctsConfig(
        courtesy=1.0, courtesy_headway=1.0, courtesy_overlap=True
    ),
}
GATE = Gate("overlap", True, False)


def _pair(tables: QTables, config, seed, gate):
    pt = PolicyTable(tables, (1.0, 3.0, 5.0))
    py = MCTS(tables.cfg, pt, config, np.random.default_rng(seed), gate)
    cc = CompiledMCTS(tables.cfg, pt, config, np.random.default_rng(seed), gate)
    return py, cc


def _same(a, b) -> None:
    assert a.action == b.action
    assert a.visits == b.visits
    assert a.root_visits == b.root_visits and a.rollouts == b.rollouts
    assert a.reused == b.reused and a.constrained == b.constrained
    for x, y in zip(a.values + a.risks, b.values + b.risks, strict=True):
        assert (math.isnan(x) and math.isnan(y)) or x == y


@pytest.mark.parametrize("config", list(CONFIGS), ids=list(CONFIGS))
@pytest.mark.parametrize("state", list(STATES), ids=list(STATES))
def test_engines_build_the_same_tree(tables: QTables, state, config) -> None:
    s = STATES[state]
    opp = select_opponents(s)
    for i, (belief, gate) in enumerate(
        ((BELIEFS["uniform"], GATE), (BELIEFS["level 1"], None), (BELIEFS["level 2"], GATE))
    ):
        py, cc = _pair(tables, CONFIGS[config], 11 + i, gate)
        beliefs = {v: belief for v in opp}
        a = py.search(s, opp, beliefs, Budget(rollouts=1200))
        b = cc.search(s, opp, beliefs, Budget(rollouts=1200))
        _same(a, b)


@pytest.mark.parametrize("weight", [0.0, 0.37])
def test_engines_build_the_same_tree_with_a_scaled_information_bonus(
    tables: QTables, weight: float
) -> None:
    s = STATES["two"]
    opp = select_opponents(s)
    py, cc = _pair(tables, MctsConfig(), 3, GATE)
    beliefs = {v: BELIEFS["uniform"] for v in opp}
    a = py.search(s, opp, beliefs, Budget(rollouts=1500), weight)
    b = cc.search(s, opp, beliefs, Budget(rollouts=1500), weight)
    _same(a, b)


def test_engines_agree_on_the_chance_constraint(tables: QTables) -> None:
    # A human right beside a nudged ego: the lane change is risky; the constraint binds
    # when the best-valued action is over delta (a large lagrangian-free search).
    # (The grid's contact test alone: with the layer's abort predicted nothing collides.)
    s = GridState(4, 1, 40, (Human("a", -2, 4), Human("b", 9, 3)))
    opp = select_opponents(s)
    py, cc = _pair(tables, MctsConfig(delta=0.0, rss_abort=False, gap_forecast=0), 5, GATE)
    a = py.search(s, opp, {v: bl.uniform(6) for v in opp}, Budget(rollouts=3000))
    b = cc.search(s, opp, {v: bl.uniform(6) for v in opp}, Budget(rollouts=3000))
    _same(a, b)
    assert any(r > 0 for r in a.risks if not math.isnan(r))


def _episode(
    planner: QlkPlanner,
    tables: QTables,
    seed: int,
    steps: int = 12,
    sensed: tuple[tuple[int, int], ...] | None = None,
) -> list:
    """Decisions of ``planner`` in a grid episode against two ql-k humans (levels 1, 2),
    with ``sensed`` vehicles beyond the window driving on at their speeds."""
    rng = np.random.default_rng(seed)
    cfg = tables.cfg
    humans: tuple[Human, ...] = (Human("a", -7, 3), Human("b", 6, 3))
    state = GridState(2, 0, 50, humans, sensed=sensed, sensed_range=32)
    levels = {"a": 1 + seed % 2, "b": 2 - seed % 2}
    out = []
    for _ in range(steps):
        d = planner.act(state)
        info = d.info
        out.append((d.action, info.visits, info.values, info.risks, info.reused))
        acts = tuple(
            int(rng.choice(3, p=human_policy(tables, state, h.vid, levels[h.vid], 3.0)))
            for h in state.humans
        )
        o = step(cfg, 0, state.ego_v, state.ego_lat, state.obstacle_d, state.humans, d.action, acts)
        if o.collision or o.merged or o.failed:
            break
        humans = tuple(Human(h.vid, h.x - o.ego_x, h.v, h.lane) for h in o.humans)
        if sensed is not None:
            sensed = tuple((x + v - o.ego_x, v) for x, v in sensed)
        state = GridState(o.ego_v, o.ego_lat, o.obstacle_d, humans, sensed=sensed, sensed_range=32)
    return out


def test_engines_agree_over_episodes_with_root_reuse(
    tables: QTables, monkeypatch: pytest.MonkeyPatch
) -> None:
    # A small pool and few uniform blocks, so growth, compaction after reused roots
    # and block refills all happen within the episodes.
    monkeypatch.setattr(CompiledMCTS, "initial_capacity", 64)
    monkeypatch.setattr(CompiledMCTS, "room_rollouts", 8)
    monkeypatch.setattr(CompiledMCTS, "n_blocks", 7)
    reused = 0
    for seed in range(5):
        runs = []
        voi = VOI_MODES[seed % len(VOI_MODES)]
        for engine in ("python", "compiled"):
            mcts = MctsConfig(engine=engine)
            cfg = PlannerConfig(mcts=mcts, budget=Budget(rollouts=700), voi=voi)
            runs.append(_episode(QlkPlanner(cfg, seed=seed, tables=tables), tables, seed))
        assert len(runs[0]) == len(runs[1])
        for a, b in zip(*runs, strict=True):
            assert a[0] == b[0] and a[1] == b[1] and a[4] == b[4]
            assert np.array_equal(a[2], b[2], equal_nan=True)
            assert np.array_equal(a[3], b[3], equal_nan=True)
        reused += sum(r[4] for r in runs[0])
    assert reused >= 3


@pytest.mark.parametrize("match", [0, 1, 2], ids=["keep", "match", "either"])
def test_engines_agree_over_episodes_with_sensed_vehicles_and_root_reuse(
    tables: QTables, match: int
) -> None:
    # The forecast leaf with vehicles sensed beyond the window: a reused root keeps its
    # old frame, so both engines must move the new state's sensed vehicles into it (and,
    # with forecast_match, take the new state's stream speed).
    reused = 0
    for seed in range(3):
        runs = []
        for engine in ("python", "compiled"):
            mcts = MctsConfig(
                engine=engine,
                rss_abort=True,
                gap_forecast=12,
                forecast_match=match > 0,
                forecast_either=match > 1,
            )
            cfg = PlannerConfig(mcts=mcts, budget=Budget(rollouts=700))
            planner = QlkPlanner(cfg, seed=seed, tables=tables)
            runs.append(_episode(planner, tables, seed, sensed=((-30, 3), (-24, 3), (26, 2))))
        assert len(runs[0]) == len(runs[1])
        for a, b in zip(*runs, strict=True):
            assert a[0] == b[0] and a[1] == b[1] and a[4] == b[4]
            assert np.array_equal(a[2], b[2], equal_nan=True)
        reused += sum(r[4] for r in runs[0])
    assert reused >= 2


def test_engine_option_selects_the_engine(tables: QTables) -> None:
    pt = PolicyTable(tables, (1.0,))
    assert isinstance(make_tree(tables.cfg, pt, MctsConfig(engine="python")), MCTS)
    assert isinstance(make_tree(tables.cfg, pt, MctsConfig()), CompiledMCTS)
    with pytest.raises(ValueError, match="engine"):
        MctsConfig(engine="fast")


def test_compiled_search_stops_when_the_clock_passes_its_time_budget(
    tables: QTables, monkeypatch: pytest.MonkeyPatch
):
    # A fake clock that advances 1 ms per reading: the search checks it between batches
    # of rollouts, so it stops at the first reading past t0 + 0.1 s.
    now = [0.0]

    def tick() -> float:
        now[0] += 0.001
        return now[0]

    monkeypatch.setattr(mc.time, "perf_counter", tick)
    cfg = PlannerConfig(budget=Budget(seconds=0.1))
    d = QlkPlanner(cfg, seed=0, tables=tables).act(
        GridState(2, 0, 40, (Human("a", -6, 3), Human("b", 7, 3)))
    )
    assert d.info.rollouts is not None and d.info.rollouts > 0
    assert d.info.planner_time == pytest.approx(0.1, abs=0.0035)


def test_compiled_search_whose_pool_fills_goes_on_to_its_time_budget(
    tables: QTables, monkeypatch: pytest.MonkeyPatch
):
    # Making room in a full pool (copying its nodes, ~1 ms per 10^3 nodes) is cheap next
    # to a 0.3 s budget, so a search with a 4,096-node pool must go on after it fills,
    # as far as one whose pool never fills. A fake clock that advances 10 us per rollout
    # (and not by itself) makes both searches the same deterministic sequence of batches
    # on any machine, however loaded.
    now = [0.0]
    rollouts = mc.run_rollouts

    def counted(m, t, fm, want):
        got = rollouts(m, t, fm, want)
        now[0] += got * 1e-5
        return got

    monkeypatch.setattr(mc.time, "perf_counter", lambda: now[0])
    monkeypatch.setattr(mc, "run_rollouts", counted)
    state = GridState(2, 0, 40, (Human("a", -6, 3), Human("b", 7, 3)))
    done: dict[int, int] = {}
    pool: dict[int, int] = {}
    for capacity in (4096, 1 << 18):
        monkeypatch.setattr(CompiledMCTS, "initial_capacity", capacity)
        planner = QlkPlanner(PlannerConfig(budget=Budget(seconds=0.3)), seed=0, tables=tables)
        now[0] = 0.0
        n_done = planner.act(state).info.rollouts
        assert n_done is not None and isinstance(planner.tree, CompiledMCTS)
        done[capacity] = n_done
        pool[capacity] = planner.tree.tree.ints.shape[0]
    assert done[1 << 18] > 20_000  # ~30,000: 0.3 s at 10 us per rollout
    assert done[4096] >= 0.9 * done[1 << 18], done
    assert pool == {4096: pool[4096], 1 << 18: 1 << 18} and pool[4096] > 4096  # it filled


def test_compiled_engine_refuses_an_offset_outside_its_tables(tables: QTables) -> None:
    _, cc = _pair(tables, MctsConfig(), 0, None)
    for lat in (-1, tables.cfg.lat_target_units + 1):
        with pytest.raises(ValueError, match="ego_lat"):
            cc.search(GridState(3, lat, 40, ()), (), {}, Budget(rollouts=10))


def test_compaction_moves_each_nodes_memoised_leaf_value_with_it(tables: QTables) -> None:
    # The leaf values a search has computed (``leafv``) belong to their nodes: when the
    # pool is compacted under a new root, each kept node's value moves with it.
    state = STATES["two and a third"]
    pt = PolicyTable(tables, (1.0, 3.0, 5.0))
    cc = CompiledMCTS(tables.cfg, pt, MctsConfig(), np.random.default_rng(0))
    opp = select_opponents(state)
    cc.search(state, opp, {v: bl.uniform(len(pt.thetas)) for v in opp}, Budget(rollouts=600))
    t = cc.tree
    count = int(t.state[mc.S_COUNT])
    t.leafv[:count] = np.arange(count, dtype=np.float64)  # each node's old index
    root = int(t.state[mc.S_ROOT])
    kids = [int(c) for c in t.child[root] if c >= 0]
    sizes = {}
    for k in kids:  # the subtree under each child of the root
        nodes, todo = set(), [k]
        while todo:
            n = todo.pop()
            nodes.add(n)
            todo += [int(c) for c in t.child[n] if c >= 0]
        sizes[k] = sorted(nodes)
    new_root = max(sizes, key=lambda k: len(sizes[k]))
    kept = sizes[new_root]
    assert 10 < len(kept) < count
    t.state[mc.S_ROOT] = new_root
    assert mc.compact(t, np.empty(t.ints.shape[0], np.int64)) == len(kept)
    assert t.leafv[: len(kept)].tolist() == [float(n) for n in kept]


@pytest.mark.parametrize("slots", [2, None], ids=["two slots", "default size"])
def test_engines_agree_when_the_compiled_memos_collide_or_outlive_a_search(
    tables: QTables, monkeypatch: pytest.MonkeyPatch, slots: int | None
) -> None:
    # The compiled search keeps forecast leaves by node state (valid for one search: the
    # sensed vehicles and the stream speed change between searches) and policy rows by
    # pair-state index. With two slots each, nearly every look-up collides with another
    # state, so a slot must be checked against its whole key; at the default size, leaf
    # states recur across the episode's searches, so a slot must be of this search.
    if slots is not None:
        monkeypatch.setattr(mc, "_MEMO_SLOTS", slots)
        monkeypatch.setattr(mc, "_ROWS_SLOTS", slots)
    for seed in range(3):
        runs = []
        for engine in ("python", "compiled"):
            mcts = MctsConfig(engine=engine, gap_forecast=12, forecast_match=seed > 0)
            cfg = PlannerConfig(mcts=mcts, budget=Budget(rollouts=900))
            planner = QlkPlanner(cfg, seed=seed, tables=tables)
            runs.append(_episode(planner, tables, seed, sensed=((-30, 3), (-22, 4), (26, 2))))
        assert len(runs[0]) == len(runs[1]) >= 3
        for a, b in zip(*runs, strict=True):
            assert a[0] == b[0] and a[1] == b[1] and a[4] == b[4]
            assert np.array_equal(a[2], b[2], equal_nan=True)
            assert np.array_equal(a[3], b[3], equal_nan=True)
