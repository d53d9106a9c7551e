"""Level-k semantics of the value-iteration tables, and their on-disk cache."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import planner.levelk as levelk
from planner.grid import GridConfig, HumanAction
from planner.levelk import QTables, load_or_build
from planner.policy import quantal


def _pi(tables: QTables, k, lat, ve, rel, hv, d, lam=3.0):
    return quantal(tables.human[k][tables.space.index(lat, ve, rel, hv, d)], lam)


def test_level1_human_yields_to_indicating_ego_more_than_level2(tables: QTables) -> None:
    nudge = tables.cfg.nudge_units
    # The ego nudges toward the target lane at 2 m/s; the human is 7 m behind at 3 m/s
    # (front bumpers; 6 m before the grid's 1 m collision margin). MODEL_VERSION 7:
    # P(DECEL) 0.89 at level 1 (> 0.9 with either issue 8's levels or the margin alone).
    p1 = _pi(tables, 1, nudge, 2, -7, 3, 30)
    p2 = _pi(tables, 2, nudge, 2, -7, 3, 30)
    assert p1[HumanAction.DECEL] > 0.85
    assert p2[HumanAction.DECEL] < 0.1
    assert p1[HumanAction.DECEL] > p2[HumanAction.DECEL]


def test_levels_agree_when_the_ego_is_far_ahead(tables: QTables) -> None:
    p1 = _pi(tables, 1, 0, 3, 15, 3, 30)
    p2 = _pi(tables, 2, 0, 3, 15, 3, 30)
    assert np.allclose(p1, p2, atol=1e-6)


def test_free_human_below_its_desired_speed_keeps_or_speeds_up_alike_and_never_brakes(
    tables: QTables,
) -> None:
    # 1 m/s more is worth 0.25 / 5 per step, 0.5 discounted: exactly the comfort cost.
    cfg = tables.cfg
    gain = cfg.human_speed_weight / cfg.v_des / (1 - cfg.gamma)
    assert gain == pytest.approx(cfg.human_comfort_weight)
    p = _pi(tables, 1, 0, 3, None, 2, 30)
    assert abs(p[HumanAction.ACCEL] - p[HumanAction.KEEP]) < 0.01
    assert p[HumanAction.DECEL] < 0.05


def test_level0_human_ahead_of_a_static_ego_keeps_its_desired_speed(tables: QTables) -> None:
    # Hand-worked: at v_des = 5 m/s nothing is ahead of it; KEEP earns 0 forever. ACCEL or
    # DECEL cost 0.25 * |6 - 5| / 5 = 0.05 of speed and 0.5 of comfort, then the best is
    # to change back (0.5 of comfort; staying off by 1 m/s costs 0.05 / (1 - 0.9) = 0.5
    # too): -0.55 + 0.9 * -0.5 = -1.0.
    cfg = tables.cfg
    assert cfg.v_des == 5 and cfg.human_speed_weight == 0.25
    assert cfg.human_comfort_weight == 0.5
    for rel in (10, None):  # 10 m ahead of the ego, or outside the window
        q = tables.human[0][tables.space.index(0, 0, rel, 5, 30)]
        np.testing.assert_allclose(q, [-1.0, -1.0, 0.0], atol=1e-3)


def test_level0_human_that_cannot_stop_before_a_crossing_ego_collides_whatever_it_does(
    tables: QTables,
) -> None:
    # The ego stands across both lanes (offset 2.5 m); the human's front is 2 m behind the
    # ego's rear at 4 m/s. Its slowest next speed, 3 m/s, still reaches the ego: -10 for all.
    q = tables.human[0][tables.space.index(5, 0, -7, 4, 30)]
    np.testing.assert_allclose(q, [tables.cfg.human_collision_reward] * 3, atol=1e-5)


def test_level1_human_brakes_for_an_ego_cutting_in_ahead_of_it(tables: QTables) -> None:
    # The ego is crossing (committed) at 2 m/s, the human 7 m behind at 4 m/s: a level-1
    # human best-responds to the level-0 ego that will not wait for it, so DECEL is best.
    q = tables.human[1][tables.space.index(5, 2, -7, 4, 30)]
    assert q[HumanAction.DECEL] > q[HumanAction.KEEP] > q[HumanAction.ACCEL]
    assert q[HumanAction.DECEL] - q[HumanAction.KEEP] > 1.0  # -4.72 against -8.27
    assert q.max() > tables.cfg.human_collision_reward


def test_q_tables_have_one_row_per_pair_state(tables: QTables) -> None:
    n = tables.space.size
    assert [q.shape for q in tables.human] == [(n, 3)] * 3
    assert [q.shape for q in tables.ego] == [(n, 5)] * 4  # levels 0..k_max + 1
    assert all(np.isfinite(q).all() for q in tables.human + tables.ego)


def test_second_load_reads_the_cache_without_value_iteration(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    cfg = GridConfig(half_window=8.0, v_max=4, d_max=12, d_fail=4.0, v_des=3)
    first = load_or_build(cfg, k_max=2, cache_dir=tmp_path)
    assert len(list(tmp_path.glob("q_*.npz"))) == 1

    def no_build(*a, **k):
        raise AssertionError("value iteration ran although the cache exists")

    monkeypatch.setattr(levelk, "build_tables", no_build)
    second = load_or_build(cfg, k_max=2, cache_dir=tmp_path)
    for a, b in zip(first.human + first.ego, second.human + second.ego, strict=True):
        np.testing.assert_array_equal(a, b)


def test_cache_key_changes_with_the_config() -> None:
    assert levelk.cache_key(GridConfig(), 2) != levelk.cache_key(GridConfig(v_des=4), 2)
    assert levelk.cache_key(GridConfig(), 2) != levelk.cache_key(GridConfig(), 3)


def test_k_max_below_one_is_rejected() -> None:
    with pytest.raises(ValueError, match="k_max"):
        levelk.build_tables(GridConfig(), k_max=0)


SMALL = GridConfig(half_window=8.0, v_max=4, d_max=12, d_fail=4.0, v_des=3)


def _corrupt(path, how: str, good) -> None:
    data = path.read_bytes()
    n = good.space.size
    if how == "empty":
        path.write_bytes(b"")
    elif how == "truncated":
        path.write_bytes(data[: len(data) // 3])
    elif how == "random":
        path.write_bytes(np.random.default_rng(0).bytes(len(data)))
    elif how == "bad_crc":
        mid = len(data) // 2
        path.write_bytes(data[:mid] + bytes([data[mid] ^ 0xFF]) + data[mid + 1 :])
    else:
        arrays = {f"h{k}": q for k, q in enumerate(good.human)}
        arrays |= {f"e{k}": q for k, q in enumerate(good.ego)}
        arrays["key"] = np.array(levelk.cache_key(SMALL, 2))
        if how == "wrong_shape":
            arrays["h1"] = good.human[1][: n // 2]
        elif how == "wrong_dtype":
            arrays["e0"] = good.ego[0].astype(np.float64)
        elif how == "other_key":
            arrays["key"] = np.array("0123456789abcdef")
        elif how == "pickled":
            arrays["h2"] = np.array([{"q": 1}], dtype=object)
        with path.open("wb") as f:
            np.savez(f, **arrays)


CORRUPTIONS = ["empty", "truncated", "random", "bad_crc"]
CORRUPTIONS += ["wrong_shape", "wrong_dtype", "other_key", "pickled"]


@pytest.mark.parametrize("how", CORRUPTIONS)
def test_corrupt_q_table_cache_is_rebuilt_with_a_warning_naming_the_file(
    tmp_path: Path, caplog, how
) -> None:
    good = load_or_build(SMALL, k_max=2, cache_dir=tmp_path)
    path = levelk.cache_path(SMALL, 2, tmp_path)
    _corrupt(path, how, good)
    with caplog.at_level("WARNING", logger="planner.levelk"):
        again = load_or_build(SMALL, k_max=2, cache_dir=tmp_path)
    assert f"{path}: bad Q-table cache" in caplog.text and len(caplog.records) == 1
    for a, b in zip(good.human + good.ego, again.human + again.ego, strict=True):
        np.testing.assert_array_equal(a, b)
    assert not isinstance(levelk.read_cache(path, SMALL, 2, good.space.size), str)


def test_precompute_rebuilds_a_corrupt_cache(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from qlk_cosim.cli import main

    path = levelk.cache_path(GridConfig(), 2, tmp_path)
    path.write_bytes(b"PK\x03\x04 not a zip file")
    assert main(["precompute", "--cache-dir", str(tmp_path)]) == 0
    assert capsys.readouterr().out.startswith("built ql-k Q tables")
    assert main(["precompute", "--cache-dir", str(tmp_path)]) == 0
    assert capsys.readouterr().out.startswith("loaded ql-k Q tables")


def _numpy_solve(reward, cont, nxt, weights, tol, max_iter=2000):
    """The value iteration as it was in numpy (the reference of the compiled sweep)."""
    n_own, n_opp, n = reward.shape
    exp_r = np.einsum("aon,on->an", reward, weights)
    wc = cont * weights[None]
    v = np.zeros(n, dtype=np.float32)
    q = np.empty((n_own, n), dtype=np.float32)
    for _ in range(max_iter):
        for a in range(n_own):
            acc = exp_r[a].copy()
            for o in range(n_opp):
                acc += wc[a, o] * v[nxt[a, o]]
            q[a] = acc
        new_v = q.max(axis=0)
        delta = float(np.max(np.abs(new_v - v)))
        v = new_v
        if delta < tol:
            break
    return np.ascontiguousarray(q.T)


def test_compiled_value_iteration_equals_the_numpy_loop_bit_for_bit() -> None:
    # A random game with greedy (0/1) and mixed opponent weights, ended games (cont 0)
    # and -0.0 rewards: every Q entry has the same bits as the numpy loop's.
    rng = np.random.default_rng(3)
    n_own, n_opp, n = 4, 3, 500
    reward = rng.normal(size=(n_own, n_opp, n)).astype(np.float32)
    reward[:, :, :50] = np.float32(-0.0)
    cont = np.where(rng.random((n_own, n_opp, n)) < 0.2, 0.0, 0.9).astype(np.float32)
    cont[:, :, :50] = 0.0
    nxt = rng.integers(0, n, size=(n_own, n_opp, n)).astype(np.int32)
    weights = np.zeros((n_opp, n), np.float32)
    weights[rng.integers(0, n_opp, n), np.arange(n)] = 1.0
    weights[:, 400:] = rng.dirichlet(np.ones(n_opp), 100).T.astype(np.float32)
    got = levelk._solve(
        reward, cont, np.ascontiguousarray(nxt.transpose(2, 0, 1)), weights, 1e-5, 2000
    )
    want = _numpy_solve(reward, cont, nxt, weights, 1e-5)
    assert got.dtype == want.dtype == np.float32
    assert np.array_equal(got.view(np.uint32), want.view(np.uint32))
    # One sweep from -0.0 expected rewards: a skipped zero-weight term must still turn
    # -0.0 into +0.0 where the numpy loop's does (v >= 0 there), and keep it elsewhere.
    exp_r = np.full((n_own, n), -0.0, np.float32)
    v = np.where(np.arange(n) % 2 == 0, 1.0, -1.0).astype(np.float32)
    wc = np.zeros((n_own, n_opp, n), np.float32)
    q_sm = np.empty((n, n_own), np.float32)
    levelk._sweep(
        np.ascontiguousarray(exp_r.T),
        np.ascontiguousarray(wc.transpose(2, 0, 1)),
        np.ascontiguousarray(nxt.transpose(2, 0, 1)),
        v,
        q_sm,
        np.empty(n, np.float32),
    )
    q = q_sm.T
    ref = exp_r.copy()
    for o in range(n_opp):
        ref += wc[:, o] * v[nxt[:, o]]
    assert np.array_equal(q.view(np.uint32), ref.view(np.uint32))
    assert np.signbit(ref).any() and not np.signbit(ref).all()
