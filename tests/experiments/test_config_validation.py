"""Every bad config or CLI value is an error naming the file and field, exit 2, before any run."""

from __future__ import annotations

from pathlib import Path

import pytest
from cosim_helpers import SCENARIOS

from qlk_cosim.cli import main
from qlk_cosim.experiments.sweep_config import load_sweep

ONE = str(SCENARIOS / "one_vehicle.sumocfg")
SWEEP = f"scenarios: [{ONE}]\nseeds: [0]\nbudget: {{rollouts: 10}}\n"
BELIEF = f"scenarios: [{ONE}]\nbudgets: [{{rollouts: 10}}]\nruns_per_combination: 1\n"


def _write(tmp_path: Path, body: str | bytes):
    path = tmp_path / "cfg.yaml"
    head = f"out: {tmp_path / 'out'}\n".encode()
    path.write_bytes(head + (body if isinstance(body, bytes) else body.encode()))
    return path


def _qlk(kwargs: str) -> str:
    return f"planners: [{{name: qlk, kwargs: {kwargs}}}]\n"


SWEEP_CASES = [
    (_qlk("{horizn: 6}"), "planners[0].kwargs.horizn: not an option of qlk (options: backup,"),
    (_qlk("{gap_filter: maybe}"), "planners[0].kwargs: PlannerConfig: invalid field(s) gap_filter"),
    (_qlk("{backup: median}"), "planners[0].kwargs: MctsConfig: invalid field(s) backup"),
    (_qlk("{horizon: six}"), "planners[0].kwargs.horizon: must be an integer, got 'six'"),
    (_qlk("{gamma: .nan}"), "planners[0].kwargs.gamma: must be a finite number"),
    (_qlk("{horizon: 0}"), "planners[0].kwargs: MctsConfig: invalid field(s) horizon"),
    (_qlk("{lambdas: [1, -2]}"), "planners[0].kwargs.lambdas: must be > 0"),
    (
        "planners: [{name: cv-mpc, kwargs: {horizon: 1}}]\n",
        "planners[0].kwargs: MpcConfig: need horizon >= 2",
    ),
    (
        "planners: [qlk, scripted]\nbudgeted_planners: [qlk, qlkk]\n",
        "budgeted_planners[1]: 'qlkk' is not a planner of this sweep",
    ),
    (
        "planners: [qlk, scripted]\nbudgeted_planners: [scripted]\n",
        "budgeted_planners[0]: planner 'scripted' takes no budget",
    ),
    ("planners: [scripted]\nseeds: [2147483648]\n", "seeds: must be a list of 1..100000 integers"),
    ("planners: [scripted]\nseeds: {count: 1000000000000}\n", "seeds.count: must be an integer <="),
    (
        "planners: [scripted]\nseeds: {first: 2147483647, count: 2}\n",
        "seeds.count: must be an integer <= 1, got 2",
    ),
    ("planners: [scripted]\nmax_time: .inf\n", "max_time: must be a number"),
    (_qlk("{horizon: &h 4, c_uct: *h}"), "line 5, column 55: aliases (*h) are not allowed"),
    ("planners: [scripted]\nplanners: [qlk]\n", "line 6, column 1: duplicate key 'planners'"),
    ("planners: [scripted]\nx: " + "[" * 500 + "]" * 500 + "\n", "line 6, column 23: nested"),
]


@pytest.mark.parametrize(("body", "message"), SWEEP_CASES)
def test_bad_sweep_value_exits_2_naming_file_and_field(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], body, message
) -> None:
    base = SWEEP.replace("seeds: [0]\n", "") if "seeds" in body else SWEEP
    cfg = _write(tmp_path, base + body)
    assert main(["sweep", str(cfg), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert f"{cfg}: {message}" in err, err
    assert not (tmp_path / "out").exists()


def test_yaml_alias_is_refused_without_expanding_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bomb = "".join(f"   l{i}: &l{i} [*l{i - 1}, *l{i - 1}, *l{i - 1}]\n" for i in range(1, 40))
    body = SWEEP + "planners:\n- name: qlk\n  kwargs:\n   l0: &l0 x\n" + bomb
    cfg = _write(tmp_path, body)
    assert main(["sweep", str(cfg)]) == 2
    assert "aliases (*l0) are not allowed" in capsys.readouterr().err


def test_invalid_utf8_names_the_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    cfg = _write(tmp_path, SWEEP.encode() + b"# caf\xe9\nplanners: [scripted]\n")
    assert main(["sweep", str(cfg)]) == 2
    assert f"{cfg}: line 5: not valid UTF-8" in capsys.readouterr().err


@pytest.mark.parametrize(("word", "mode"), [("yes", "yes"), ("no", "no"), ("true", "yes")])
def test_yielding_accepts_yaml_booleans(tmp_path: Path, word, mode) -> None:
    cfg = _write(tmp_path, SWEEP + f"planners: [scripted]\nyielding: {word}\n")
    specs = load_sweep(cfg).specs()
    assert load_sweep(cfg).yielding == mode
    assert {s.yielding for s in specs} == {mode == "yes"}


def test_budgeted_planner_given_by_label_gets_the_budget(tmp_path: Path) -> None:
    body = "planners: [scripted, {name: qlk, label: deep, kwargs: {horizon: 6}}]\n"
    cfg = _write(tmp_path, SWEEP + body + "budgeted_planners: [deep]\n")
    specs = {s.label: s for s in load_sweep(cfg).specs()}
    assert specs["deep"].budget_rollouts == 10 and specs["scripted"].budget_rollouts is None


BELIEF_CASES = [
    ("planners: [cv-mpc]\n", "planners[0]: 'cv-mpc' holds no beliefs"),
    ("planners: [qlk]\nk_max: 3\n", "k_max: 3 exceeds the k_max 2 of planners[0]"),
    (
        "planners: [qlk]\nlambdas: [1, .inf]\n",
        "lambdas: must be a non-empty list of numbers > 0 (finite)",
    ),
    (
        "planners: [qlk]\nlambdas: [.nan]\n",
        "lambdas: must be a non-empty list of numbers > 0 (finite)",
    ),
    ("planners: [qlk]\nfirst_seed: 2147483648\n", "first_seed: must be an integer <= 2147483647"),
]


@pytest.mark.parametrize(("body", "message"), BELIEF_CASES)
def test_bad_belief_value_exits_2_naming_file_and_field(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], body, message
) -> None:
    cfg = _write(tmp_path, BELIEF + body)
    assert main(["belief", str(cfg), "--no-progress"]) == 2
    assert f"{cfg}: {message}" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


RUN = ["run", "--scenario", ONE, "--planner", "scripted", "--csv"]


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--seed", "-1"], "argument --seed: must be in 0..2147483647, got -1"),
        (["--seed", "2147483648"], "argument --seed: must be in 0..2147483647"),
        (["--max-time", "nan"], "--max-time must be a finite number of seconds > 0, got nan"),
        (["--max-time", "inf"], "--max-time must be a finite number of seconds > 0, got inf"),
        (["--gui-delay", "nan"], "--gui-delay must be a finite number of ms >= 0, got nan"),
    ],
)
def test_bad_run_value_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], args, message
) -> None:
    assert main([*RUN, str(tmp_path / "r.csv"), *args]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "r.csv").exists()


def test_gui_without_a_display_fails_fast_pointing_to_xvfb_run(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], tmp_path
) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert main([*RUN, str(tmp_path / "r.csv"), "--gui"]) == 2
    assert "--gui: no display (DISPLAY is not set); run the command under `xvfb-run -a`" in (
        capsys.readouterr().err
    )
