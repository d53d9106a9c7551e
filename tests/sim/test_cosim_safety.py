"""The safety layer in SUMO (issue 9): fault-injected humans, SUMO's own collision output."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from cosim_helpers import SCENARIOS, Scripted, copy_scenario, edit_file

from planner.budget import Budget
from planner.grid import EgoAction
from qlk_cosim.experiments.runs import RESULT_COLUMNS
from qlk_cosim.sim.drivers import FaultDriver
from qlk_cosim.sim.episode import EpisodeConfig, default_drivers, run, run_episode
from qlk_cosim.sim.geometry import grid_config_for
from qlk_cosim.sim.planners import make_planner
from qlk_cosim.sim.scenario import ScenarioError, load_scenario
from qlk_cosim.sim.session import open_session

pytestmark = pytest.mark.sumo


def _slow_braking_lead(tmp: Path, shift: float = 8.0) -> Path:
    """faults_brake with only its lead, at 2 m/s, its front ``shift`` m ahead of the ego's:
    the ego, crossing at up to 5 m/s behind it, closes in as it brakes hard (6 m/s^2)."""
    cfg = copy_scenario(tmp, "faults_brake", drop="h[1-3]")
    rou = tmp / "faults_brake.rou.xml"
    text = rou.read_text()
    for key, value in (
        ("qlk.leadShiftMin", "0.0"),
        ("qlk.leadShiftMax", "6.0"),
        ("qlk.targetSpeedMin", "4.0"),
        ("qlk.targetSpeedMax", "7.0"),
    ):
        new = str(shift) if "Shift" in key else "2.0"
        text = text.replace(f'"{key}" value="{value}"', f'"{key}" value="{new}"')
    rou.write_text(text)
    return cfg


def _episode(cfg_path: Path, safety: bool, tmp: Path, seed: int = 1000):
    """always-merge on the scenario (the episode runs on 8 s after the merge), with SUMO's
    collision output; returns (result, the fault drivers, the ego's SUMO collisions)."""
    sc = load_scenario(cfg_path)
    planner = make_planner("always-merge", seed, grid=grid_config_for(sc), safety=safety)
    drivers: list = []

    def make(s, d):
        drivers.extend(default_drivers(s, d))
        return drivers

    out = tmp / f"collisions_{safety}.xml"
    cfg = EpisodeConfig(yielding=False, trace=True, run_on=8.0)
    with open_session(sc.sumocfg, seed, extra_args=["--collision-output", str(out)]) as s:
        r = run_episode(s.conn, sc, planner, seed, cfg, make)
    hits = [
        c.attrib
        for c in ET.parse(out).getroot().iter("collision")
        if "ego" in (c.get("collider"), c.get("victim"))
    ]
    return r, [d for d in drivers if isinstance(d, FaultDriver)], hits


def test_a_human_braking_hard_in_front_of_the_crossing_ego_causes_no_sumo_collision(
    tmp_path: Path,
) -> None:
    cfg = _slow_braking_lead(tmp_path)
    r, faults, hits = _episode(cfg, True, tmp_path)
    (lead,) = faults
    assert lead.fired_at is not None  # it braked while the ego crossed behind it
    fired = next(row for row in r.trace if row["time"] >= lead.fired_at - 1e-9)
    assert 0.5 < fired["ego_lat"] < 3.5
    assert hits == []
    assert r.outcome == "merge" and r.interventions >= 1
    assert any("brake" in row["intervention"] for row in r.trace)
    # Without the safety layer the same episode ends in the braking lead's rear.
    r_off, _, hits_off = _episode(cfg, False, tmp_path)
    assert r_off.interventions == 0
    assert [(h["collider"], h["victim"]) for h in hits_off][:1] == [("ego", "h0")]


def test_a_lane_change_beside_a_human_is_aborted_instead_of_colliding(tmp_path: Path) -> None:
    # The setup of test_cutting_in_beside_a_human_is_a_side_collision, safety layer on.
    cfg = copy_scenario(tmp_path, "one_vehicle")
    rou = tmp_path / "one.rou.xml"
    edit_file(rou, 'departPos="92.00"', 'departPos="97.00"')
    ecfg = EpisodeConfig(yielding=False, trace=True)
    r = run(cfg, Scripted(EgoAction.LANE_CHANGE, 3), "lc", 0, ecfg).episode
    assert not r.collision and r.outcome == "merge"
    assert any("abort" in row["intervention"] for row in r.trace)
    assert r.interventions >= 1


@pytest.mark.parametrize("seed", [1002, 1003])
def test_humans_accelerating_behind_the_crossing_ego_cause_no_collision(seed: int) -> None:
    sc = load_scenario(SCENARIOS / "faults_accel.sumocfg")
    off = make_planner("always-merge", seed, grid=grid_config_for(sc), safety=False)
    on = make_planner("always-merge", seed, grid=grid_config_for(sc))
    assert run(sc, off, "off", seed).episode.collision  # yielding drawn from the seed
    r = run(sc, on, "on", seed).episode
    assert (r.outcome, r.collision) == ("merge", False)


def test_interventions_are_a_column_of_the_runs_csv() -> None:
    assert "interventions" in RESULT_COLUMNS
    r = run(SCENARIOS / "two_vehicles.sumocfg", make_planner("keep-lane", 0), "keep", 0)
    assert r.row()["interventions"] == 0


def test_an_unknown_fault_names_the_file_and_the_param(tmp_path: Path) -> None:
    cfg = copy_scenario(tmp_path, "faults_accel")
    rou = tmp_path / "faults_accel.rou.xml"
    edit_file(rou, 'value="accelerate"', 'value="swerve"')
    with pytest.raises(ScenarioError, match=r"faults_accel\.rou\.xml: h0: qlk\.fault"):
        load_scenario(cfg)


class _Recording(Scripted):
    """Scripted, keeping every grid state it was asked about."""

    def __init__(self, action: EgoAction, cruise: int) -> None:
        super().__init__(action, cruise)
        self.states: list = []

    def act(self, state):
        self.states.append(state)
        return super().act(state)


def test_the_planner_is_told_when_the_layer_would_abort_a_lane_change(tmp_path: Path) -> None:
    # A human beside the ego at the start: inside its RSS gap until the ego leaves it.
    cfg = copy_scenario(tmp_path, "one_vehicle")
    edit_file(tmp_path / "one.rou.xml", 'departPos="92.00"', 'departPos="97.00"')
    on = _Recording(EgoAction.LANE_CHANGE, 3)
    run(cfg, on, "lc", 0, EpisodeConfig(yielding=False))
    flags = [s.gap_unsafe for s in on.states]
    assert flags[0] and not all(flags)  # flagged beside it, clear once the gap opened
    off = _Recording(EgoAction.LANE_CHANGE, 3)
    run(cfg, off, "lc", 0, EpisodeConfig(yielding=False, safety=None))
    assert not any(s.gap_unsafe for s in off.states)  # no layer, no flag


#: A ql-k planner whose grid does not predict the safety layer (its contact test alone).
CONTACT = {"rss_abort": False, "gap_forecast": 0}


def test_with_the_gap_filter_the_layer_has_no_lane_change_to_abort() -> None:
    # narrow_bend, its lead beside the ego at the start: without the filter a planner
    # whose grid does not predict the layer's abort (rss_abort off, the default before
    # 186f634) asks for lane changes into gaps the layer's check refuses (aborts); with it
    # it signals. The default grid, predicting the abort, asks for none even unfiltered.
    # Without it, exactly two of its decisions (the ego standing, the lead 4-13 m ahead in
    # the target lane: trace rows at 2.3-3.2 s and 4.3-5.2 s) are lane changes the layer
    # aborts; each abort holds for the decision's 10 steps and counts once (20 steps carry
    # "abort").
    sc = load_scenario(SCENARIOS / "narrow_bend.sumocfg")
    rows, traces = {}, {}
    for mode in ("off", "signal"):
        grid = grid_config_for(sc)
        budget = Budget(rollouts=2000)
        planner = make_planner(
            "qlk", 1001, grid=grid, budget=budget, gap_filter=mode, voi="off", **CONTACT
        )
        r = run(sc, planner, "qlk", 1001, EpisodeConfig(yielding=True, trace=True))
        rows[mode], traces[mode] = r.episode, r.trace_rows()
    planner = make_planner("qlk", 1001, grid=grid, budget=budget, gap_filter="off", voi="off")
    predicted = run(sc, planner, "qlk", 1001, EpisodeConfig(yielding=True)).episode
    aborted: list[int] = []  # per trace row carrying "abort": the decision it belongs to
    decision = 0
    for row in traces["off"]:
        decision += row["planner_time"] not in (None, "")
        if "abort" in str(row["intervention"]).split("+"):
            aborted.append(decision)
    assert len(aborted) == 20 and len(set(aborted)) == 2
    assert rows["off"].aborts == 2  # once per abort, not once per step of one
    assert rows["signal"].aborts == 0
    assert rows["signal"].outcome == "merge" and not rows["signal"].collision
    assert predicted.aborts == 0 and predicted.outcome == "merge"
