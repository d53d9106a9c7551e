"""NNMPC: predictor features, numpy forward pass, training, and the MPC's safety."""

from __future__ import annotations

import random
from pathlib import Path

import numpy as np
import pytest

from planner.baselines import ConservativeMpcPlanner, MpcConfig, plan_family
from planner.grid import EgoAction, GridConfig, GridState, Human
from planner.nnmpc.features import (
    HISTORY,
    HORIZON,
    LEAD_GAP_MAX,
    N_FEATURES,
    N_HISTORY,
    constant_velocity,
    encode,
    human_history,
)
from planner.nnmpc.gru import GruPredictor, GruWeights, gru_residuals, load_weights
from planner.nnmpc.mpc import NnMpcConfig, NnMpcPlanner
from qlk_cosim.sim.planners import PlannerOptionError, check_planner_kwargs, make_planner

G = GridConfig()


def _state(ego_v: int, ego_lat: int, *humans: tuple[str, int, int]) -> GridState:
    return GridState(ego_v, ego_lat, 60, tuple(Human(v, x, s) for v, x, s in humans))


def test_history_pads_a_new_human_with_its_first_sighting_and_finds_its_leader() -> None:
    states = [_state(3, 0, ("a", 10, 5)), _state(3, 1, ("a", 9, 5), ("b", -6, 4))]
    h = human_history(states, "b", G)
    assert h.shape == (HISTORY, N_HISTORY)
    assert (h[:, :2] == [-6.0, 4.0]).all()  # padded backwards from its only sighting
    assert h[-1, 4:].tolist() == [15.0, 5.0]  # leader "a" 15 m ahead at 5 m/s
    assert human_history(states, "a", G)[-1, 4:].tolist() == [LEAD_GAP_MAX, 5.0]
    with pytest.raises(ValueError, match="'c' is not in the last state"):
        human_history(states, "c", G)


def test_plan_steps_encode_the_gap_the_human_would_have_at_constant_velocity() -> None:
    hist = np.zeros((1, HISTORY, N_HISTORY))
    hist[:, -1, :2] = (-10.0, 5.0)  # 10 m behind the ego at 5 m/s
    plan = np.zeros((1, HORIZON, 3))
    plan[0, :, 0] = 3.0 * np.arange(1, HORIZON + 1)  # ego at 3 m/s
    x = encode(hist, plan, G)
    assert x.shape == (1, HISTORY + HORIZON, N_FEATURES)
    gaps = x[0, HISTORY:, 0] * 10.0
    assert np.allclose(gaps, -10.0 + 2.0 * np.arange(1, HORIZON + 1))
    assert (x[0, HISTORY:, -1] == 1).all() and (x[0, :HISTORY, -1] == 0).all()
    assert np.allclose(constant_velocity(hist, G)[0], 5.0 * np.arange(1, HORIZON + 1))


def test_numpy_gru_matches_torch() -> None:
    torch = pytest.importorskip("torch")
    torch.manual_seed(0)
    gru = torch.nn.GRU(N_FEATURES, 6, batch_first=True)
    head = torch.nn.Linear(6, 1)
    x = torch.randn(5, HISTORY + HORIZON, N_FEATURES)
    with torch.no_grad():
        out, _ = gru(x)
        want = head(out[:, HISTORY:]).squeeze(-1).numpy()
    sd = {k: v.double().numpy() for k, v in gru.state_dict().items()}
    w = GruWeights(
        sd["weight_ih_l0"],
        sd["weight_hh_l0"],
        sd["bias_ih_l0"],
        sd["bias_hh_l0"],
        head.weight.detach().double().numpy()[0],
        head.bias.detach().double().numpy()[0].reshape(()),
    )
    assert np.allclose(gru_residuals(w, x.double().numpy()), want, atol=1e-5)


