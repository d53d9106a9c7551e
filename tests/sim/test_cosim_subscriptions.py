"""Subscriptions change no value: the same rows and traces with and without, on both
backends (the golden rows check the libsumo default)."""

from __future__ import annotations

import pytest
from cosim_helpers import SCENARIOS

from qlk_cosim.sim.episode import EpisodeConfig, run
from qlk_cosim.sim.geometry import grid_config_for
from qlk_cosim.sim.planners import make_planner
from qlk_cosim.sim.scenario import load_scenario
from qlk_cosim.sim.session import TimedConnection, open_session
from qlk_cosim.sim.subscriptions import subscribed

pytestmark = pytest.mark.sumo
MACHINE = {"wall_time", "sumo_time", "mean_planner_time", "backend"}


def _run(name: str, backend: str, subscribe: bool):
    sc = load_scenario(SCENARIOS / f"{name}.sumocfg")
    planner = make_planner("scripted", 3, grid=grid_config_for(sc))
    cfg = EpisodeConfig(trace=True, max_time=20.0)
    r = run(sc, planner, "scripted", 3, cfg, backend, subscribe=subscribe)
    row = {k: v for k, v in r.row().items() if k not in MACHINE}
    trace = [{k: v for k, v in t.items() if k != "planner_time"} for t in r.episode.trace]
    return row, trace


@pytest.mark.parametrize("name", ["six_vehicles", "narrow_bend"])
def test_subscribed_runs_equal_getter_runs_on_libsumo_and_traci(name) -> None:
    want = _run(name, "libsumo", subscribe=False)
    assert _run(name, "libsumo", subscribe=True) == want
    assert _run(name, "traci", subscribe=True) == want


def test_subscriptions_fewer_calls_and_a_moveto_reads_sumo_again() -> None:
    sc = load_scenario(SCENARIOS / "one_vehicle.sumocfg")
    with open_session(sc.sumocfg, 0, backend="traci") as s:
        conn = TimedConnection(subscribed(s.conn))
        for _ in range(5):
            conn.simulationStep()
        human = sc.human_ids[0]
        before = conn.calls
        pos = conn.vehicle.getLanePosition(human)
        assert conn.vehicle.getLanePosition(human) == pos == s.conn.vehicle.getLanePosition(human)
        conn.vehicle.moveTo(human, s.conn.vehicle.getLaneID(human), pos + 5.0)
        assert conn.vehicle.getLanePosition(human) == pytest.approx(
            s.conn.vehicle.getLanePosition(human)
        )
        assert conn.calls - before == 4
