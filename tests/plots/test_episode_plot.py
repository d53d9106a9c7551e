"""The picture of an episode: from the trace alone, for run --plot, plot, and sweeps."""

from __future__ import annotations

import csv
from pathlib import Path

import matplotlib.image as mpimg
import pytest
from cosim_helpers import SCENARIOS, Scripted, copy_scenario
from matplotlib.patches import Rectangle

from planner.budget import Budget
from planner.grid import EgoAction
from qlk_cosim.cli import main
from qlk_cosim.experiments.runs import RunSpec
from qlk_cosim.experiments.sweep_pictures import first_per_cell
from qlk_cosim.plots.episode import plot_episode, read_trace, trace_from_rows
from qlk_cosim.sim.episode import EpisodeConfig, run
from qlk_cosim.sim.metrics import MetricsConfig

ONE = str(SCENARIOS / "one_vehicle.sumocfg")
TWO = str(SCENARIOS / "two_vehicles.sumocfg")
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
TIMING = ("wall_time", "sumo_time", "mean_planner_time", "finished_at")


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def _marker(fig, gid: str):
    found = [a for a in fig.axes[0].lines if a.get_gid() == gid]
    assert len(found) == 1, f"one {gid} marker expected, got {len(found)}"
    return found[0]


def _assert_png(path: Path) -> None:
    assert path.read_bytes()[:8] == PNG_MAGIC
    h, w = mpimg.imread(path).shape[:2]
    assert 600 <= w <= 2400 and 600 <= h <= 2400


@pytest.mark.sumo
def test_run_plot_writes_a_png_whose_merge_marker_is_the_traces_merge_time(tmp_path: Path) -> None:
    trace, png = tmp_path / "t.csv", tmp_path / "t.png"
    args = ["run", "--scenario", TWO, "--planner", "scripted", "--seed", "0"]
    args += ["--csv", str(tmp_path / "runs.csv"), "--trace", str(trace), "--plot", str(png)]
    assert main(args) == 0
    _assert_png(png)
    tr = read_trace(trace)
    row = _rows(tmp_path / "runs.csv")[0]
    assert tr.meta["outcome"] == row["outcome"] == "merge"
    ttm = float(row["time_to_merge"])
    assert tr.time_to_merge == pytest.approx(ttm, abs=1e-9)
    steps = tr.steps
    merged = (steps["ego_lat"] - tr.meta["target_lat"]).abs() <= tr.meta["merge_tol"]
    first = steps["time"][merged].iloc[0] - tr.meta["start_time"]
    assert first == pytest.approx(ttm, abs=1e-6)  # the constants agree with the steps
    fig = plot_episode(trace)
    x = _marker(fig, "merge").get_xdata()
    assert list(x) == pytest.approx([ttm], abs=1e-9)
    ego = _marker(fig, "ego")  # the ego's line ends at the merge, on the marker
    assert ego.get_xdata()[-1] == pytest.approx(ttm, abs=1e-6)
    assert _marker(fig, "merge").get_ydata()[0] == pytest.approx(ego.get_ydata()[-1])
    assert "two_vehicles" in fig.get_suptitle() and "scripted" in fig.get_suptitle()


@pytest.mark.sumo
def test_merge_window_drawn_is_the_one_the_run_used(tmp_path: Path) -> None:
    cfg = copy_scenario(tmp_path, "one_vehicle", drop="h0")
    ecfg = EpisodeConfig(metrics=MetricsConfig(merge_tol=0.3), trace=True)
    result = run(cfg, Scripted(EgoAction.LANE_CHANGE), "lc", 0, ecfg)
    assert result.episode.outcome == "merge"
    fig = plot_episode(trace_from_rows(result.trace_rows()))
    (band,) = [p for p in fig.axes[1].patches if p.get_gid() == "merge_window"]
    assert isinstance(band, Rectangle)
    centre = 3.5  # the one_vehicle road's lane width: the target-lane centre
    assert band.get_y() == pytest.approx(centre - 0.3)
    assert band.get_y() + band.get_height() == pytest.approx(centre + 0.3)
    x = _marker(fig, "merge").get_xdata()[0]
    assert x == pytest.approx(result.episode.time_to_merge)


