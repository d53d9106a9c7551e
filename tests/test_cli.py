"""The qlk-cosim CLI entry function: a run writes a row; bad input exits with 2."""

from __future__ import annotations

import csv
import os
import signal
import subprocess
import sys

import pytest
from cosim_helpers import SCENARIOS, copy_scenario, edit_file
from process_helpers import ROOT, lock_held, read_until

from planner.grid import GridConfig
from planner.levelk import CACHE_ENV, LOCK_WAIT_ENV, cache_path
from qlk_cosim.cli import EXIT_INTERRUPTED, EXIT_LOCKED, main, planner_sets
from qlk_cosim.sim.geometry import grid_config_for
from qlk_cosim.sim.scenario import load_scenario


@pytest.mark.sumo
def test_run_appends_a_tidy_row_and_writes_a_trace(tmp_path, capsys) -> None:
    out, trace = tmp_path / "runs.csv", tmp_path / "trace.csv"
    args = ["run", "--scenario", str(SCENARIOS / "one_vehicle.sumocfg"), "--planner", "scripted"]
    args += ["--seed", "0", "--csv", str(out), "--trace", str(trace), "--max-time", "10"]
    assert main(args) == 0
    assert main(args) == 0
    rows = list(csv.DictReader(out.open()))
    assert len(rows) == 2
    assert (rows[0]["outcome"], rows[0]["collision"], rows[0]["timeout"]) == (
        "merge",
        "False",
        "False",
    )
    assert 0 < float(rows[0]["time_to_merge"]) <= 10.0
    timing = {"wall_time", "sumo_time", "mean_planner_time"}
    assert {k: v for k, v in rows[0].items() if k not in timing} == {
        k: v for k, v in rows[1].items() if k not in timing
    }
    assert rows[0]["scenario"] == "one_vehicle" and rows[0]["planner"] == "scripted"
    assert "one_vehicle planner=scripted seed=0" in capsys.readouterr().out
    assert trace.read_text().startswith("time,ego_x,ego_speed,ego_lat,action")


def test_bad_scenario_file_exits_2_naming_file_and_field(tmp_path, capsys) -> None:
    cfg = copy_scenario(tmp_path, "six_vehicles", drop="ego")
    code = main(["run", "--scenario", str(cfg), "--planner", "scripted", "--csv", "x.csv"])
    assert code == 2
    assert "six.rou.xml: no vehicle with vType param qlk.role=ego" in capsys.readouterr().err


def test_unknown_planner_exits_2(capsys) -> None:
    code = main(["run", "--scenario", str(SCENARIOS / "one_vehicle.sumocfg"), "--planner", "zz"])
    assert code == 2
    assert "unknown name 'zz'" in capsys.readouterr().err


def test_missing_arguments_exit_2() -> None:
    assert main(["run"]) == 2


def test_verbose_lines_show_each_decision_with_beliefs() -> None:
    from qlk_cosim.cli import decision_lines

    trace = [
        {
            "time": 0.3,
            "ego_speed": 0.0,
            "ego_lat": 0.2,
            "action": "INDICATE",
            "rollouts": 10,
            "belief_h0_k1": 0.5,
            "belief_h0_k2": 0.5,
        },
        {"time": 0.4, "ego_speed": 0.1, "ego_lat": 0.3, "action": "INDICATE", "rollouts": ""},
        {
            "time": 1.3,
            "ego_speed": 1.0,
            "ego_lat": 0.5,
            "action": "KEEP",
            "rollouts": 7,
            "belief_h0_k1": 0.8,
            "belief_h0_k2": 0.2,
        },
    ]
    lines = decision_lines(trace)
    assert len(lines) == 2
    assert "INDICATE" in lines[0] and "h0:0.50" in lines[0]
    assert "KEEP" in lines[1] and "h0:0.80" in lines[1]


def test_network_of_a_lane_too_narrow_for_the_ego_exits_2_naming_the_net_file(
    tmp_path, capsys
) -> None:
    cfg = copy_scenario(tmp_path, "one_vehicle")
    net = tmp_path / "road.net.xml"
    edit_file(
        net,
        'index="1" speed="13.89" length="420.00" width="3.50"',
        'index="1" speed="13.89" length="420.00" width="1.70"',
    )
    code = main(
        ["run", "--scenario", str(cfg), "--planner", "scripted", "--csv", str(tmp_path / "x.csv")]
    )
    assert code == 2
    assert "does not fit the 1.7 m lane of road.net.xml" in capsys.readouterr().err


