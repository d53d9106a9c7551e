"""A run loads its scenario file once; a config loads each scenario file once while
validating and hands the loaded Scenario to its run specs (in this process)."""

from __future__ import annotations

import pickle
import sys
from collections import Counter
from pathlib import Path

import pytest
from cosim_helpers import SCENARIOS
from golden_cases import VOLATILE_COLUMNS

from qlk_cosim.experiments.runs import RunSpec, execute
from qlk_cosim.experiments.sweep_config import load_belief, load_sweep
from qlk_cosim.sim import scenario as scenario_module


@pytest.fixture
def loads(monkeypatch: pytest.MonkeyPatch) -> Counter[Path]:
    """Counts the calls of the real ``load_scenario`` by resolved path, wherever a module
    bound the name (``from qlk_cosim.sim.scenario import load_scenario``) or looks it up
    at call time."""
    real = scenario_module.load_scenario
    counts: Counter[Path] = Counter()

    def counted(sumocfg):
        counts[Path(sumocfg).resolve()] += 1
        return real(sumocfg)

    for module in list(sys.modules.values()):
        if getattr(module, "load_scenario", None) is real:
            monkeypatch.setattr(module, "load_scenario", counted)
    return counts


def _spec(scenario_file: str, **kw) -> RunSpec:
    return RunSpec(
        kind="lane-change",
        scenario_file=scenario_file,
        n_humans=1,
        label="scripted",
        registry_name="scripted",
        planner_kwargs=(),
        seed=0,
        yielding=True,
        budget=None,
        max_time=10.0,
        **kw,
    )


@pytest.mark.sumo
def test_a_run_loads_its_scenario_file_once_and_a_carried_scenario_not_at_all(loads) -> None:
    path = SCENARIOS / "one_vehicle.sumocfg"
    row = execute(_spec(str(path)))
    assert row["status"] == "ok", row["error"]
    assert row["inputs"].count(":") == 3  # the .sumocfg, net and route files digested
    assert loads == Counter({path.resolve(): 1})
    spec = _spec(str(path), scenario=scenario_module.load_scenario(path))
    loads.clear()
    carried = execute(spec)
    assert not loads
    same = set(row) - VOLATILE_COLUMNS
    assert {c: carried[c] for c in same} == {c: row[c] for c in same}
    assert carried["inputs"] == row["inputs"]


def test_a_spec_that_does_not_load_fails_with_one_load(loads, tmp_path: Path) -> None:
    path = tmp_path / "nothere.sumocfg"
    row = execute(_spec(str(path)))
    assert row["status"] == "error"
    assert row["error"].startswith("ScenarioError: ")
    assert row["inputs"] == "nothere.sumocfg:missing"
    assert loads == Counter({path.resolve(): 1})


def _config(tmp_path: Path, body: str) -> Path:
    path = tmp_path / "cfg.yaml"
    path.write_text(f"out: {tmp_path / 'out'}\n{body}")
    return path


def test_validating_a_sweep_loads_each_scenario_file_once(
    loads, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(SCENARIOS.parent)
    names = ("one_vehicle", "two_vehicles", "six_vehicles")
    listed = [f"sumo_scenarios/{n}.sumocfg" for n in names]
    listed.append(f"./sumo_scenarios/../sumo_scenarios/{names[0]}.sumocfg")  # one file again
    body = (
        f"scenarios: [{', '.join(listed)}]\nplanners: [scripted, keep-lane]\n"
        "seeds: [0, 1, 2]\nyielding: both\n"
    )
    specs = load_sweep(_config(tmp_path, body)).specs()
    assert loads == Counter({(SCENARIOS / f"{n}.sumocfg").resolve(): 1 for n in names})
    assert len(specs) == 4 * 2 * 3 * 2
    assert all(s.scenario is not None for s in specs)
    assert {s.n_humans for s in specs} == {1, 2, 6}


def test_validating_a_belief_study_loads_each_scenario_file_once(loads, tmp_path: Path) -> None:
    files = [SCENARIOS / "one_vehicle.sumocfg", SCENARIOS / "two_vehicles.sumocfg"]
    body = (
        f"scenarios: [{', '.join(map(str, files))}]\nplanners: [qlk]\n"
        "budgets: [{rollouts: 10}]\nruns_per_combination: 2\n"
    )
    specs = load_belief(_config(tmp_path, body)).specs()
    assert loads == Counter({f.resolve(): 1 for f in files})
    assert len(specs) == 2 * 2 + 4 * 2  # k combinations (2 and 4) x runs
    assert all(s.scenario is not None for s in specs)


def test_a_pickled_spec_leaves_its_scenario_for_the_worker_to_load(loads, tmp_path: Path) -> None:
    # A worker (maybe on another machine) loads the file in its own working directory.
    body = f"scenarios: [{SCENARIOS / 'two_vehicles.sumocfg'}]\nplanners: [scripted]\nseeds: [0]\n"
    (spec,) = load_sweep(_config(tmp_path, body)).specs()
    assert spec.scenario is not None
    back = pickle.loads(pickle.dumps(spec))
    assert back == spec and back.run_id == spec.run_id
    assert back.scenario is None and spec.scenario is not None
    assert back.resolve_scenario() == spec.scenario
    assert sum(loads.values()) == 2  # at validation, then by the "worker"


def test_the_scenario_a_spec_carries_is_not_part_of_its_id() -> None:
    path = str(SCENARIOS / "one_vehicle.sumocfg")
    loaded = _spec(path, scenario=scenario_module.load_scenario(path))
    assert loaded == _spec(path) and loaded.run_id == _spec(path).run_id
    assert hash(loaded) == hash(_spec(path))
