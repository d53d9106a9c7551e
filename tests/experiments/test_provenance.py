"""The commit stamp of a run: dirty only when code (not a sweep's own outputs) changed."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

from qlk_cosim.experiments.provenance import commit_of


def _git(root: Path, *args: str) -> str:
    return subprocess.run(
        ["git", *args], cwd=root, check=True, capture_output=True, text=True
    ).stdout.strip()


@pytest.fixture
def repo(tmp_path: Path) -> Path:
    _git(tmp_path, "init", "-q")
    (tmp_path / "results").mkdir()
    (tmp_path / "results" / "runs.csv").write_text("run_id\n")
    (tmp_path / "code.py").write_text("x = 1\n")
    _git(tmp_path, "add", ".")
    _git(tmp_path, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "init")
    return tmp_path


def test_a_clean_checkout_is_stamped_with_its_short_commit(repo: Path) -> None:
    assert commit_of(repo) == _git(repo, "rev-parse", "--short", "HEAD")


def test_rows_a_sweep_appends_to_results_do_not_make_the_checkout_dirty(repo: Path) -> None:
    (repo / "results" / "runs.csv").write_text("run_id\nr1\n")
    assert not commit_of(repo).endswith("+dirty")


def test_a_changed_source_file_makes_the_checkout_dirty(repo: Path) -> None:
    (repo / "code.py").write_text("x = 2\n")
    assert commit_of(repo) == _git(repo, "rev-parse", "--short", "HEAD") + "+dirty"


def test_outside_a_checkout_the_stamp_is_empty(tmp_path: Path) -> None:
    assert commit_of(tmp_path) == ""
