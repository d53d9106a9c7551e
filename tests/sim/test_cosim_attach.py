"""The planner as one TraCI client of a SUMO another program owns (--num-clients 2)."""

from __future__ import annotations

import socket
import subprocess
import threading
from typing import Any

import pytest
from cosim_helpers import SCENARIOS

from qlk_cosim.cli import main
from qlk_cosim.sim.attach import AttachOptions, parse_address, run_attached
from qlk_cosim.sim.episode import EpisodeConfig
from qlk_cosim.sim.geometry import grid_config_for
from qlk_cosim.sim.planners import make_planner
from qlk_cosim.sim.scenario import load_scenario
from qlk_cosim.sim.session import sumo_args, sumo_binary

pytestmark = pytest.mark.sumo
SCENARIO = SCENARIOS / "two_vehicles.sumocfg"
OWNER_END = 20.0  # s of simulated time the owner steps to


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _start_sumo(port: int) -> subprocess.Popen:
    extra = ["--remote-port", str(port), "--num-clients", "2"]
    return subprocess.Popen([sumo_binary(), *sumo_args(SCENARIO, 0, extra)])


def _owner(port: int, ego: str, width: float, seen: dict[float, Any], errors: list) -> None:
    """The other client (order 1): steps the simulation and reads the ego every step."""
    import traci

    try:
        traci.init(port=port, host="127.0.0.1", label="owner", numRetries=30, doSwitch=False)
        conn = traci.getConnection("owner")
        conn.setOrder(1)
        while conn.simulation.getTime() < OWNER_END:
            conn.simulationStep()
            if ego in conn.vehicle.getIDList():
                v = conn.vehicle
                lat = v.getLateralLanePosition(ego) + v.getLaneIndex(ego) * width
                seen[round(conn.simulation.getTime(), 3)] = (
                    round(v.getSpeed(ego), 3),
                    round(lat, 3),
                )
        conn.close()
    except Exception as exc:  # reported by the test
        errors.append(exc)


def test_attached_planner_drives_the_ego_of_a_sumo_with_two_clients() -> None:
    scenario = load_scenario(SCENARIO)
    port = _free_port()
    sumo = _start_sumo(port)
    seen: dict[float, Any] = {}
    errors: list[Exception] = []
    owner = threading.Thread(
        target=_owner, args=(port, scenario.ego_id, scenario.lane_width, seen, errors)
    )
    owner.start()
    try:
        planner = make_planner("scripted", 0, grid=grid_config_for(scenario))
        options = AttachOptions("127.0.0.1", port, scenario.ego_id, client_order=2)
        result = run_attached(scenario, planner, "scripted", 0, options, EpisodeConfig(trace=True))
        owner.join(timeout=60)
        assert not owner.is_alive() and not errors, errors
        assert sumo.wait(timeout=30) == 0
    finally:
        if sumo.poll() is None:
            sumo.kill()
    e = result.episode
    assert e.outcome == "merge" and result.backend == "traci-attached"
    ours = {row["time"]: (row["ego_speed"], row["ego_lat"]) for row in e.trace}
    assert len(ours) == e.steps > 20  # one trace row per step of the episode
    assert {t: seen[t] for t in ours} == ours  # the owner saw the ego we drove, every step
    assert max(lat for _, lat in ours.values()) > scenario.lane_width - 0.5  # merged
    assert max(seen) >= OWNER_END - 0.05  # the owner went on after we detached


def test_run_attach_flags_are_checked_before_connecting(capsys) -> None:
    base = ["run", "--scenario", str(SCENARIO), "--planner", "scripted", "--attach"]
    assert main([*base, "127.0.0.1:1"]) == 2
    assert "--attach needs --ego" in capsys.readouterr().err
    assert main([*base, "127.0.0.1:1", "--ego", "nobody"]) == 2
    assert "not the scenario's ego" in capsys.readouterr().err
    assert main([*base, "host:port", "--ego", "ego"]) == 2
    assert parse_address("9000") == ("localhost", 9000)
