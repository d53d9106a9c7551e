"""Inputs that would hang are refused with exit 2 before any run: budgets beyond 60 s or
1e8 rollouts per decision, planner options beyond their range, an unreachable display."""

from __future__ import annotations

import socket
import time
from pathlib import Path

import pytest
from cosim_helpers import SCENARIOS

from qlk_cosim.cli import main
from qlk_cosim.sim.gui_view import x_display_reachable
from qlk_cosim.sim.planners import planner_options

ONE = str(SCENARIOS / "one_vehicle.sumocfg")


def _run(tmp, planner: str, *extra: str) -> list[str]:
    csv = str(tmp / "r.csv")
    return ["run", "--scenario", ONE, "--planner", planner, "--csv", csv, *extra]


@pytest.mark.parametrize(
    "flag,value,says",
    [
        ("--seconds", "inf", "--seconds must be in (0, 60] s per decision, got inf"),
        ("--seconds", "1e30", "--seconds must be in (0, 60] s per decision, got 1e+30"),
        ("--seconds", "61", "--seconds must be in (0, 60] s per decision, got 61"),
        ("--rollouts", "99999999999999999999", "--rollouts must be in 1..1e+08 per decision"),
    ],
)
def test_run_budget_beyond_its_bound_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], flag, value, says
) -> None:
    assert main(_run(tmp_path, "qlk", flag, value)) == 2
    assert says in capsys.readouterr().err
    assert not (tmp_path / "r.csv").exists()


@pytest.mark.parametrize(
    "budget,says",
    [
        ("{rollouts: 100000000000000000000}", "budget.rollouts: must be an integer <= 100000000"),
        ("{seconds: 1.0e+300}", "budget.seconds: must be <= 60 s per decision"),
    ],
)
def test_sweep_budget_beyond_its_bound_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], budget, says
) -> None:
    cfg = tmp_path / "cfg.yaml"
    cfg.write_text(
        f"out: {tmp_path / 'out'}\nscenarios: [{ONE}]\nplanners: [qlk]\nseeds: [0]\n"
        f"budget: {budget}\n"
    )
    assert main(["sweep", str(cfg), "--no-progress"]) == 2
    assert says in capsys.readouterr().err


@pytest.mark.parametrize(
    "planner,item,says",
    [
        ("cv-mpc", "horizon=100000000", "--set horizon: must be in 4..12 steps, got 100000000"),
        ("qlk", "horizon=1000", "--set horizon: must be in 1..20 steps"),
        ("qlk", "lambdas=[1, 1000]", "--set lambdas: must be in 0.001..100"),
        ("qlk", "k_max=50", "--set k_max: must be in 1..4 levels"),
        ("scripted", "cruise=1000", "--set cruise: must be in 0..8 m/s"),
        ("qlk", "courtesy=500", "--set courtesy: must be in 0..100 periods per m/s^2, got 500"),
        (
            "qlk",
            "collision_margin=1e9",
            "--set collision_margin: must be in 0..5 m, got 1000000000.0",
        ),
    ],
)
def test_planner_option_beyond_its_range_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], planner, item, says
) -> None:
    t0 = time.monotonic()
    assert main(_run(tmp_path, planner, "--set", item)) == 2
    assert says in capsys.readouterr().err
    assert time.monotonic() - t0 < 10


def test_sweep_planner_option_beyond_its_range_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    cfg = tmp_path / "cfg.yaml"
    cfg.write_text(
        f"out: {tmp_path / 'out'}\nscenarios: [{ONE}]\nseeds: [0]\n"
        "planners: [{name: cv-mpc, kwargs: {horizon: 100000000}}]\n"
    )
    assert main(["sweep", str(cfg), "--no-progress"]) == 2
    assert "kwargs.horizon: must be in 4..12 steps" in capsys.readouterr().err


def test_sweep_option_written_as_yaml_text_number_is_explained(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    cfg = tmp_path / "cfg.yaml"
    cfg.write_text(
        f"out: {tmp_path / 'out'}\nscenarios: [{ONE}]\nseeds: [0]\n"
        "planners: [{name: qlk, kwargs: {collision_margin: 1e9}}]\n"
    )
    assert main(["sweep", str(cfg), "--no-progress"]) == 2
    assert "got the text '1e9' (YAML reads an exponent without a dot" in capsys.readouterr().err


def test_sumo_lc_lists_no_private_fields_and_refuses_setting_them(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert set(planner_options("sumo-lc")) == {"max_speed", "heading_max"}
    assert main(_run(tmp_path, "sumo-lc", "--set", "_max_speed_lat=1")) == 2
    err = capsys.readouterr().err
    assert "--set _max_speed_lat: not an option of sumo-lc (options: heading_max, max_speed)" in err


def test_gui_with_an_unreachable_display_fails_once_with_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch
) -> None:
    monkeypatch.setenv("DISPLAY", ":99")
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    t0 = time.monotonic()
    assert main(_run(tmp_path, "scripted", "--gui")) == 2
    assert time.monotonic() - t0 < 10
    err = capsys.readouterr().err
    assert "--gui: cannot reach the X display DISPLAY=:99" in err
    assert err.count("error") == 1


def test_display_with_a_listening_socket_counts_as_reachable(tmp_path: Path) -> None:
    path = str(tmp_path / "X0")
    with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as server:
        server.bind(path)
        server.listen(1)
        assert x_display_reachable(f"{path}:0")
    assert not x_display_reachable(f"{tmp_path / 'none'}:0")
    assert not x_display_reachable("not a display")
