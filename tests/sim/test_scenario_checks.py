"""Scenario values and positions are checked at load: clear errors naming file and field."""

from __future__ import annotations

import re

import pytest
from cosim_helpers import copy_scenario

from qlk_cosim.cli import main
from qlk_cosim.sim.scenario import ScenarioError, load_scenario


def _edit(tmp_path, pattern: str, repl: str):
    cfg = copy_scenario(tmp_path, "one_vehicle")
    rou = tmp_path / "one.rou.xml"
    text, n = re.subn(pattern, repl, rou.read_text())
    assert n >= 1
    rou.write_text(text)
    return cfg


def _ego(attr: str, value: str) -> tuple[str, str]:
    return rf'(<vehicle id="ego"[^>]*?){attr}="[^"]*"', rf'\g<1>{attr}="{value}"'


def _h0(attr: str, value: str) -> tuple[str, str]:
    return rf'(<vehicle id="h0"[^>]*?){attr}="[^"]*"', rf'\g<1>{attr}="{value}"'


CASES = [
    (
        (r'key="qlk.targetSpeedMax" value="6.0"', 'key="qlk.targetSpeedMax" value="inf"'),
        "one.rou.xml: h0 qlk.targetSpeedMax: not a finite number: 'inf'",
    ),
    (
        (r'key="qlk.gapMax" value="10.0"', 'key="qlk.gapMax" value="nan"'),
        "one.rou.xml: h0 qlk.gapMax: not a finite number: 'nan'",
    ),
    (_h0("departSpeed", "inf"), "one.rou.xml: vehicle h0 departSpeed: 'inf' is not a finite"),
    (_ego("departSpeed", "-2"), "one.rou.xml: vehicle ego departSpeed: -2 m/s is negative"),
    (
        _ego("departPos", "500"),
        "vehicle ego departPos: 500 m is outside its lane road_0 (0..420 m)",
    ),
    (
        _h0("departPos", "1000"),
        "vehicle h0 departPos: 1000 m is outside its lane road_1 (0..420 m)",
    ),
    (_ego("departPos", "-10"), "vehicle ego departPos: -10 m is outside its lane road_0"),
    (_ego("departPos", "random"), "vehicle ego departPos: 'random' is not a finite number"),
    (
        (r'departPos="205.00"', 'departPos="50.00"'),
        "vehicle stopped departPos: 50 m is not ahead of the ego (ego at 100 m along its route)",
    ),
    (
        (r'key="qlk.targetSpeedMax" value="6.0"', 'key="qlk.targetSpeedMax" value="600"'),
        "one.rou.xml: vType human_type param qlk.targetSpeedMax: 600 m/s is above vType "
        "human_type's maxSpeed 13.89 m/s",
    ),
    (
        (
            r'(<vehicle id="h0"[^>]*?)/>',
            r'\g<1>><param key="qlk.targetSpeedMax" value="14"/></vehicle>',
        ),
        "one.rou.xml: vehicle h0 (vType human_type) param qlk.targetSpeedMax: 14 m/s is above "
        "vType human_type's maxSpeed 13.89 m/s",
    ),
]


@pytest.mark.parametrize(("edit", "message"), CASES)
def test_bad_scenario_value_is_an_error_naming_file_and_field(tmp_path, edit, message) -> None:
    cfg = _edit(tmp_path, *edit)
    with pytest.raises(ScenarioError, match=re.escape(message)):
        load_scenario(cfg)


def test_run_on_a_scenario_with_the_ego_off_the_road_exits_2(tmp_path, capsys) -> None:
    cfg = _edit(tmp_path, *_ego("departPos", "500"))
    csv = tmp_path / "runs.csv"
    assert main(["run", "--scenario", str(cfg), "--planner", "scripted", "--csv", str(csv)]) == 2
    assert "vehicle ego departPos: 500 m is outside its lane road_0" in capsys.readouterr().err
    assert not csv.exists()


def test_target_speed_max_equal_to_the_vtypes_max_speed_loads(tmp_path) -> None:
    cfg = _edit(
        tmp_path, r'key="qlk.targetSpeedMax" value="6.0"', 'key="qlk.targetSpeedMax" value="13.89"'
    )
    assert load_scenario(cfg).humans[0].target_speed_max == 13.89


def test_run_on_a_scenario_with_a_target_speed_above_max_speed_exits_2(tmp_path, capsys) -> None:
    cfg = _edit(
        tmp_path, r'key="qlk.targetSpeedMax" value="6.0"', 'key="qlk.targetSpeedMax" value="600"'
    )
    csv = tmp_path / "runs.csv"
    assert main(["run", "--scenario", str(cfg), "--planner", "scripted", "--csv", str(csv)]) == 2
    assert "vType human_type param qlk.targetSpeedMax: 600 m/s" in capsys.readouterr().err
    assert not csv.exists()
