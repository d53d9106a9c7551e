"""Output locations are checked before any run; write errors are messages, exit 2, nothing lost."""

from __future__ import annotations

import resource
import signal
from pathlib import Path

import pytest
from cosim_helpers import SCENARIOS

from qlk_cosim.cli import main
from qlk_cosim.experiments.runsfile import read_rows

ONE = str(SCENARIOS / "one_vehicle.sumocfg")
RUN = ["run", "--scenario", ONE, "--planner", "scripted", "--max-time", "3"]


def test_run_csv_under_a_file_exits_2_before_running(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "f").write_text("x")
    assert main([*RUN, "--csv", str(tmp_path / "f" / "runs.csv")]) == 2
    err = capsys.readouterr().err
    assert f"--csv: {tmp_path / 'f' / 'runs.csv'}: {tmp_path / 'f'} is a file" in err


def test_run_trace_that_is_a_directory_exits_2_and_writes_no_row(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    csv = tmp_path / "runs.csv"
    assert main([*RUN, "--csv", str(csv), "--trace", str(tmp_path)]) == 2
    assert f"--trace: {tmp_path} is a directory" in capsys.readouterr().err
    assert not csv.exists()


def test_run_csv_of_a_sweep_is_refused_before_running(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    runs = tmp_path / "runs.csv"
    runs.write_bytes(b"run_id,status,error\r\nabc,ok,\r\n")
    assert main([*RUN, "--csv", str(runs)]) == 2
    assert f"--csv: {runs} is a sweep's runs file" in capsys.readouterr().err
    assert runs.read_bytes() == b"run_id,status,error\r\nabc,ok,\r\n"


@pytest.mark.sumo
def test_run_on_a_full_disk_prints_its_result_and_exits_2(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main([*RUN, "--csv", "/dev/full"]) == 2
    cap = capsys.readouterr()
    assert "one_vehicle planner=scripted seed=0" in cap.out
    assert "cannot write /dev/full: No space left on device; the result is" in cap.err


def test_sweep_out_under_a_file_exits_2_before_any_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "f").write_text("x")
    cfg = tmp_path / "cfg.yaml"
    cfg.write_text(f"out: {tmp_path / 'f' / 'out'}\nscenarios: [{ONE}]\nplanners: [scripted]\n")
    cfg.write_text(cfg.read_text() + "seeds: [0]\n")
    assert main(["sweep", str(cfg), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert f"{cfg}: out: {tmp_path / 'f' / 'out'}: {tmp_path / 'f'} is a file" in err


@pytest.mark.sumo
def test_sweep_that_cannot_append_exits_2_keeping_finished_rows_and_resumes(
    tmp_path: Path, capsys
) -> None:
    cfg = tmp_path / "cfg.yaml"
    body = f"out: {tmp_path / 'out'}\nscenarios: [{ONE}]\nplanners: [scripted]\nmax_time: 5\n"
    cfg.write_text(body + "seeds: [0]\nworkers: 1\n")
    assert main(["sweep", str(cfg), "--no-progress"]) == 0
    runs = tmp_path / "out" / "runs.csv"
    before = runs.read_bytes()
    cfg.write_text(body + "seeds: [0, 1, 2]\nworkers: 1\n")
    soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
    old = signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (len(before) + 50, hard))  # the disk is full
    try:
        code = main(["sweep", str(cfg), "--no-progress"])
    finally:
        resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))
        signal.signal(signal.SIGXFSZ, old)
    assert code == 2
    err = capsys.readouterr().err
    assert f"cannot write {runs}: " in err and "every run finished before is kept" in err
    assert runs.read_bytes() == before
    assert main(["sweep", str(cfg), "--no-progress"]) == 0
    assert sorted(int(r["seed"]) for r in read_rows(runs)) == [0, 1, 2]
    assert Path(tmp_path / "out" / "table2.md").exists()


def test_report_out_under_a_file_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    runs = tmp_path / "runs.csv"
    runs.write_bytes(b"run_id,status\r\n")
    (tmp_path / "f").write_text("x")
    assert main(["report", str(runs), "--out", str(tmp_path / "f" / "t")]) == 2
    assert f"--out: {tmp_path / 'f' / 't'}: {tmp_path / 'f'} is a file" in capsys.readouterr().err


def test_precompute_into_a_cache_dir_under_a_file_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "f").write_text("x")
    assert main(["precompute", "--cache-dir", str(tmp_path / "f" / "q")]) == 2
    assert "precompute: --cache-dir: " in capsys.readouterr().err
