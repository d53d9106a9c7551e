"""The planner as one TraCI client of a SUMO that another program started and owns.

The owner starts ``sumo -c X.sumocfg --remote-port P --num-clients K`` (SUMO coupled with
CARLA, a traffic manager, a second planner, ...). :func:`run_attached` connects to
``HOST:P``, sets its client order (``setOrder``; SUMO steps once every client has asked
for the step, serving the clients in that order), takes over only the ego (speed mode,
lane-change mode, the controller) and runs the usual episode on it: mapping, planner,
safety layer, metrics and trace. The humans and the rest of the scene stay the owner's:
no driver models of ours and no placement of the platoon. At the end it closes only its
own connection; the simulation goes on for the other clients.

The scenario file gives the geometry (network, sizes, roles) and must be the one the
owner runs (or one with the same network and vehicle ids); ``--ego`` names the vehicle
to drive, the scenario's ego. Per-step state comes from subscriptions
(``qlk_cosim.sim.subscriptions``), so the socket costs few round trips per step.
"""

from __future__ import annotations

import itertools
import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from qlk_cosim.sim.drivers import Driver
from qlk_cosim.sim.episode import EpisodeConfig, RunResult, run_episode
from qlk_cosim.sim.insertion import INSERT_WAIT, InsertionError
from qlk_cosim.sim.planners import Planner
from qlk_cosim.sim.randomize import Draw
from qlk_cosim.sim.scenario import Scenario, ScenarioError
from qlk_cosim.sim.session import ConnectError, Session, TimedConnection, connect
from qlk_cosim.sim.subscriptions import subscribed

BACKEND = "traci-attached"


class AttachError(RuntimeError):
    """The owner's SUMO cannot be reached, closed the connection, or removed the ego
    during the episode (exit 1)."""


class AttachInputError(AttachError):
    """A flag or the scenario does not fit the owner's simulation: its client order is
    taken, or its vehicles are not there (exit 2; nothing was run)."""


_labels = itertools.count()


@dataclass(frozen=True)
class AttachOptions:
    """Where the owner's SUMO listens (host, TCP port), the ego's vehicle id, this
    client's order among the clients (1 = served first), and how long (s) to wait for
    the owner's SUMO to accept the connection (it may still be loading)."""

    host: str
    port: int
    ego: str
    client_order: int = 1
    wait: float = 5.0


def parse_address(text: str) -> tuple[str, int]:
    """``HOST:PORT`` (or ``PORT``) -> (host, port); ValueError naming the text."""
    host, sep, port = text.rpartition(":")
    try:
        number = int(port)
    except ValueError:
        raise ValueError(f"--attach {text!r}: expected HOST:PORT") from None
    if not 0 < number < 65536:
        raise ValueError(f"--attach {text!r}: port must be in 1..65535")
    return (host or "localhost") if sep else "localhost", number


def for_ego(scenario: Scenario, ego: str) -> Scenario:
    """``scenario`` if ``ego`` is its ego (the vehicle of the ``qlk.role`` ego, in lane 0);
    ScenarioError naming both ids otherwise."""
    if ego != scenario.ego_id:
        raise ScenarioError(
            f"{scenario.sumocfg.name}: --ego {ego!r} is not the scenario's ego "
            f"({scenario.ego_id!r}); the owner's simulation must use the scenario's ids"
        )
    return scenario


def attach(options: AttachOptions) -> Session:
    """Connect to the owner's SUMO and set this client's order (before the first step).

    AttachError when nothing accepts the connection within ``options.wait`` s;
    AttachInputError when SUMO refuses the order (another client has it): the
    connection is closed first, so the owner's simulation goes on.
    """
    import traci

    label = f"qlk-attach-{os.getpid()}-{next(_labels)}"
    where = f"{options.host}:{options.port}"
    try:
        conn = connect(options.port, label, options.host, options.wait)
    except ConnectError as exc:
        raise AttachError(
            f"--attach {where}: nothing accepted a TraCI connection there in "
            f"{options.wait:g} s; start the owner's SUMO first (sumo --remote-port "
            f"{options.port} --num-clients K)"
        ) from exc
    try:
        conn.setOrder(options.client_order)
    except traci.TraCIException as exc:
        conn.close()
        raise AttachInputError(
            f"--client-order {options.client_order}: SUMO at {where} refused it ({exc}); "
            "every client needs an order of its own (the owner's is taken)"
        ) from exc
    return Session(conn=conn, backend=BACKEND)


def _missing(conn: Any, scenario: Scenario, options: AttachOptions) -> AttachInputError:
    """The error of an owner's simulation without (some of) the scenario's vehicles."""
    wanted = [scenario.ego_id, *scenario.human_ids, *scenario.obstacle_ids]
    present = set(conn.vehicle.getIDList())
    missing = ", ".join(repr(v) for v in wanted if v not in present)
    ego = " (--ego)" if scenario.ego_id not in present else ""
    return AttachInputError(
        f"--attach {options.host}:{options.port}: the owner's simulation has no vehicle "
        f"{missing}{ego} after {INSERT_WAIT:g} s; --scenario {scenario.sumocfg} must be the "
        "file the owner runs (or one with its vehicle ids)"
    )


def _ego_left(conn: Any, ego: str) -> AttachError | None:
    """The error of an episode whose ego the owner removed (None if the ego is there)."""
    if ego in conn.vehicle.getIDList():
        return None
    return AttachError(
        f"vehicle {ego!r} left the simulation at t={conn.simulation.getTime():.1f} s "
        "(removed by the owner, or it arrived); the episode has no result"
    )


def _owner_drives(scenario: Scenario, d: Draw) -> Sequence[Driver]:
    return ()


def run_attached(
    scenario: Scenario,
    planner: Planner,
    planner_name: str,
    seed: int,
    options: AttachOptions,
    cfg: EpisodeConfig | None = None,
) -> RunResult:
    """Attach to the owner's SUMO, drive ``options.ego`` for one episode, detach.

    ``seed`` seeds only our side (the planner's draw; SUMO's seed is the owner's). The
    row's ``yielding`` is the seed's draw, not the owner's humans.
    """
    import traci

    sc = for_ego(scenario, options.ego)
    with attach(options) as session:
        conn = TimedConnection(subscribed(session.conn))
        try:
            result = run_episode(conn, sc, planner, seed, cfg, _owner_drives, place=False)
        except traci.FatalTraCIError as exc:
            session._closed = True  # the socket is gone
            where = f"{options.host}:{options.port}"
            raise AttachError(f"--attach {where}: SUMO closed the connection ({exc})") from exc
        except InsertionError as exc:
            raise _missing(session.conn, sc, options) from exc
        except traci.TraCIException as exc:  # e.g. "Vehicle 'ego' is not known"
            left = _ego_left(session.conn, sc.ego_id)
            if left is None:
                raise
            raise left from exc
        return RunResult(
            planner=planner_name, backend=BACKEND, episode=result, sumo_time=conn.seconds
        )