@pytest.mark.sumo
@pytest.mark.parametrize(
    ("name", "side"), [("three_lane_left", "left"), ("three_lane_right", "right")]
)
def test_the_offset_axis_says_which_side_the_target_lane_is_on(name: str, side: str) -> None:
    result = run(
        SCENARIOS / f"{name}.sumocfg",
        Scripted(EgoAction.LANE_CHANGE),
        "lc",
        0,
        EpisodeConfig(trace=True),
    )
    assert result.episode.outcome == "merge"
    fig = plot_episode(trace_from_rows(result.trace_rows()))
    assert fig.axes[1].get_ylabel().endswith(f"(toward the {side})")


@pytest.mark.sumo
def test_collision_is_marked_at_the_last_step_and_named_in_the_title(tmp_path: Path) -> None:
    cfg = copy_scenario(tmp_path, "one_vehicle", drop="h0")
    ecfg = EpisodeConfig(metrics=MetricsConfig(timeout_distance=-1.0), trace=True, safety=None)
    result = run(cfg, Scripted(EgoAction.KEEP, cruise=8), "crash", 0, ecfg)
    assert result.episode.outcome == "collision"
    tr = trace_from_rows(result.trace_rows())
    fig = plot_episode(tr)
    assert _marker(fig, "collision").get_xdata()[0] == pytest.approx(result.episode.sim_time)
    assert not [a for a in fig.axes[0].lines if a.get_gid() == "merge"]
    assert "collision with stopped (rear-end)" in fig.get_suptitle()


@pytest.mark.sumo
def test_plot_subcommand_draws_a_written_trace_and_rejects_a_bad_one(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    trace = tmp_path / "t.csv"
    args = ["run", "--scenario", ONE, "--planner", "keep-lane", "--seed", "1"]
    assert main([*args, "--csv", str(tmp_path / "r.csv"), "--trace", str(trace)]) == 0
    assert main(["plot", str(trace)]) == 0  # default: next to the trace
    _assert_png(tmp_path / "t.png")
    out = tmp_path / "sub" / "p.png"
    assert main(["plot", str(trace), "-o", str(out)]) == 0
    _assert_png(out)
    assert f"picture: {out}" in capsys.readouterr().out
    fig = plot_episode(trace)
    assert _marker(fig, "timeout").get_xdata()[0] == pytest.approx(read_trace(trace).end_time)

    bad = tmp_path / "bad.csv"
    text = trace.read_text().splitlines()
    header = text[0].split(",")
    col = header.index("outcome")
    bad.write_text(
        "\n".join(",".join(c for i, c in enumerate(r.split(",")) if i != col) for r in text)
    )
    assert main(["plot", str(bad)]) == 2
    assert f"{bad}: column 'outcome' missing" in capsys.readouterr().err
    assert main(["plot", str(tmp_path / "none.csv")]) == 2
    assert "none.csv: file not found" in capsys.readouterr().err
    assert main(["plot", str(trace), "-o", str(tmp_path / "p.xyz")]) == 2
    assert "unknown image format 'xyz'" in capsys.readouterr().err


@pytest.mark.sumo
def test_same_seed_and_rollout_budget_give_identical_row_and_trace(tmp_path: Path) -> None:
    def once(tag: str) -> tuple[dict[str, str], list[dict[str, str]]]:
        trace, runs = tmp_path / f"{tag}.csv", tmp_path / f"runs_{tag}.csv"
        # Six humans: h0 and h1 are behind the signalling ego before it crosses and no
        # slower than it, so their beliefs move (on two_vehicles the ego cuts in at once).
        six = str(SCENARIOS / "six_vehicles.sumocfg")
        args = ["run", "--scenario", six, "--planner", "qlk", "--seed", "0", "--rollouts", "300"]
        args += ["--set", "voi='off'"]  # the bonus everywhere: the ego signals, beliefs move
        assert main([*args, "--csv", str(runs), "--trace", str(trace), "--max-time", "20"]) == 0
        (row,) = _rows(runs)
        steps = [{k: v for k, v in r.items() if k != "planner_time"} for r in _rows(trace)]
        return {k: v for k, v in row.items() if k not in TIMING}, steps

    row_a, trace_a = once("a")
    row_b, trace_b = once("b")
    assert row_a == row_b
    assert trace_a == trace_b
    assert float(row_a["mean_rollouts"]) == 300
    assert {r["budget"] for r in trace_a} == {"300 rollouts"}
    # beliefs were traced (MODEL_VERSION 7, seed 0: h1's moves; h0's stays at 0.5)
    ks = ("belief_h0_k1", "belief_h1_k1")
    assert any(r.get(k, "") not in ("", "0.5") for r in trace_a for k in ks)


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--planner", "scripted", "--rollouts", "10"], "--rollouts: planner 'scripted' takes no"),
        (["--planner", "qlk", "--rollouts", "0"], "--rollouts must be >= 1, got 0"),
        (["--planner", "qlk", "--seconds", "-1"], "--seconds must be > 0"),
        (["--planner", "scripted", "--plot", "x.bmpx"], "--plot: x.bmpx: unknown image format"),
    ],
)
def test_bad_budget_or_plot_path_exits_2_before_any_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], extra, message
) -> None:
    runs = tmp_path / "runs.csv"
    assert main(["run", "--scenario", ONE, *extra, "--csv", str(runs)]) == 2
    assert message in capsys.readouterr().err
    assert not runs.exists()


