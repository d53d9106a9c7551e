"""An episode measures only what the planner drove: the ego is ours from its first step,
and the episode starts only when every vehicle is inserted (or exits 2 saying why).

Scenario files SUMO would fail on inside the episode are refused when they load, exit 2
naming the file and field.
"""

from __future__ import annotations

import csv
from pathlib import Path

import pytest
from cosim_helpers import copy_scenario, edit_file

from qlk_cosim.cli import main
from qlk_cosim.sim.scenario import ScenarioError, load_scenario

H0 = '<vehicle id="h0" type="human_type" route="r" depart="0" departLane="1" departPos="92.00"'
EGO = 'id="ego" type="ego_type" route="r" depart="0"'


def _run(cfg: Path, tmp: Path, *extra: str) -> list[str]:
    return [
        "run",
        "--scenario",
        str(cfg),
        "--csv",
        str(tmp / "r.csv"),
        "--max-time",
        "8",
        *extra,
    ]


@pytest.mark.sumo
@pytest.mark.parametrize("planner", ["cv-mpc", "scripted"])
def test_ego_stays_in_its_lane_and_speed_while_a_delayed_human_is_inserted(
    tmp_path: Path, planner
) -> None:
    cfg = copy_scenario(tmp_path)
    edit_file(tmp_path / "one.rou.xml", H0, H0.replace('depart="0"', 'depart="1.5"'))
    trace = tmp_path / "t.csv"
    assert main([*_run(cfg, tmp_path, "--trace", str(trace)), "--planner", planner]) == 0
    rows = list(csv.DictReader(trace.open()))
    first = rows[0]
    assert float(first["start_time"]) >= 1.5  # the clock starts when h0 is in
    assert abs(float(first["ego_lat"])) < 0.05 and float(first["ego_speed"]) < 0.5
    assert first["h0_x"] != ""  # h0 is on the road at the planner's first decision


@pytest.mark.sumo
def test_human_blocking_the_egos_place_exits_2_saying_why(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    cfg = copy_scenario(tmp_path)
    edit_file(
        tmp_path / "one.rou.xml",
        H0,
        H0.replace('departLane="1" departPos="92.00"', 'departLane="0" departPos="100.00"'),
    )
    assert main([*_run(cfg, tmp_path), "--planner", "scripted"]) == 2
    err = capsys.readouterr().err
    assert "one_vehicle.sumocfg: SUMO did not insert h0 within 5.1 s" in err
    assert "one.rou.xml" in err and "Traceback" not in err
    assert not (tmp_path / "r.csv").exists()


@pytest.mark.parametrize("depart", ["50", "inf", "triggered", "-1"])
def test_ego_departing_after_the_insertion_wait_is_refused_at_load(tmp_path: Path, depart) -> None:
    cfg = copy_scenario(tmp_path)
    edit_file(tmp_path / "one.rou.xml", EGO, EGO.replace('depart="0"', f'depart="{depart}"'))
    with pytest.raises(ScenarioError, match=rf"one\.rou\.xml: vehicle ego depart: '{depart}'"):
        load_scenario(cfg)


def test_ego_departing_late_exits_2_before_sumo_starts(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    cfg = copy_scenario(tmp_path)
    edit_file(tmp_path / "one.rou.xml", EGO, EGO.replace('depart="0"', 'depart="50"'))
    assert main([*_run(cfg, tmp_path), "--planner", "scripted"]) == 2
    assert "vehicle ego depart: '50': need a number of seconds in 0..5" in capsys.readouterr().err


@pytest.mark.parametrize("speed", ["1e9", "14"])
def test_human_depart_speed_above_its_max_speed_exits_2_naming_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], speed
) -> None:
    cfg = copy_scenario(tmp_path)
    edit_file(tmp_path / "one.rou.xml", 'departSpeed="3.00"', f'departSpeed="{speed}"')
    assert main([*_run(cfg, tmp_path), "--planner", "scripted"]) == 2
    err = capsys.readouterr().err
    assert f"one.rou.xml: vehicle h0 departSpeed: {speed} m/s is above 13.89 m/s" in err


def test_depart_speed_that_is_not_a_number_is_reported_in_m_per_s(tmp_path: Path) -> None:
    cfg = copy_scenario(tmp_path)
    edit_file(tmp_path / "one.rou.xml", 'departSpeed="3.00"', 'departSpeed="nan"')
    with pytest.raises(
        ScenarioError, match=r"h0 departSpeed: 'nan' is not a finite number \(m/s\)"
    ):
        load_scenario(cfg)


def test_platoon_that_does_not_fit_exits_2_when_the_scenario_loads(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    cfg = copy_scenario(tmp_path, "dense_stream")
    edit_file(
        tmp_path / "dense.rou.xml", 'key="qlk.gapMax" value="7.0"', 'key="qlk.gapMax" value="9.0"'
    )
    with pytest.raises(ScenarioError, match="the platoon does not fit"):
        load_scenario(cfg)
    assert main([*_run(cfg, tmp_path), "--planner", "scripted"]) == 2
    err = capsys.readouterr().err
    assert "dense.rou.xml: h1" in err and "move the lead forward" in err
    assert "Traceback" not in err


def test_scenario_that_is_a_symlink_loop_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "a.sumocfg").symlink_to(tmp_path / "b.sumocfg")
    (tmp_path / "b.sumocfg").symlink_to(tmp_path / "a.sumocfg")
    assert main([*_run(tmp_path / "a.sumocfg", tmp_path), "--planner", "scripted"]) == 2
    assert "a.sumocfg: cannot resolve the path" in capsys.readouterr().err


@pytest.mark.parametrize(
    "path,says", [("DIR", "is a directory, not a file"), ("/dev/null", "not a regular file")]
)
def test_scenario_that_is_no_file_says_what_it_is(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], path, says
) -> None:
    target = tmp_path if path == "DIR" else Path(path)
    assert main([*_run(target, tmp_path), "--planner", "scripted"]) == 2
    assert says in capsys.readouterr().err
