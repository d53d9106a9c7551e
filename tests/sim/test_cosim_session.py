"""Starting SUMO through traci: no traci retry lines, and a SUMO that cannot start is an
error at once (not a minute of retries)."""

from __future__ import annotations

import pytest
from cosim_helpers import SCENARIOS

from qlk_cosim.sim.session import ConnectError, connect, open_session

ONE = SCENARIOS / "one_vehicle.sumocfg"


@pytest.mark.sumo
def test_the_traci_backend_starts_sumo_without_retry_lines(capfd) -> None:
    for seed in (0, 1):
        with open_session(ONE, seed, backend="traci") as s:
            s.conn.simulationStep()
            assert s.conn.simulation.getTime() == pytest.approx(0.1)
    out, err = capfd.readouterr()
    assert "Retrying" not in out + err and "Could not connect" not in out + err


@pytest.mark.sumo
def test_a_sumo_that_exits_before_listening_is_a_traci_error() -> None:
    import traci

    with pytest.raises(traci.TraCIException, match="already finished"):
        open_session(ONE, 0, backend="traci", extra_args=["--no-such-option"])


def test_connect_with_nothing_listening_names_the_address_after_its_wait(capfd) -> None:
    import socket

    with socket.socket() as s:  # a port that was free a moment ago
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with pytest.raises(ConnectError, match=rf"^nothing accepted a connection at 127.0.0.1:{port}"):
        connect(port, "nobody", "127.0.0.1", wait=0.2)
    assert "Retrying" not in "".join(capfd.readouterr())
