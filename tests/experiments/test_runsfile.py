"""The runs CSV: torn tails quarantined, bad lines named, one sweep per file, no partial rows."""

from __future__ import annotations

import logging
import resource
import signal
from pathlib import Path

import pytest
from cosim_helpers import SCENARIOS
from sweep_helpers import fake_ok

from qlk_cosim.cli import main
from qlk_cosim.experiments.runs import columns
from qlk_cosim.experiments.runsfile import RunsFile, read_rows
from qlk_cosim.experiments.sweep import run_specs
from qlk_cosim.experiments.sweep_config import load_sweep

ONE = str(SCENARIOS / "one_vehicle.sumocfg")


def _cfg(tmp: Path, seeds: str = "[0, 1, 2, 3]") -> Path:
    path = tmp / "cfg.yaml"
    body = f"scenarios: [{ONE}]\nplanners: [scripted]\nseeds: {seeds}\n"
    path.write_text(f"out: {tmp / 'out'}\n" + body)
    return path


@pytest.mark.parametrize("cut", ["in_run_id", "mid_row", "no_newline"])
def test_torn_last_row_is_quarantined_and_the_run_redone(tmp_path: Path, caplog, cut) -> None:
    specs = load_sweep(_cfg(tmp_path)).specs()
    runs = tmp_path / "out" / "runs.csv"
    assert run_specs(specs, runs, 1, progress=False, runner=fake_ok).done == 4
    data = runs.read_bytes()
    last = data.rstrip(b"\r\n").rfind(b"\n") + 1
    keep = {"in_run_id": last + 5, "mid_row": (last + len(data)) // 2, "no_newline": len(data) - 2}
    runs.write_bytes(data[: keep[cut]])
    with caplog.at_level(logging.WARNING):
        again = run_specs(specs, runs, 1, progress=False, runner=fake_ok)
    assert (again.skipped, again.done) == (3, 1)
    assert "line 5 is an incomplete row" in caplog.text and "runs.csv.torn-1" in caplog.text
    assert (tmp_path / "out" / "runs.csv.torn-1").read_bytes() == data[last : keep[cut]]
    rows = read_rows(runs)
    assert sorted(r["run_id"] for r in rows) == sorted(s.run_id for s in specs)


def test_report_names_the_line_of_a_glued_row(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    specs = load_sweep(_cfg(tmp_path)).specs()
    runs = tmp_path / "out" / "runs.csv"
    run_specs(specs, runs, 1, progress=False, runner=fake_ok)
    lines = runs.read_bytes().split(b"\r\n")
    lines[2] = lines[2][:30] + lines[3]  # a torn row 2 with row 3 glued on
    del lines[3]
    runs.write_bytes(b"\r\n".join(lines))
    assert main(["report", str(runs)]) == 2
    err = capsys.readouterr().err
    assert f"{runs}: line 3: " in err and "the header has" in err


def test_second_sweep_on_a_locked_runs_file_fails_fast(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    cfg = _cfg(tmp_path)
    runs = tmp_path / "out" / "runs.csv"
    with RunsFile(runs, columns("lane-change")):
        assert main(["sweep", str(cfg), "--no-progress"]) == 2
    assert f"{runs}: in use by another sweep" in capsys.readouterr().err
    assert read_rows(runs) == []
    with RunsFile(runs, columns("lane-change")):  # the lock was released
        pass


def test_a_short_write_leaves_no_partial_row(tmp_path: Path) -> None:
    specs = load_sweep(_cfg(tmp_path)).specs()
    runs = tmp_path / "runs.csv"
    with RunsFile(runs, columns("lane-change")) as f:
        f.append(fake_ok(specs[0]))
        before = runs.read_bytes()
        soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
        old = signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (len(before) + 40, hard))
        try:
            with pytest.raises(OSError):
                f.append(fake_ok(specs[1]))
        finally:
            resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))
            signal.signal(signal.SIGXFSZ, old)
        assert runs.read_bytes() == before
        f.append(fake_ok(specs[1]))
    assert [r["run_id"] for r in read_rows(runs)] == [specs[0].run_id, specs[1].run_id]