def test_set_gives_planner_options_as_yaml_values_and_names_a_bad_key() -> None:
    assert planner_sets("qlk", ["collision_margin=0.5", "lambdas=[1, 3]"], False) == {
        "collision_margin": 0.5,
        "lambdas": [1, 3],
    }
    assert planner_sets("cv-mpc", [], True) == {"safety": False}
    for sets, field in (
        (["collision_margin=-1"], "collision_margin"),
        (["no_such_option=1"], "no_such_option"),
        (["phi"], "KEY=VALUE"),
        (["safety=false"], "twice"),  # with --no-safety below
    ):
        with pytest.raises(ValueError, match=field):
            planner_sets("qlk", sets, no_safety=sets == ["safety=false"])


def test_run_with_a_bad_set_exits_2_before_starting_sumo(capsys) -> None:
    code = main(
        [
            "run",
            "--scenario",
            str(SCENARIOS / "one_vehicle.sumocfg"),
            "--planner",
            "qlk",
            "--set",
            "collision_margin=lots",
        ]
    )
    assert code == 2
    assert "--set collision_margin" in capsys.readouterr().err


@pytest.mark.parametrize("command", ["precompute", "levels"])
def test_cache_dir_naming_a_file_exits_2_naming_the_flag(tmp_path, capsys, command) -> None:
    cache = tmp_path / "cache"
    cache.write_bytes(b"not a folder")
    out = ["--out", str(tmp_path / "l.png")] if command == "levels" else []
    assert main([command, "--cache-dir", str(cache), *out]) == 2
    err = capsys.readouterr().err
    assert f"--cache-dir: {cache} exists and is not a folder" in err
    assert len(err.splitlines()) == 1 and cache.read_bytes() == b"not a folder"


def test_a_cache_lock_held_too_long_exits_75_with_one_line_naming_it_and_its_holder(
    tmp_path, monkeypatch, capsys
) -> None:
    monkeypatch.setenv(LOCK_WAIT_ENV, "0.5")
    path = cache_path(GridConfig(), 2, tmp_path)
    with lock_held(path) as holder:
        assert main(["precompute", "--cache-dir", str(tmp_path)]) == EXIT_LOCKED
    err = capsys.readouterr().err
    assert err.startswith(f"qlk-cosim: error: Q-table cache: {path}.lock is held by pid")
    assert f"pid {holder.pid}, gave up after 0.5 s" in err and len(err.splitlines()) == 1
    assert not path.exists()


def test_a_bad_lock_wait_exits_2_naming_the_variable(monkeypatch, capsys) -> None:
    monkeypatch.setenv(LOCK_WAIT_ENV, "forever")
    assert main(["precompute"]) == 2
    assert f"${LOCK_WAIT_ENV}: must be a number" in capsys.readouterr().err


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_ctrl_c_while_run_loads_exits_130_with_one_line(tmp_path) -> None:
    """SIGINT while the run waits for the Q tables (another process holds their lock)."""
    scenario = SCENARIOS / "one_vehicle.sumocfg"
    path = cache_path(grid_config_for(load_scenario(scenario)), 2, tmp_path)
    env = {**os.environ, CACHE_ENV: str(tmp_path), LOCK_WAIT_ENV: "300"}
    cmd = [sys.executable, "-m", "qlk_cosim.cli", "run", "--scenario", str(scenario)]
    cmd += ["--planner", "qlk", "--csv", str(tmp_path / "r.csv")]
    with lock_held(path):
        # SIGINT at its default in the child: a suite started in the background (a
        # non-interactive shell's `&`) ignores it, the child would inherit that, and
        # Python raises KeyboardInterrupt only where SIGINT was not ignored at its start.
        run = subprocess.Popen(
            cmd, env=env, cwd=ROOT, stderr=subprocess.PIPE, preexec_fn=_default_sigint
        )
        try:
            assert run.stderr is not None
            said = read_until(run.stderr, "waiting for the Q-table cache lock")
            assert f"{path}.lock" in said, said  # the run is loading the planner
            run.send_signal(signal.SIGINT)
            rest = run.communicate(timeout=120)[1].decode()
        finally:
            if run.poll() is None:
                run.kill()
    assert run.returncode == EXIT_INTERRUPTED
    assert rest.strip() == "qlk-cosim: error: interrupted", rest
    assert not (tmp_path / "r.csv").exists()


def test_levels_with_an_ego_margin_weight_out_of_range_exits_2_naming_the_flag(
    tmp_path, capsys
) -> None:
    assert main(["levels", "--ego-margin-weight", "-1", "--out", str(tmp_path / "l.png")]) == 2
    assert "--ego-margin-weight: must be in 0..1000 per step" in capsys.readouterr().err
