"""No command overwrites finished results: colliding or foreign output paths exit 2 first.

Also: writability is tried by creating (and removing) the file, so /proc and /sys fail
before any episode runs.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from cosim_helpers import SCENARIOS

from qlk_cosim.cli import main

ONE = str(SCENARIOS / "one_vehicle.sumocfg")
RUN = ["run", "--scenario", ONE, "--planner", "scripted", "--max-time", "3"]
RUNS_FILE = b"run_id,status,error\r\nabc,ok,\r\ndef,ok,\r\n"


def _sweep_config(tmp: Path, extra: str = "") -> Path:
    cfg = tmp / "cfg.yaml"
    cfg.write_text(
        f"out: {tmp / 'out'}\nscenarios: [{ONE}]\nplanners: [scripted]\nmax_time: 3\n"
        f"seeds: [0]\nworkers: 1\n{extra}"
    )
    return cfg


def test_run_trace_onto_a_sweeps_runs_file_exits_2_and_keeps_it(tmp_path, capsys) -> None:
    runs = tmp_path / "runs.csv"
    runs.write_bytes(RUNS_FILE)
    code = main([*RUN, "--csv", str(tmp_path / "s.csv"), "--trace", str(runs)])
    assert code == 2
    assert f"--trace: {runs} exists and is a sweep's runs file" in capsys.readouterr().err
    assert runs.read_bytes() == RUNS_FILE
    assert not (tmp_path / "s.csv").exists()


def test_run_trace_equal_to_its_csv_exits_2_and_keeps_the_rows(tmp_path, capsys) -> None:
    rows = tmp_path / "r.csv"
    rows.write_text("scenario,planner,seed,outcome\none_vehicle,scripted,0,merge\n")
    before = rows.read_bytes()
    assert main([*RUN, "--csv", str(rows), "--trace", str(rows)]) == 2
    assert f"--trace: {rows} is also the --csv of this command" in capsys.readouterr().err
    assert rows.read_bytes() == before


def test_run_trace_equal_to_a_new_csv_through_a_symlinked_folder_exits_2(tmp_path) -> None:
    (tmp_path / "d").mkdir()
    (tmp_path / "link").symlink_to(tmp_path / "d")
    out = [str(tmp_path / "d" / "r.csv"), str(tmp_path / "link" / "r.csv")]
    assert main([*RUN, "--csv", out[0], "--trace", out[1]]) == 2
    assert not (tmp_path / "d" / "r.csv").exists()


@pytest.mark.parametrize(
    "rows",
    ["", "scenario,planner,seed,outcome\none_vehicle,scripted,0,merge\n"],
    ids=["empty", "with rows"],
)
def test_run_trace_that_is_a_symlink_to_its_csv_exits_2_and_keeps_the_rows(
    tmp_path, capsys, rows
) -> None:
    # A file is known by what a path resolves to (stat, following links), not by the
    # link itself: an empty csv would otherwise pass every other check.
    csv = tmp_path / "r.csv"
    csv.write_text(rows)
    alias = tmp_path / "alias.csv"
    alias.symlink_to(csv)
    assert main([*RUN, "--csv", str(csv), "--trace", str(alias)]) == 2
    assert f"--trace: {alias} is also the --csv of this command" in capsys.readouterr().err
    assert csv.read_text() == rows and alias.is_symlink()


def test_run_trace_over_a_table_exits_2(tmp_path, capsys) -> None:
    table = tmp_path / "table2.csv"
    table.write_text("scenario,metric,qlk\ntwo,merge,1\n")
    assert main([*RUN, "--csv", str(tmp_path / "r.csv"), "--trace", str(table)]) == 2
    assert f"--trace: {table} exists and is a file of another kind" in capsys.readouterr().err


@pytest.mark.sumo
def test_run_trace_over_an_earlier_trace_is_allowed(tmp_path) -> None:
    trace = tmp_path / "t.csv"
    assert main([*RUN, "--csv", str(tmp_path / "r.csv"), "--trace", str(trace)]) == 0
    assert main([*RUN, "--csv", str(tmp_path / "r.csv"), "--trace", str(trace)]) == 0
    assert trace.read_text().startswith("time,ego_x")


def test_run_csv_onto_a_trace_exits_2_and_keeps_it(tmp_path, capsys) -> None:
    trace = tmp_path / "t.csv"
    trace.write_text("time,ego_x,ego_speed,ego_lat,outcome,planner\n0.1,1,1,0,merge,qlk\n")
    before = trace.read_bytes()
    assert main([*RUN, "--csv", str(trace)]) == 2
    assert f"--csv: {trace} exists and is an episode trace" in capsys.readouterr().err
    assert trace.read_bytes() == before


def test_run_plot_over_a_csv_exits_2(tmp_path, capsys) -> None:
    fake = tmp_path / "p.png"
    fake.write_bytes(RUNS_FILE)
    assert main([*RUN, "--csv", str(tmp_path / "r.csv"), "--plot", str(fake)]) == 2
    assert f"--plot: {fake} exists and is a sweep's runs file" in capsys.readouterr().err
    assert fake.read_bytes() == RUNS_FILE


def test_sweep_whose_runs_file_is_its_table_exits_2_before_any_run(tmp_path, capsys) -> None:
    cfg = _sweep_config(tmp_path, "runs_file: table2.csv\n")
    assert main(["sweep", str(cfg), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert (
        f"table table2.csv: {tmp_path / 'out' / 'table2.csv'} is also the {cfg}: runs_file" in err
    )
    assert not (tmp_path / "out" / "table2.csv").exists()


def test_sweep_runs_file_that_is_a_trace_exits_2(tmp_path, capsys) -> None:
    cfg = _sweep_config(tmp_path)
    (tmp_path / "out").mkdir()
    trace = tmp_path / "out" / "runs.csv"
    trace.write_text("time,ego_x,ego_lat\n0,0,0\n")
    assert main(["sweep", str(cfg), "--no-progress"]) == 2
    assert f"{cfg}: runs_file: {trace} exists and is an episode trace" in capsys.readouterr().err


def test_sweep_table_path_holding_a_runs_file_exits_2(tmp_path, capsys) -> None:
    cfg = _sweep_config(tmp_path)
    (tmp_path / "out").mkdir()
    other = tmp_path / "out" / "table2.csv"
    other.write_bytes(RUNS_FILE)
    assert main(["sweep", str(cfg), "--no-progress"]) == 2
    assert f"{other} exists and is a sweep's runs file" in capsys.readouterr().err
    assert other.read_bytes() == RUNS_FILE


def test_report_of_a_runs_file_named_like_its_table_exits_2(tmp_path, capsys) -> None:
    runs = tmp_path / "table2.csv"
    runs.write_bytes(RUNS_FILE)
    assert main(["report", str(runs)]) == 2
    assert "is also the runs CSV of this command" in capsys.readouterr().err
    assert runs.read_bytes() == RUNS_FILE


def test_sweep_plots_folder_that_is_a_file_exits_2_before_any_run(tmp_path, capsys) -> None:
    cfg = _sweep_config(tmp_path)
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "plots").write_text("x")
    assert main(["sweep", str(cfg), "--no-progress", "--plots", "1"]) == 2
    err = capsys.readouterr().err
    assert f"--plots: the pictures' folder: {tmp_path / 'out' / 'plots'} exists and is not" in err
    assert not (tmp_path / "out" / "runs.csv").exists()


def _first_run_id(cfg: Path) -> str:
    from qlk_cosim.experiments.sweep_config import load_sweep

    return load_sweep(cfg).specs()[0].run_id


@pytest.mark.parametrize("suffix", [".png", ".csv"])
def test_sweep_plots_over_a_users_file_exits_2_naming_folder_and_file(
    tmp_path, capsys, suffix
) -> None:
    cfg = _sweep_config(tmp_path)
    plots = tmp_path / "out" / "plots"
    plots.mkdir(parents=True)
    mine = plots / f"{_first_run_id(cfg)}{suffix}"
    mine.write_bytes(b"my own picture")
    assert main(["sweep", str(cfg), "--no-progress", "--plots", "1"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0
    assert f"--plots: {plots} already holds {mine.name}, which this sweep did not write" in err
    assert mine.read_bytes() == b"my own picture"
    assert not (tmp_path / "out" / "runs.csv").exists()


def test_sweep_plots_over_a_symlink_exits_2_even_to_a_trace_of_that_run(tmp_path, capsys) -> None:
    cfg = _sweep_config(tmp_path)
    plots = tmp_path / "out" / "plots"
    plots.mkdir(parents=True)
    rid = _first_run_id(cfg)
    elsewhere = tmp_path / "kept.csv"
    elsewhere.write_text(f"time,ego_x,ego_lat,run_id\n0,0,0,{rid}\n")
    (plots / f"{rid}.csv").symlink_to(elsewhere)
    assert main(["sweep", str(cfg), "--no-progress", "--plots", "1"]) == 2
    assert f"already holds {rid}.csv, which this sweep did not write" in capsys.readouterr().err
    assert elsewhere.read_text().endswith(f",{rid}\n")


@pytest.mark.sumo
def test_sweep_plots_resume_keeps_its_own_pictures_and_redraws_a_run_cut_off(tmp_path) -> None:
    cfg = _sweep_config(tmp_path)
    runs, plots = tmp_path / "out" / "runs.csv", tmp_path / "out" / "plots"
    assert main(["sweep", str(cfg), "--no-progress", "--plots", "1"]) == 0
    rid = _first_run_id(cfg)
    png = plots / f"{rid}.png"
    drawn, trace = png.stat().st_mtime_ns, (plots / f"{rid}.csv").read_bytes()
    (plots / f"{rid}.csv").unlink()  # the picture alone is kept: its run has a row
    assert main(["sweep", str(cfg), "--no-progress", "--plots", "1"]) == 0  # resume: skipped
    assert png.stat().st_mtime_ns == drawn
    (plots / f"{rid}.csv").write_bytes(trace)
    header = runs.read_text().splitlines()[0]
    runs.write_text(header + "\n")  # the row lost to an interrupt; its trace names the run
    png.write_bytes(b"half drawn")
    assert main(["sweep", str(cfg), "--no-progress", "--plots", "1"]) == 0
    assert png.read_bytes()[:4] == b"\x89PNG"
    assert rid in runs.read_text()


@pytest.mark.parametrize(
    "flag,path",
    [
        ("--csv", "/proc/x.csv"),
        ("--csv", "/sys/x.csv"),
        ("--trace", "/proc/t.csv"),
        ("--plot", "/proc/p.png"),
        ("--csv", "/proc/new/x.csv"),
    ],
)
def test_run_output_in_proc_or_sys_exits_2_before_running(tmp_path, capsys, flag, path) -> None:
    args = [*RUN, flag, path]
    if flag != "--csv":
        args += ["--csv", str(tmp_path / "r.csv")]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert f"{flag}: {path}" in err and "one_vehicle planner=" not in err
    assert not (tmp_path / "r.csv").exists()


def test_plot_into_proc_exits_2_naming_the_path(tmp_path, capsys) -> None:
    trace = tmp_path / "t.csv"
    trace.write_text("time,ego_x,ego_lat\n0,0,0\n")
    assert main(["plot", str(trace), "-o", "/proc/p.png"]) == 2
    assert "-o: /proc/p.png cannot be created" in capsys.readouterr().err


def test_sweep_out_in_proc_exits_2(tmp_path, capsys) -> None:
    cfg = _sweep_config(tmp_path)
    assert main(["sweep", str(cfg), "--no-progress", "--out", "/proc/qlk-out"]) == 2
    assert "--out: /proc/qlk-out: /proc is not writable" in capsys.readouterr().err


def test_write_checks_leave_nothing_behind(tmp_path) -> None:
    from qlk_cosim.experiments.outputs import check_dir, check_file

    check_file(tmp_path / "a" / "b" / "c.csv", "x")
    check_file(tmp_path / "d.csv", "x")
    check_dir(tmp_path / "e" / "f", "x")
    check_dir(tmp_path, "x")
    assert list(tmp_path.iterdir()) == []


def test_sweep_qtable_cache_naming_a_file_exits_2_before_any_run(tmp_path, capsys) -> None:
    cfg = _sweep_config(tmp_path)
    cache = tmp_path / "cache"
    cache.write_bytes(b"not a folder")
    assert main(["sweep", str(cfg), "--qtable-cache", str(cache)]) == 2
    err = capsys.readouterr().err
    assert f"--qtable-cache: {cache} exists and is not a folder" in err
    assert len(err.splitlines()) == 1
    assert not (tmp_path / "out").exists() and cache.read_bytes() == b"not a folder"
