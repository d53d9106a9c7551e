"""Starting an episode: wait until SUMO has inserted every vehicle of the scenario (the
ego held under our control from its first step), then place the platoon."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from qlk_cosim.sim import control
from qlk_cosim.sim.randomize import Draw, depart_speeds, platoon_positions
from qlk_cosim.sim.scenario import DEPART_MAX, Scenario, ScenarioError
from qlk_cosim.sim.session import STEP_LENGTH

#: How long (s of SUMO time) an episode waits for the scenario's vehicles to be inserted;
#: ``load_scenario`` refuses a later ``depart``.
INSERT_WAIT = DEPART_MAX


class InsertionError(ScenarioError):
    """SUMO did not insert every vehicle of the scenario in time; names file and vehicle."""


def hold_ego(conn: Any, ego: str, step: float = STEP_LENGTH) -> None:
    """Keep the ego under our control while the episode waits: SUMO's lane changing and
    safety checks off (``control.take_over``), its speed held for the next step."""
    control.take_over(conn, ego)
    conn.vehicle.setAcceleration(ego, 0.0, step)


def insert_all(conn: Any, scenario: Scenario, max_steps: int | None = None) -> float:
    """Step until every vehicle of the scenario is in the network.

    From the step that inserts it the ego is held (:func:`hold_ego`: in its lane, at
    its speed), so SUMO's own models never move it before the planner's first decision.
    Returns the episode's start time: SUMO's time (s) after the step in which the last
    vehicle was inserted (when all depart together, the ego's first step), so that times
    measured from it equal SUMO's output times (fcd writes the state after a step under
    the time the step began) minus the ego's first record. ``max_steps`` defaults to
    INSERT_WAIT; a vehicle still missing then is an :class:`InsertionError`.
    """
    if max_steps is None:
        max_steps = int(round(INSERT_WAIT / STEP_LENGTH)) + 1
    wanted = {scenario.ego_id, *scenario.human_ids, *scenario.obstacle_ids}
    for _ in range(max_steps):
        conn.simulationStep()
        present = set(conn.vehicle.getIDList())
        if scenario.ego_id in present:
            hold_ego(conn, scenario.ego_id)
        if wanted <= present:
            return float(conn.simulation.getTime())
    missing = sorted(wanted - set(conn.vehicle.getIDList()))
    raise InsertionError(not_inserted_message(scenario, missing, max_steps * STEP_LENGTH))


def not_inserted_message(scenario: Scenario, missing: Sequence[str], waited: float) -> str:
    """Why the episode cannot start: which vehicles SUMO did not insert, and where."""
    rou = ", ".join(p.name for p in scenario.route_files)
    return (
        f"{scenario.sumocfg.name}: SUMO did not insert {', '.join(missing)} within "
        f"{waited:g} s (the episode starts only when every vehicle is on the road): its "
        f"depart place is taken by another vehicle, or it cannot depart there; move it "
        f"(departPos / departLane / depart in {rou})"
    )


def place_humans(conn: Any, scenario: Scenario, d: Draw) -> None:
    """Move the platoon to its seeded positions (lead at departPos + shift, followers at
    the drawn gaps); humans with ``qlk.departSpeed=target`` get their drawn target speed.

    moveTo and setPreviousSpeed take effect in the next simulationStep, which this
    function performs.
    """
    for vid, pos in platoon_positions(scenario, d).items():
        lane = conn.vehicle.getLaneID(vid)
        if abs(conn.vehicle.getLanePosition(vid) - pos) > 1e-6:
            conn.vehicle.moveTo(vid, lane, max(pos, 0.0))
    for vid, speed in depart_speeds(scenario, d).items():
        conn.vehicle.setPreviousSpeed(vid, speed)
    conn.simulationStep()
