"""``sweep --rerun-before COMMIT`` and ``--planners``: re-running rows of older code, by column."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest
from cosim_helpers import SCENARIOS

from qlk_cosim.cli import main
from qlk_cosim.experiments.provenance import CODE_ROOT
from qlk_cosim.experiments.runsfile import RunsFile, csv_text
from qlk_cosim.experiments.runsfile import read_rows as _rows
from qlk_cosim.experiments.supersede import CommitError, resolve, stale_since

HEADER = ["run_id", "status", "commit"]


def _git(root: Path, *args: str) -> str:
    return subprocess.run(
        ["git", *args], cwd=root, check=True, capture_output=True, text=True
    ).stdout.strip()


def _commit(root: Path, msg: str) -> str:
    _git(
        root,
        "-c",
        "user.name=t",
        "-c",
        "user.email=t@t",
        "commit",
        "-q",
        "--allow-empty",
        "-m",
        msg,
    )
    return _git(root, "rev-parse", "--short", "HEAD")


def test_only_rows_of_the_base_commit_or_later_count_as_current(tmp_path: Path) -> None:
    _git(tmp_path, "init", "-q")
    old, base = _commit(tmp_path, "old"), _commit(tmp_path, "base")
    new = _commit(tmp_path, "new")
    _git(tmp_path, "checkout", "-q", old)
    side = _commit(tmp_path, "side branch, not after base")
    rows = [
        {"run_id": rid, "commit": c}
        for rid, c in [
            ("a", old),
            ("b", base),
            ("c", new),
            ("d", side),
            ("e", ""),
            ("f", f"{new}+dirty"),
            ("g", "0123abc"),
        ]
    ]
    stale = stale_since(resolve(base, tmp_path), {"a", "b", "c", "d", "e", "f", "g"}, tmp_path)
    assert stale(rows) == {"a", "d", "e", "f", "g"}
    # only the rows of this sweep's runs are considered
    assert stale_since(resolve(base, tmp_path), {"b", "e"}, tmp_path)(rows) == {"e"}
    with pytest.raises(CommitError, match="'nosuch' is not a commit"):
        resolve("nosuch", tmp_path)


def test_superseded_rows_leave_the_runs_file_and_are_kept_beside_it(tmp_path: Path) -> None:
    path = tmp_path / "runs.csv"
    with RunsFile(path, HEADER) as runs:
        for rid in "abc":
            runs.append({"run_id": rid, "status": "ok", "commit": "x"})
        kept = runs.supersede({"a", "c", "zz"})
        assert runs.finished_ids() == {"b"}
        assert runs.supersede({"zz"}) is None
    assert kept == tmp_path / "runs.csv.superseded-1"
    assert kept is not None
    assert [r["run_id"] for r in _rows(path)] == ["b"]
    assert [r["run_id"] for r in _rows(kept)] == ["a", "c"]
    with RunsFile(path, HEADER) as runs:  # a second one gets the next free name
        assert runs.supersede({"b"}) == tmp_path / "runs.csv.superseded-2"


@pytest.mark.sumo
def test_rerun_before_runs_again_only_the_older_rows_of_the_chosen_columns(
    tmp_path: Path, capsys
) -> None:
    if not (CODE_ROOT / ".git").exists():
        pytest.skip("needs the code's git checkout")
    one = SCENARIOS / "one_vehicle.sumocfg"
    cfg = tmp_path / "cfg.yaml"
    out = tmp_path / "out"
    cfg.write_text(f"out: {out}\nscenarios: [{one}]\nplanners: [scripted, cv-mpc]\nseeds: [0, 1]\n")
    runs = out / "runs.csv"
    assert main(["sweep", str(cfg), "--no-progress", "--planners", "scripted"]) == 0
    rows = _rows(runs)
    assert {r["planner"] for r in rows} == {"scripted"} and len(rows) == 2
    assert "scripted" in (out / "table2.md").read_text()
    head = resolve("HEAD")[:7]
    for r in rows:  # seed 0 made by unknown code, seed 1 by HEAD
        r["commit"] = "" if r["seed"] == "0" else head
    runs.write_text(csv_text(list(rows[0]), rows), newline="")
    capsys.readouterr()
    args = ["sweep", str(cfg), "--no-progress", "--rerun-before", "HEAD"]
    assert main([*args, "--planners", "scripted"]) == 0
    err = capsys.readouterr().err
    assert "2 runs: 1 already done, 1 run now" in err
    assert f"1 rows of older code kept in {runs}.superseded-1" in err
    assert [r["seed"] for r in _rows(Path(f"{runs}.superseded-1"))] == ["0"]
    after = _rows(runs)
    assert sorted((r["planner"], r["seed"]) for r in after) == [
        ("scripted", "0"),
        ("scripted", "1"),
    ]
    assert [r["commit"] for r in after if r["seed"] == "1"] == [head]  # kept, not re-run

    assert main(["sweep", str(cfg), "--planners", "scripted,nope"]) == 2
    assert (
        f"--planners: 'nope' not a planner of {cfg} (scripted, cv-mpc)" in capsys.readouterr().err
    )
    assert main(["sweep", str(cfg), "--rerun-before", "no-such-rev"]) == 2
    assert "--rerun-before: 'no-such-rev' is not a commit" in capsys.readouterr().err
    assert len(_rows(runs)) == 2  # nothing run, nothing lost
