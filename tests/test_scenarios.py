"""Scenario files: loading, role identification, validation errors, plain `sumo -c`."""

from __future__ import annotations

import subprocess

import pytest
from cosim_helpers import CONFIGS, SCENARIOS, copy_scenario

from qlk_cosim.randomize import draw, platoon_positions
from qlk_cosim.scenario import ScenarioError, load_scenario
from qlk_cosim.session import sumo_binary


@pytest.mark.parametrize(
    ("name", "n"), [("one_vehicle", 1), ("two_vehicles", 2), ("six_vehicles", 6)]
)
def test_scenario_identifies_ego_humans_and_obstacles(name: str, n: int) -> None:
    sc = load_scenario(SCENARIOS / f"{name}.sumocfg")
    assert sc.ego_id == "ego"
    assert len(sc.humans) == n
    assert set(sc.obstacle_ids) == {"stopped", "bicycle"}
    assert sc.lane_width == pytest.approx(3.5)
    assert (sc.ego_lane, sc.target_lane) == (0, 1)
    assert all(h.target_speed_min == 3.0 and h.target_speed_max == 6.0 for h in sc.humans)
    assert [h.depart_pos for h in sc.humans] == sorted(
        (h.depart_pos for h in sc.humans), reverse=True
    )


def test_scenario_without_ego_names_file_and_field(tmp_path) -> None:
    cfg = copy_scenario(tmp_path, "six_vehicles", drop="ego")
    with pytest.raises(
        ScenarioError, match=r"six\.rou\.xml: no vehicle with vType param qlk\.role=ego"
    ):
        load_scenario(cfg)


def test_scenario_without_obstacle_is_rejected(tmp_path) -> None:
    cfg = copy_scenario(tmp_path, "one_vehicle", drop="stopped|bicycle")
    with pytest.raises(ScenarioError, match=r"one\.rou\.xml: .*qlk\.role=obstacle"):
        load_scenario(cfg)


def test_missing_and_unparsable_files_are_named(tmp_path) -> None:
    with pytest.raises(ScenarioError, match="nothere.sumocfg: file not found"):
        load_scenario(tmp_path / "nothere.sumocfg")
    cfg = copy_scenario(tmp_path, "two_vehicles")
    (tmp_path / "two.rou.xml").write_text("<routes><vehicle")
    with pytest.raises(ScenarioError, match=r"two\.rou\.xml: cannot parse XML"):
        load_scenario(cfg)


def test_bad_human_param_is_named(tmp_path) -> None:
    cfg = copy_scenario(tmp_path, "one_vehicle")
    rou = tmp_path / "one.rou.xml"
    rou.write_text(
        rou.read_text().replace('key="qlk.gapMax" value="10.0"', 'key="qlk.gapMax" value="x"')
    )
    with pytest.raises(ScenarioError, match=r"one\.rou\.xml: h0 qlk\.gapMax: not a number"):
        load_scenario(cfg)


def test_draw_is_reproducible_and_within_ranges() -> None:
    sc = load_scenario(SCENARIOS / "six_vehicles.sumocfg")
    a, b = draw(sc, 7), draw(sc, 7)
    assert a == b
    assert draw(sc, 8) != a
    assert all(3.0 <= v <= 6.0 for v in a.target_speeds.values())
    assert all(5.0 <= g <= 10.0 for vid, g in a.gaps.items() if vid != "h0")
    assert draw(sc, 7, yielding=True).yielding is True
    pos = platoon_positions(sc, a)
    assert abs(pos["h0"] - 92.0) <= 4.0
    assert pos["h0"] - 5.0 - pos["h1"] == pytest.approx(a.gaps["h1"])


@pytest.mark.sumo
@pytest.mark.parametrize("name", CONFIGS)
def test_plain_sumo_runs_each_config(name: str) -> None:
    res = subprocess.run(
        [sumo_binary(), "-c", str(SCENARIOS / f"{name}.sumocfg"), "--end", "5"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert res.returncode == 0, res.stderr