def test_batched_plan_prediction_equals_the_pairwise_one() -> None:
    pred = GruPredictor(load_weights(), G)
    rng = np.random.default_rng(0)
    hist = rng.normal(2.0, 3.0, (3, HISTORY, N_HISTORY))
    plans = rng.normal(2.0, 3.0, (5, HORIZON, 3))
    plans[3] = plans[1]  # a duplicate plan is predicted once and copied
    got = pred.displacements_for_plans(hist, plans)
    want = pred.displacements(np.tile(hist, (5, 1, 1)), np.repeat(plans, 3, 0)).reshape(5, 3, -1)
    assert np.allclose(got, want)


def test_weights_file_without_an_array_is_refused_naming_file_and_array(tmp_path: Path) -> None:
    path = tmp_path / "w.npz"
    np.savez(path, w_ih=np.zeros((3, N_FEATURES)))
    with pytest.raises(ValueError, match=r"w\.npz: missing array\(s\) w_hh"):
        load_weights(path)


def test_committed_weights_load_and_match_the_feature_layout() -> None:
    w = load_weights()
    assert w.w_ih.shape[1] == N_FEATURES and 1 <= w.hidden <= 64


def _cut_in(cross: bool) -> tuple[np.ndarray, np.ndarray]:
    """A yielding human closing to 6 m behind the ego's front and slowing (6 -> 4 m/s)
    while the ego nudges at 3 m/s; the plan: the ego crosses (or holds its nudge) at 3 m/s."""
    hist = np.zeros((HISTORY, N_HISTORY))
    hist[:, 0] = -6.0 - np.arange(HISTORY)[::-1]
    hist[:, 1] = [*[6.0] * (HISTORY - 2), 5.0, 4.0]
    hist[:, 2] = 3.0
    hist[-3:, 3] = 0.5
    hist[:, 4:] = (LEAD_GAP_MAX, 6.0)
    plan = np.zeros((HORIZON, 3))
    plan[:, 0] = 3.0 * np.arange(1, HORIZON + 1)
    plan[:, 1] = 3.0
    lat = [1.0, 2.0, 3.0, 3.5] if cross else [0.5] * 4
    plan[:, 2] = [*lat, *[lat[-1]] * (HORIZON - 4)]
    return hist[None], plan[None]


def test_predicted_yielding_driver_brakes_for_a_cutting_in_ego() -> None:
    pred = GruPredictor(load_weights(), G)
    hist, plan = _cut_in(cross=True)
    rnn = pred.displacements(hist, plan)[0]
    cv = constant_velocity(hist, G)[0]
    assert (rnn < cv).all()
    assert cv[-1] - rnn[-1] > 4.0  # it falls well behind its constant-velocity path


def test_prediction_depends_on_the_plan_a_crossing_ego_gets_more_room() -> None:
    pred = GruPredictor(load_weights(), G)
    crossing = pred.displacements(*_cut_in(cross=True))[0]
    holding = pred.displacements(*_cut_in(cross=False))[0]
    assert holding[-1] - crossing[-1] > 4.0  # the same driver yields more to a lane change


def test_training_a_tiny_dataset_is_fast_reproducible_and_fits_it() -> None:
    pytest.importorskip("torch")
    from planner.nnmpc.train import TrainConfig, train

    rng = np.random.default_rng(0)
    n = 64
    hist = np.zeros((n, HISTORY, N_HISTORY))
    hist[:, :, 1] = rng.uniform(2, 6, (n, 1))
    hist[:, :, 4:] = (LEAD_GAP_MAX, 5.0)
    plan = np.zeros((n, HORIZON, 3))
    brake = rng.random(n) < 0.5  # these humans brake by 1 m per step per step
    plan[brake, :, 2] = 3.5  # ... exactly when the ego crosses
    k = np.arange(1, HORIZON + 1)
    future = hist[:, -1, 1:2] * k - np.where(brake[:, None], 0.5 * k, 0.0)
    mask = np.ones((n, HORIZON))
    cfg = TrainConfig(hidden=8, epochs=100, batch=32, lr=1e-2, seed=3)
    w1, losses = train(hist, plan, future, mask, G, cfg)
    w2, _ = train(hist, plan, future, mask, G, cfg)
    assert np.array_equal(w1.w_hh, w2.w_hh)
    assert losses[-1] < 0.2 * losses[0]
    err = np.abs(GruPredictor(w1, G).displacements(hist, plan) - future).mean()
    cv_err = np.abs(constant_velocity(hist, G) - future).mean()
    assert err < 0.5 * cv_err


