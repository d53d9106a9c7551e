"""The Dask flags of sweep, anytime and belief (--scheduler, --cluster, --workers,
--tls-*): a bad value is exit 2 with one line naming the flag, before the runs file is
made; a scheduler that is not Dask (on 127.0.0.1, started here) is exit 1 within the
connect timeout, one line naming --scheduler and the address, no traceback."""

from __future__ import annotations

import http.server
import socket
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest
from cosim_helpers import SCENARIOS

from qlk_cosim.cli import main
from qlk_cosim.experiments.executors import (
    ClusterError,
    DaskExecutor,
    max_local_workers,
    parse_scheduler,
)

pytest.importorskip("distributed")

ONE = str(SCENARIOS / "one_vehicle.sumocfg")


def _config(tmp_path: Path) -> Path:
    path = tmp_path / "cfg.yaml"
    body = f"scenarios: [{ONE}]\nplanners: [scripted]\nseeds: [0]\n"
    path.write_text(f"out: {tmp_path / 'out'}\n{body}")
    return path


def _sweep(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], *flags: str
) -> tuple[int, list[str]]:
    code = main(["sweep", str(_config(tmp_path)), "--no-progress", *flags])
    err = capsys.readouterr().err
    assert "Traceback" not in err, err
    return code, [line for line in err.splitlines() if "error:" in line]


@pytest.mark.parametrize(
    "address", ["garbage", "http://127.0.0.1:8786", "tcp://127.0.0.1", "tcp://h:99999", ""]
)
def test_a_scheduler_address_that_is_not_one_exits_2_before_the_runs_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], address
):
    code, errors = _sweep(tmp_path, capsys, "--scheduler", address)
    assert code == 2
    assert len(errors) == 1 and "--scheduler" in errors[0], errors
    assert not (tmp_path / "out" / "runs.csv").exists()


def test_scheduler_addresses_of_tcp_and_tls_are_taken_apart():
    assert parse_scheduler("tcp://10.0.0.5:8786") == ("tcp", "10.0.0.5", 8786)
    assert parse_scheduler("tls://[::1]:8786") == ("tls", "::1", 8786)
    assert parse_scheduler("tls://sched.example:1") == ("tls", "sched.example", 1)


def test_workers_beside_a_scheduler_exits_2_naming_both(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
):
    code, errors = _sweep(tmp_path, capsys, "--scheduler", "tcp://127.0.0.1:1", "--workers", "3")
    assert code == 2
    assert len(errors) == 1 and "--workers" in errors[0] and "--scheduler" in errors[0], errors
    assert not (tmp_path / "out" / "runs.csv").exists()


def test_more_local_cluster_workers_than_the_bound_exits_2_naming_workers(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
):
    most = max_local_workers()
    assert most >= 1
    code, errors = _sweep(tmp_path, capsys, "--cluster", "local", "--workers", "10000")
    assert code == 2
    assert len(errors) == 1, errors
    assert "--workers 10000" in errors[0] and f"at most {most}" in errors[0], errors
    assert not (tmp_path / "out" / "runs.csv").exists()


def test_the_help_states_the_local_cluster_bound(capsys: pytest.CaptureFixture[str]):
    assert main(["sweep", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "workers per core" in text and "(ulimit -n)" in text


@pytest.mark.parametrize(
    ("flags", "named"),
    [
        (["--tls-cert", "c.pem"], "--tls-cert: only with --scheduler tls://"),
        (["--scheduler", "tls://127.0.0.1:1"], "--scheduler tls://127.0.0.1:1: no TLS certif"),
        (
            ["--scheduler", "tcp://127.0.0.1:1", "--tls-ca-file", "ca.pem"],
            "--tls-ca-file: only with --scheduler tls://",
        ),
        (
            ["--scheduler", "tls://127.0.0.1:1", "--tls-ca-file", "ca.pem"],
            "--tls-cert, --tls-key: needed with --tls-ca-file",
        ),
        (
            ["--scheduler", "tls://127.0.0.1:1"]
            + ["--tls-ca-file", "no-ca.pem", "--tls-cert", "c", "--tls-key", "k"],
            "--tls-ca-file: no-ca.pem: not a readable file",
        ),
    ],
)
def test_tls_files_that_do_not_fit_exit_2_naming_the_flag(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], flags, named
):
    code, errors = _sweep(tmp_path, capsys, *flags)
    assert code == 2
    assert len(errors) == 1 and named in errors[0], errors


@contextmanager
def _server(handle: Callable[[socket.socket], None]) -> Iterator[int]:
    """A TCP server on 127.0.0.1 that hands each connection to ``handle``; its port."""
    listener = socket.create_server(("127.0.0.1", 0))
    listener.settimeout(0.2)
    stop = threading.Event()
    conns: list[socket.socket] = []

    def serve() -> None:
        while not stop.is_set():
            try:
                conn, _ = listener.accept()
            except TimeoutError:
                continue
            conns.append(conn)
            handle(conn)

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    try:
        yield listener.getsockname()[1]
    finally:
        stop.set()
        thread.join(timeout=5)
        for c in conns:
            c.close()
        listener.close()


def _silent(conn: socket.socket) -> None:
    """Accept and say nothing."""


def _http_at_once(conn: socket.socket) -> None:
    """Answer HTTP before any request (read as a frame length: exabytes)."""
    conn.sendall(b"HTTP/1.0 400 Bad Request\r\nContent-Length: 0\r\n\r\n")


@contextmanager
def _http_server() -> Iterator[int]:
    """Python's own HTTP server on 127.0.0.1 (it waits for a request line)."""
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), http.server.BaseHTTPRequestHandler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield server.server_address[1]
    finally:
        server.shutdown()
        server.server_close()
        thread.join(timeout=5)


SERVERS = {
    "silent": lambda: _server(_silent),
    "http-at-once": lambda: _server(_http_at_once),
    "http.server": _http_server,
}


@pytest.mark.parametrize("kind", sorted(SERVERS))
def test_a_scheduler_that_is_not_dask_fails_in_bounded_time(kind):
    with SERVERS[kind]() as port:
        address = f"tcp://127.0.0.1:{port}"
        with pytest.raises(ClusterError, match=f"--scheduler {address}: "):
            DaskExecutor(scheduler=address, connect_timeout=1.0).check()


@pytest.mark.parametrize("kind", ["silent", "http-at-once"])
def test_a_sweep_on_a_scheduler_that_is_not_dask_exits_1_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], kind
):
    with SERVERS[kind]() as port:
        address = f"tcp://127.0.0.1:{port}"
        code, errors = _sweep(tmp_path, capsys, "--scheduler", address)
    assert code == 1
    assert len(errors) == 1 and f"--scheduler {address}: " in errors[0], errors
    assert not (tmp_path / "out" / "runs.csv").exists()


def test_a_scheduler_nobody_listens_on_exits_1_naming_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
):
    with socket.create_server(("127.0.0.1", 0)) as s:
        port = s.getsockname()[1]  # closed again below: nothing listens there
    code, errors = _sweep(tmp_path, capsys, "--scheduler", f"tcp://127.0.0.1:{port}")
    assert code == 1
    assert len(errors) == 1 and "cannot connect (Connection refused)" in errors[0], errors
