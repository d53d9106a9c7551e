"""Sweeps on real SUMO: end to end, resume without duplicates, failing runs, bad YAML."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest
from cosim_helpers import SCENARIOS, copy_scenario, edit_file

from planner.budget import Budget
from qlk_cosim.cli import main
from qlk_cosim.experiments import sweep as sweep_mod
from qlk_cosim.experiments.sweep import run_specs
from qlk_cosim.experiments.sweep_config import load_belief, load_sweep

ONE = str(SCENARIOS / "one_vehicle.sumocfg")
TWO = str(SCENARIOS / "two_vehicles.sumocfg")


def _yaml(tmp: Path, body: str, name: str = "cfg.yaml") -> Path:
    path = tmp / name
    path.write_text(f"out: {tmp / 'out'}\n" + body)
    return path


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


@pytest.mark.sumo
def test_tiny_sweep_runs_end_to_end_and_report_rebuilds_its_tables(tmp_path: Path) -> None:
    cfg = _yaml(
        tmp_path,
        f"scenarios: [{ONE}]\nplanners: [qlk, scripted]\nbudget: {{rollouts: 200}}\n"
        "seeds: [0, 1]\nmax_time: 20\nworkers: 2\n",
    )
    assert main(["sweep", str(cfg), "--no-progress"]) == 0
    out = tmp_path / "out"
    rows = _rows(out / "runs.csv")
    assert len(rows) == 4 and {r["status"] for r in rows} == {"ok"}
    assert {(r["planner"], r["seed"], r["yielding"]) for r in rows} == {
        (p, s, y) for p in ("qlk", "scripted") for s, y in (("0", "True"), ("1", "False"))
    }
    qlk = [r for r in rows if r["planner"] == "qlk"]
    assert all(r["budget_rollouts"] == "200" and float(r["mean_rollouts"]) == 200 for r in qlk)
    assert all(r["budget_rollouts"] == "" for r in rows if r["planner"] == "scripted")
    table = (out / "table2.md").read_text()
    assert "| 1 other vehicle | time to merge (s) |" in table and "collision rate" in table
    assert (out / "table2.png").stat().st_size > 0
    again = tmp_path / "again"
    assert main(["report", str(out / "runs.csv"), "--out", str(again)]) == 0
    for name in ("table2.csv", "table2.md"):
        assert (again / name).read_text() == (out / name).read_text()


@pytest.mark.sumo
def test_interrupted_sweep_keeps_rows_and_resume_adds_no_duplicates(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    cfg = _yaml(tmp_path, f"scenarios: [{ONE}]\nplanners: [scripted]\nseeds: [0, 1, 2, 3]\n")
    specs = load_sweep(cfg).specs()
    runs = tmp_path / "out" / "runs.csv"
    real_wait = sweep_mod.wait
    calls: list[int] = []

    def wait_then_interrupt(*args, **kw):
        if calls:
            raise KeyboardInterrupt
        calls.append(1)
        return real_wait(*args, **kw)

    monkeypatch.setattr(sweep_mod, "wait", wait_then_interrupt)
    first = run_specs(specs, runs, workers=1, progress=False)
    assert first.interrupted and 1 <= first.done < 4
    assert len(_rows(runs)) == first.done
    monkeypatch.setattr(sweep_mod, "wait", real_wait)
    second = run_specs(specs, runs, workers=2, progress=False)
    assert (second.skipped, second.done) == (first.done, 4 - first.done)
    assert run_specs(specs, runs, workers=2, progress=False).done == 0
    ids = [r["run_id"] for r in _rows(runs)]
    assert len(ids) == len(set(ids)) == 4
    assert set(ids) == {s.run_id for s in specs}


def _never_inserted_scenario(tmp_path: Path) -> Path:
    """A copy of one_vehicle whose human departs where the (held) ego stands: SUMO never
    inserts it, so every run of it fails (a late depart is refused when it loads)."""
    bad_dir = tmp_path / "bad"
    bad_dir.mkdir()
    bad = copy_scenario(bad_dir, "one_vehicle")
    rou = bad_dir / "one.rou.xml"
    edit_file(
        rou,
        'id="h0" type="human_type" route="r" depart="0" departLane="1" departPos="92.00"',
        'id="h0" type="human_type" route="r" depart="0" departLane="0" departPos="100.00"',
    )
    return bad


@pytest.mark.sumo
def test_failing_run_is_recorded_and_the_others_complete(tmp_path: Path) -> None:
    bad = _never_inserted_scenario(tmp_path)
    cfg = _yaml(tmp_path, f"scenarios: [{bad}, {ONE}]\nplanners: [scripted]\nseeds: [0]\n")
    assert main(["sweep", str(cfg), "--no-progress"]) == 0
    rows = {r["scenario_file"]: r for r in _rows(tmp_path / "out" / "runs.csv")}
    assert rows[str(bad)]["status"] == "error"
    assert "InsertionError: one_vehicle.sumocfg: SUMO did not insert h0" in rows[str(bad)]["error"]
    assert rows[ONE]["status"] == "ok" and rows[ONE]["outcome"] == "merge"
    assert float(rows[ONE]["time_to_merge"]) > 0 and rows[ONE]["collision"] == "False"
    assert "scripted: 1 (+1 failed)" in (tmp_path / "out" / "table2.md").read_text()


GOOD = f"scenarios: [{ONE}]\nplanners: [scripted]\nseeds: [0]\n"


@pytest.mark.parametrize(
    ("body", "field"),
    [
        (GOOD + "budget: {rollouts: 0}\n", "budget.rollouts: must be an integer >= 1"),
        (GOOD + "budget: {seconds: 1, rollouts: 5}\n", "budget: give exactly one of"),
        (GOOD.replace("[scripted]", "[scripted, nope]"), "planners[1]: unknown planner 'nope'"),
        (GOOD + "yielding: maybe\n", "yielding: must be one of"),
        (GOOD.replace("[0]", "{first: 0, count: 0}"), "seeds.count: must be an integer >= 1"),
        (GOOD + "max_time: -3\n", "max_time: must be > 0"),
        (GOOD + "wrokers: 2\n", "wrokers: unknown field"),
        (GOOD.replace(ONE, "nowhere.sumocfg"), "scenarios[0]: "),
        ("planners: [scripted]\nseeds: [0]\n", "scenarios: missing"),
    ],
)
def test_bad_yaml_value_exits_2_naming_file_and_field(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], body, field
) -> None:
    cfg = _yaml(tmp_path, body)
    assert main(["sweep", str(cfg)]) == 2
    err = capsys.readouterr().err
    assert f"{cfg}: {field}" in err
    if "nowhere" in body:
        assert "nowhere.sumocfg: file not found" in err
    assert not (tmp_path / "out").exists()


def test_bad_belief_yaml_names_file_and_field(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    cfg = _yaml(
        tmp_path,
        f"scenarios: [{ONE}]\nplanners: [qlk]\nbudgets: [{{rollouts: 10}}]\n"
        "runs_per_combination: 1\nlambdas: [1, -3]\n",
    )
    assert main(["belief", str(cfg)]) == 2
    assert f"{cfg}: lambdas: must be a non-empty list of numbers > 0" in capsys.readouterr().err


def test_belief_specs_cover_every_k_combination_with_seeded_lambdas(tmp_path: Path) -> None:
    cfg = _yaml(
        tmp_path,
        f"scenarios: [{ONE}, {TWO}]\nplanners: [qlk, qlk-noig]\n"
        "budgets: [{rollouts: 10}, {rollouts: 20}]\nruns_per_combination: 3\n",
    )
    specs = load_belief(cfg).specs()
    assert len(specs) == (2 + 4) * 3 * 2 * 2
    assert {s.human_k for s in specs if s.n_humans == 2} == {(1, 1), (1, 2), (2, 1), (2, 2)}
    assert all(lam in (1.0, 3.0, 5.0) for s in specs for lam in s.human_lambda)
    same = {(s.human_k, s.seed): s.human_lambda for s in specs}
    assert all(same[(s.human_k, s.seed)] == s.human_lambda for s in specs)
    assert len({s.run_id for s in specs}) == len(specs)


@pytest.mark.sumo
def test_belief_run_observes_qlk_humans_and_writes_table1(tmp_path: Path) -> None:
    cfg = _yaml(
        tmp_path,
        # The ego waits for the one human to pass and merges behind it, so beliefs move
        # only if every period counts (observe_all: these humans are ql-k agents).
        f"scenarios: [{ONE}]\nplanners: [{{name: qlk, kwargs: {{observe_all: true}}}}]\n"
        "budgets: [{rollouts: 300}]\nruns_per_combination: 2\nworkers: 2\n",
    )
    assert main(["belief", str(cfg), "--no-progress"]) == 0
    rows = _rows(tmp_path / "out" / "runs_belief.csv")
    assert len(rows) == 4 and {r["status"] for r in rows} == {"ok"}
    assert {r["human_k"] for r in rows} == {"1", "2"}
    assert all(int(r["n_observed"]) >= 1 for r in rows)  # h0 was in the window
    assert any(abs(float(r["p_true_k"]) - 0.5) > 1e-3 for r in rows)  # beliefs moved
    text = (tmp_path / "out" / "table1.md").read_text()
    assert "| One | " in text and "at the end of the episode" in text


@pytest.mark.sumo
def test_belief_row_counts_the_decisions_each_human_was_an_opponent() -> None:
    from qlk_cosim.experiments.runs import RunSpec, execute

    spec = RunSpec(
        kind="belief",
        scenario_file=str(SCENARIOS / "two_opponents.sumocfg"),
        n_humans=2,
        label="qlk",
        registry_name="qlk",
        planner_kwargs=(("observe_all", True),),
        seed=1000,
        yielding=False,
        budget=Budget(rollouts=300),
        max_time=20.0,
        human_k=(1, 2),
        human_lambda=(3.0, 3.0),
    )
    row = execute(spec)
    assert row["status"] == "ok", row["error"]
    # One human ahead and one behind the ego: the opponent rule takes both, from the start.
    counts = [int(n) for n in row["n_opponent"].split(";")]
    assert all(2 <= n <= int(row["decisions"]) for n in counts), counts


@pytest.mark.sumo
@pytest.mark.slow
def test_worker_crash_is_recorded_and_the_sweep_goes_on(tmp_path: Path) -> None:
    from sweep_helpers import crash_on_seed_one

    cfg = load_sweep(
        _yaml(tmp_path, f"scenarios: [{ONE}]\nplanners: [scripted]\nseeds: [0, 1, 2, 3]\n")
    )
    runs = tmp_path / "out" / "runs.csv"
    outcome = run_specs(cfg.specs(), runs, 2, progress=False, runner=crash_on_seed_one)
    rows = {int(r["seed"]): r for r in _rows(runs)}
    assert sorted(rows) == [0, 1, 2, 3]
    assert rows[1]["status"] == "error" and rows[1]["error"] == sweep_mod.CRASH_MESSAGE
    assert all(rows[s]["status"] == "ok" for s in (0, 2, 3))
    assert (outcome.done, outcome.errors, outcome.crashed) == (4, 1, 1)


@pytest.mark.sumo
@pytest.mark.slow
def test_resume_skips_error_rows_unless_retry_errors_is_given(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = _never_inserted_scenario(tmp_path)
    cfg = _yaml(tmp_path, f"scenarios: [{bad}, {ONE}]\nplanners: [scripted]\nseeds: [0]\n")
    runs = tmp_path / "out" / "runs.csv"
    assert main(["sweep", str(cfg), "--no-progress"]) == 0
    assert [r["status"] for r in _rows(runs)].count("error") == 1
    capsys.readouterr()
    assert main(["sweep", str(cfg), "--no-progress"]) == 0
    assert "2 runs: 2 already done, 0 run now" in capsys.readouterr().err
    assert len(_rows(runs)) == 2
    assert main(["sweep", str(cfg), "--no-progress", "--retry-errors"]) == 0
    err = capsys.readouterr().err
    assert "2 runs: 1 already done, 1 run now (1 errors" in err
    assert "1 error rows run again (kept in" in err and "runs.csv.retried-1" in err
    rows = _rows(runs)  # one row per run; the first error row kept aside
    assert len(rows) == 2 and [r["scenario_file"] for r in rows].count(str(bad)) == 1
    assert len(_rows(runs.with_name("runs.csv.retried-1"))) == 1


@pytest.mark.sumo
def test_belief_row_reports_the_probability_of_each_humans_true_level(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    from qlk_cosim.experiments.runs import execute
    from qlk_cosim.sim import qlk_humans

    # The planner's final belief is fixed here (P(k=1) = 0.9), so the row must read
    # P(true k) = 0.9 for a level-1 human and 0.1 for a level-2 one.
    monkeypatch.setattr(
        qlk_humans.BeliefRecorder, "final_belief", lambda self, vid: {1: 0.9, 2: 0.1}
    )
    cfg = _yaml(
        tmp_path,
        f"scenarios: [{ONE}]\nplanners: [qlk]\nbudgets: [{{rollouts: 20}}]\n"
        "runs_per_combination: 1\nmax_time: 3\n",
    )
    rows = {spec.human_k: execute(spec) for spec in load_belief(cfg).specs()}
    assert set(rows) == {(1,), (2,)}
    assert all(r["status"] == "ok" for r in rows.values()), rows
    assert (rows[(1,)]["p_true_k"], rows[(1,)]["accurate"]) == ("0.900000", "1")
    assert (rows[(2,)]["p_true_k"], rows[(2,)]["accurate"]) == ("0.100000", "0")


def test_interaction_config_runs_table2s_planners_and_budgets_on_the_new_scenarios(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    root = SCENARIOS.parent
    monkeypatch.chdir(root)  # config paths are relative to the repository root
    inter = load_sweep(root / "configs" / "interaction.yaml")
    table2 = load_sweep(root / "configs" / "table2.yaml")
    assert inter.scenarios == (
        "sumo_scenarios/platoon_beside.sumocfg",
        "sumo_scenarios/dense_stream.sumocfg",
        "sumo_scenarios/narrow_bend.sumocfg",
    )
    for field in ("planners", "budgets", "budgeted", "yielding", "max_time"):
        assert getattr(inter, field) == getattr(table2, field), field
    assert inter.seeds == tuple(range(50))
    assert inter.runs_path == Path("results/interaction/runs.csv")
    assert table2.runs_path == Path("results/table2/runs.csv")
    specs = inter.specs()
    assert len(specs) == 3 * 7 * 50 == len({s.run_id for s in specs})
    assert {s.yielding for s in specs if s.seed % 2 == 0} == {True}


def test_fault_config_has_fifty_runs_per_planner_with_the_safety_ablation(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    root = SCENARIOS.parent
    monkeypatch.chdir(root)
    cfg = load_sweep(root / "configs" / "faults.yaml")
    specs = cfg.specs()
    per = {p: sum(s.label == p for s in specs) for p in {s.label for s in specs}}
    assert set(per.values()) == {50} and "qlk-nosafety" in per
    off = next(s for s in specs if s.label == "qlk-nosafety")
    assert dict(off.planner_kwargs) == {"safety": False} and off.budget_rollouts == 86000


def _tuning_specs(monkeypatch: pytest.MonkeyPatch, name: str, runs: int) -> list:
    """The specs of configs/``name``, checked: ``runs`` distinct runs on tuning seeds."""
    root = SCENARIOS.parent
    monkeypatch.chdir(root)
    cfg = load_sweep(root / "configs" / name)
    specs = cfg.specs()
    assert len(specs) == runs == len({s.run_id for s in specs})
    assert min(cfg.seeds) >= 1000  # disjoint from every reported protocol's seeds
    return specs


def test_phi_tuning_config_sweeps_phi_on_tuning_seeds_only(monkeypatch: pytest.MonkeyPatch) -> None:
    from planner.mcts import PHI_MAX

    specs = _tuning_specs(monkeypatch, "phi_tuning.yaml", 4 * 5 * 20)
    phis = {dict(s.planner_kwargs).get("phi") for s in specs if s.label != "qlk-noig"}
    assert phis == {1.0, 2.0, 5.0, 10.0} and max(phis) <= PHI_MAX
    assert any(s.label == "qlk-noig" for s in specs)


def test_delta_tuning_config_sweeps_delta_on_tuning_seeds_only(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    specs = _tuning_specs(monkeypatch, "delta_tuning.yaml", 4 * 5 * 20)
    kws = {dict(s.planner_kwargs).get("delta", "-") for s in specs if s.label != "qlk-nosafety"}
    assert kws == {None, 0.05, 0.01, 0.002}
    assert {s.budget_rollouts for s in specs} == {86000}


def test_gate_phi_tuning_config_sweeps_phi_with_the_gate_on_tuning_seeds_only(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    specs = _tuning_specs(monkeypatch, "gate_phi_tuning.yaml", 4 * 2 * 20)
    assert {dict(s.planner_kwargs)["phi"] for s in specs} == {5.0, 10.0}
    assert all("gate_in_tree" not in dict(s.planner_kwargs) for s in specs)  # the default: on


def test_safety_parts_config_switches_one_part_per_column_on_tuning_seeds_only(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    specs = _tuning_specs(monkeypatch, "safety_parts.yaml", 3 * 4 * 20)
    kws = {s.label: dict(s.planner_kwargs) for s in specs}
    assert kws == {
        "qlk": {},
        "qlk-margin0": {"collision_margin": 0.0},
        "qlk-nodelta": {"delta": None},
        "qlk-nosafety": {"safety": False},
    }