def _random_states(n: int, seed: int) -> list[list[GridState]]:
    """Short histories of random states (the same humans drifting)."""
    rng = random.Random(seed)
    out = []
    for _ in range(n):
        humans = [
            (f"h{j}", rng.randint(-20, 20), rng.randint(0, 8)) for j in range(rng.randint(0, 4))
        ]
        ego_v, lat = rng.randint(0, 8), rng.choice((0, 0, 1, 2, 4))
        seq = []
        for t in range(rng.randint(1, HISTORY)):
            hs = tuple(Human(v, x - 2 * t, s, 1) for v, x, s in humans if abs(x - 2 * t) <= 20)
            seq.append(GridState(ego_v, lat, rng.randint(5, 30), hs))
        out.append(seq[::-1])
    return out


def test_nnmpc_never_chooses_a_lane_change_that_breaks_its_constraints() -> None:
    c = NnMpcConfig()
    lane_changes = 0
    for seq in _random_states(60, seed=1):
        planner = NnMpcPlanner(c)
        for s in seq[:-1]:
            planner.act(s)
        probe = NnMpcPlanner(c)
        probe._states = list(planner._states)
        plans, rollouts = probe.score(seq[-1])
        d = planner.act(seq[-1])
        plan = d.info.plan
        assert plan is not None
        r = rollouts[plans.index(plan)]
        assert d.action == plan.actions[0]
        if plan.lane_change_at is None:
            continue
        lane_changes += 1
        t = plan.lane_change_at
        merged_at = next(k for k in range(t + 1, c.horizon + 1) if r.merged[k])
        assert merged_at + c.after_steps <= c.horizon
        assert not any(r.collision[1 : merged_at + c.after_steps + 1])
        assert all(x == 0 for x in r.deficit[t : merged_at + c.after_steps + 1])
    assert lane_changes >= 5  # the check saw lane changes, not only keep-lane plans


def test_nnmpc_reset_forgets_the_history() -> None:
    p = NnMpcPlanner()
    seq = _random_states(1, seed=2)[0]
    for s in seq:
        p.act(s)
    p.reset()
    assert p._states == []


def test_plan_family_is_what_cv_mpc_scores() -> None:
    c = MpcConfig()
    plans = plan_family(c, 3, 0)
    assert len(plans) == (c.grid.v_max + 1) * (3 * (c.horizon - 1 - c.after_steps) + 1)
    assert ConservativeMpcPlanner(c).act(_state(3, 0)).info.rollouts == len(plans)
    assert all(p.lane_change_at is None for p in plan_family(c, 3, 2))  # committed: no new LC
    lc = [p for p in plans if p.lane_change_at == 2]
    assert all(p.actions[2] == EgoAction.LANE_CHANGE for p in lc)


def test_nnmpc_is_registered_with_its_options_checked() -> None:
    p = make_planner("nnmpc", 0, horizon=6)
    assert isinstance(p, NnMpcPlanner) and p.config.horizon == 6
    with pytest.raises(PlannerOptionError, match="horizon must be <= 8"):
        check_planner_kwargs("nnmpc", {"horizon": 9})
    with pytest.raises(PlannerOptionError, match="not an option of nnmpc"):
        check_planner_kwargs("nnmpc", {"phi": 1.0})


def test_nnmpc_commands_refuse_a_missing_data_file_naming_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from qlk_cosim.cli import main

    missing = tmp_path / "none.csv"
    assert main(["nnmpc-eval", "--data", str(missing), "--out", str(tmp_path / "t")]) == 2
    assert "nnmpc-eval" in (err := capsys.readouterr().err) and "none.csv" in err
    assert main(["nnmpc-train", "--data", str(missing), "--out", str(tmp_path / "w.npz")]) == 2
    assert "none.csv" in capsys.readouterr().err
    assert not (tmp_path / "w.npz").exists()