def _drop_column(path: Path, name: str) -> bytes:
    """Rewrite the CSV at ``path`` without column ``name`` (an older version's file)."""
    import csv

    with path.open(newline="") as f:
        rows = list(csv.reader(f))
    i = rows[0].index(name)
    with path.open("w", newline="") as f:
        csv.writer(f).writerows([r[:i] + r[i + 1 :] for r in rows])
    return path.read_bytes()


def test_runs_file_of_an_older_version_is_widened_and_its_runs_count_as_done(
    tmp_path: Path, caplog
) -> None:
    specs = load_sweep(_cfg(tmp_path)).specs()
    runs = tmp_path / "out" / "runs.csv"
    run_specs(specs[:3], runs, 1, progress=False, runner=fake_ok)
    old = _drop_column(runs, "interventions")
    with caplog.at_level(logging.WARNING):
        again = run_specs(specs, runs, 1, progress=False, runner=fake_ok)
    assert (again.skipped, again.done) == (3, 1)
    assert "no column interventions" in caplog.text and "pre-migration-1" in caplog.text
    assert "unless the sweep's --rerun-before, --rerun-changed or --retry-errors" in caplog.text
    assert (tmp_path / "out" / "runs.csv.pre-migration-1").read_bytes() == old
    with runs.open(newline="") as f:
        assert next(__import__("csv").reader(f)) == list(columns("lane-change"))
    rows = read_rows(runs)
    assert [r["run_id"] for r in rows] == [s.run_id for s in specs]
    assert [r["interventions"] for r in rows[:3]] == ["", "", ""]


def test_runs_file_with_a_column_this_version_does_not_write_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    cfg = _cfg(tmp_path)
    runs = tmp_path / "out" / "runs.csv"
    runs.parent.mkdir(parents=True)
    runs.write_text(",".join([*columns("lane-change"), "lane_offset"]) + "\n")
    assert main(["sweep", str(cfg), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert f"{runs}: header has columns ['lane_offset']" in err
    assert runs.read_text().count("\n") == 1


def test_run_csv_of_an_older_version_gets_the_new_columns(tmp_path: Path, caplog) -> None:
    from qlk_cosim.experiments.records import append_row

    path = tmp_path / "runs_cli.csv"
    append_row(path, {"scenario": "a", "time_to_merge": 5.0})
    old = path.read_bytes()
    with caplog.at_level(logging.WARNING):
        append_row(path, {"scenario": "b", "time_to_merge": 6.0, "interventions": 2})
    assert "no column interventions" in caplog.text
    assert (tmp_path / "runs_cli.csv.pre-migration-1").read_bytes() == old
    assert read_rows(path) == [
        {"scenario": "a", "time_to_merge": "5.0", "interventions": ""},
        {"scenario": "b", "time_to_merge": "6.0", "interventions": "2"},
    ]
    with pytest.raises(ValueError, match="not in the existing header"):
        append_row(path, {"scenario": "c", "other": 1})


def test_setting_error_rows_aside_keeps_the_ok_row_of_the_same_run(tmp_path: Path) -> None:
    path = tmp_path / "runs.csv"
    header = ["run_id", "status"]
    with RunsFile(path, header) as runs:
        for row in ({"run_id": "a", "status": "error"}, {"run_id": "a", "status": "ok"}):
            runs.append(row)
        runs.append({"run_id": "b", "status": "error"})
        kept = runs.set_aside(lambda r: r["status"] != "ok", "retried")
    assert kept == tmp_path / "runs.csv.retried-1"
    assert read_rows(path) == [{"run_id": "a", "status": "ok"}]
    assert [r["run_id"] for r in read_rows(kept)] == ["a", "b"]