def test_rollouts_and_seconds_are_exclusive() -> None:
    args = ["run", "--scenario", ONE, "--planner", "qlk", "--rollouts", "5", "--seconds", "1"]
    assert main(args) == 2


def _spec(scenario: str, planner: str, seed: int, rollouts: int | None = None) -> RunSpec:
    return RunSpec(
        kind="lane-change",
        scenario_file=scenario,
        n_humans=1,
        label=planner,
        registry_name=planner,
        planner_kwargs=(),
        seed=seed,
        yielding=False,
        budget=None if rollouts is None else Budget(rollouts=rollouts),
        max_time=60.0,
    )


def test_first_per_cell_takes_the_first_n_seeds_of_each_scenario_planner_budget() -> None:
    specs = [
        _spec(sc, pl, seed, b)
        for sc in ("a", "b")
        for pl in ("qlk", "cv-mpc")
        for b in (100, 200)
        for seed in range(4)
    ]
    ids = first_per_cell(specs, 2)
    assert ids == {s.run_id for s in specs if s.seed < 2}
    assert first_per_cell(specs, 0) == frozenset()


@pytest.mark.sumo
def test_sweep_plots_first_n_of_each_cell_and_every_failure_with_rows_unchanged(
    tmp_path: Path,
) -> None:
    body = f"scenarios: [{ONE}]\nplanners: [scripted, keep-lane]\nseeds: [0, 2, 3]\nworkers: 2\n"
    cfg = tmp_path / "cfg.yaml"
    cfg.write_text(f"out: {tmp_path / 'with'}\nplots: 1\n" + body)
    assert main(["sweep", str(cfg), "--no-progress"]) == 0
    rows = _rows(tmp_path / "with" / "runs.csv")
    first = {r["run_id"] for r in rows if r["seed"] == "0"}
    failed = {r["run_id"] for r in rows if r["outcome"] in ("collision", "timeout")}
    assert {r["run_id"] for r in rows if r["planner"] == "keep-lane"} <= failed  # it never merges
    assert {r["outcome"] for r in rows if r["planner"] == "scripted"} == {"merge"}
    plots = tmp_path / "with" / "plots"
    assert {p.stem for p in plots.glob("*.png")} == first | failed
    assert {p.stem for p in plots.glob("*.csv")} == first | failed
    assert len(first | failed) == 4  # scripted seeds 2 and 3 get none
    for p in plots.glob("*.png"):
        _assert_png(p)
    one = next(iter(failed))
    assert read_trace(plots / f"{one}.csv").meta["run_id"] == one

    no = tmp_path / "no"
    assert main(["sweep", str(cfg), "--no-progress", "--plots", "0", "--out", str(no)]) == 0
    assert not (no / "plots").exists()

    def stable(rs: list[dict[str, str]]) -> dict[str, dict[str, str]]:
        return {r["run_id"]: {k: v for k, v in r.items() if k not in TIMING} for r in rs}

    assert stable(_rows(no / "runs.csv")) == stable(rows)


@pytest.mark.parametrize(
    ("value", "message"),
    [("-1", "plots: must be an integer >= 0, got -1"), ("many", "plots: must be an integer")],
)
def test_bad_plots_value_exits_2_naming_file_and_field(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], value, message
) -> None:
    good = f"out: {tmp_path / 'out'}\nscenarios: [{ONE}]\nplanners: [scripted]\nseeds: [0]\n"
    cfg = tmp_path / "cfg.yaml"
    cfg.write_text(good + f"plots: {value}\n")
    assert main(["sweep", str(cfg)]) == 2
    assert f"{cfg}: {message}" in capsys.readouterr().err
    cfg.write_text(good)
    assert main(["sweep", str(cfg), "--plots", "-2"]) == 2
    assert "--plots must be >= 0, got -2" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
