"""The planner as one TraCI client of a SUMO another program owns (--num-clients 2)."""

from __future__ import annotations

import contextlib
import socket
import subprocess
import threading
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest
from cosim_helpers import SCENARIOS, copy_scenario

from qlk_cosim.cli import main
from qlk_cosim.sim.attach import AttachOptions, parse_address, run_attached
from qlk_cosim.sim.episode import EpisodeConfig
from qlk_cosim.sim.geometry import grid_config_for
from qlk_cosim.sim.planners import make_planner
from qlk_cosim.sim.scenario import load_scenario
from qlk_cosim.sim.session import connect, sumo_args, sumo_binary

pytestmark = pytest.mark.sumo
SCENARIO = SCENARIOS / "two_vehicles.sumocfg"
OWNER_END = 20.0  # s of simulated time the owner steps to


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _owner(port: int, owner: Owner) -> None:
    """The other client (order 1, connected first): steps the simulation, reads the ego
    every step and removes it at ``owner.remove_at`` s."""
    ego, conn = owner.ego, None
    try:
        conn = connect(port, f"owner-{port}", "127.0.0.1", wait=30)
        owner.connected.set()
        conn.setOrder(1)
        while conn.simulation.getTime() < OWNER_END:
            conn.simulationStep()
            owner.end = conn.simulation.getTime()
            if ego not in conn.vehicle.getIDList():
                continue
            if owner.remove_at is not None and owner.end >= owner.remove_at:
                conn.vehicle.remove(ego)
                continue
            v = conn.vehicle
            lat = v.getLateralLanePosition(ego) + v.getLaneIndex(ego) * owner.width
            owner.seen[round(owner.end, 3)] = (round(v.getSpeed(ego), 3), round(lat, 3))
    except Exception as exc:  # reported by the test
        owner.errors.append(exc)
    finally:
        if conn is not None:  # also after an error: SUMO and the other client then end
            conn.close()


@dataclass
class Owner:
    """What the owner's client saw: the ego's (speed, lateral offset) per SUMO time."""

    ego: str
    width: float
    remove_at: float | None = None
    seen: dict[float, Any] = field(default_factory=dict)
    errors: list[Exception] = field(default_factory=list)
    connected: threading.Event = field(default_factory=threading.Event)
    end: float = 0.0  # the owner's last SUMO time (s)


@contextlib.contextmanager
def owned_sumo(
    sumocfg: Path = SCENARIO, remove_at: float | None = None
) -> Iterator[tuple[int, Owner]]:
    """A real SUMO on ``sumocfg`` with --num-clients 2 on a free loopback port, its first
    client (the owner, connected before the body runs) stepping it to OWNER_END; at the
    end both must have finished well (the owner without errors, SUMO with exit code 0)."""
    scenario = load_scenario(SCENARIO)
    port = _free_port()
    extra = ["--remote-port", str(port), "--num-clients", "2"]
    sumo = subprocess.Popen([sumo_binary(), *sumo_args(sumocfg, 0, extra)])
    owner = Owner(scenario.ego_id, scenario.lane_width, remove_at)
    thread = threading.Thread(target=_owner, args=(port, owner))
    thread.start()
    try:
        assert owner.connected.wait(timeout=60), owner.errors  # SUMO serves it first
        yield port, owner
        thread.join(timeout=60)
        assert not thread.is_alive() and not owner.errors, owner.errors
        assert sumo.wait(timeout=30) == 0
        assert owner.end >= OWNER_END - 0.05  # it went on to the end
    finally:
        if sumo.poll() is None:
            sumo.kill()


def test_attached_planner_drives_the_ego_of_a_sumo_with_two_clients() -> None:
    scenario = load_scenario(SCENARIO)
    with owned_sumo() as (port, owner):
        planner = make_planner("scripted", 0, grid=grid_config_for(scenario))
        options = AttachOptions("127.0.0.1", port, scenario.ego_id, client_order=2)
        result = run_attached(scenario, planner, "scripted", 0, options, EpisodeConfig(trace=True))
    e = result.episode
    assert e.outcome == "merge" and result.backend == "traci-attached"
    ours = {row["time"]: (row["ego_speed"], row["ego_lat"]) for row in e.trace}
    assert len(ours) == e.steps > 20  # one trace row per step of the episode
    assert {t: owner.seen[t] for t in ours} == ours  # the owner saw the ego we drove, every step
    assert max(lat for _, lat in ours.values()) > scenario.lane_width - 0.5  # merged
    assert max(owner.seen) >= OWNER_END - 0.05  # the owner drove on after we detached


def _attach(port: int, tmp_path: Path, *flags: str) -> int:
    args = ["run", "--scenario", str(SCENARIO), "--planner", "scripted", "--ego", "ego"]
    return main([*args, "--attach", f"127.0.0.1:{port}", "--csv", str(tmp_path / "r.csv"), *flags])


def test_the_owners_client_order_is_a_one_line_error_and_the_owner_goes_on(
    tmp_path, capsys
) -> None:
    with owned_sumo() as (port, _):
        assert _attach(port, tmp_path, "--client-order", "1") == 2
    err = capsys.readouterr().err
    assert err.startswith(f"qlk-cosim: error: --client-order 1: SUMO at 127.0.0.1:{port}")
    assert "already taken" in err and len(err.splitlines()) == 1
    assert not (tmp_path / "r.csv").exists()


def test_a_simulation_without_the_ego_is_a_one_line_error_naming_it(tmp_path, capsys) -> None:
    (tmp_path / "owner").mkdir()
    no_ego = copy_scenario(tmp_path / "owner", "two_vehicles", drop="ego")
    with owned_sumo(no_ego) as (port, owner):
        assert _attach(port, tmp_path, "--client-order", "2") == 2
    err = capsys.readouterr().err
    assert err.startswith(f"qlk-cosim: error: --attach 127.0.0.1:{port}: the owner's simulation")
    assert "has no vehicle 'ego' (--ego) after 5 s; --scenario" in err
    assert len(err.splitlines()) == 1 and not owner.seen


def test_the_owner_removing_the_ego_is_a_one_line_runtime_error(tmp_path, capsys) -> None:
    with owned_sumo(remove_at=2.0) as (port, owner):
        assert _attach(port, tmp_path, "--client-order", "2") == 1
    err = capsys.readouterr().err
    assert err.startswith("qlk-cosim: error: vehicle 'ego' left the simulation at t=2.")
    assert len(err.splitlines()) == 1 and max(owner.seen) < 2.0
    assert not (tmp_path / "r.csv").exists()


def test_attach_with_nothing_listening_is_one_line_naming_the_address(tmp_path, capsys) -> None:
    assert _attach(_free_port(), tmp_path) == 1
    out, err = capsys.readouterr()
    assert err.startswith("qlk-cosim: error: --attach 127.0.0.1:")
    assert "nothing accepted a TraCI connection there in 5 s" in err
    assert len(err.splitlines()) == 1 and "Retrying" not in out + err


def test_run_attach_flags_are_checked_before_connecting(capsys) -> None:
    base = ["run", "--scenario", str(SCENARIO), "--planner", "scripted", "--attach"]
    assert main([*base, "127.0.0.1:1"]) == 2
    assert "--attach needs --ego" in capsys.readouterr().err
    assert main([*base, "127.0.0.1:1", "--ego", "nobody"]) == 2
    assert "not the scenario's ego" in capsys.readouterr().err
    assert main([*base, "host:port", "--ego", "ego"]) == 2
    assert parse_address("9000") == ("localhost", 9000)
