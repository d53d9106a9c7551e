"""results/ keeps its layout: study folders (each with a README giving its remake command),
history/, tuning/ and the index README; every config and make target writes into one."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "results"
#: Top-level entries of results/ that are not studies.
NOT_STUDIES = {"history", "tuning", "README.md"}
#: A remake command in a study README: a make target or a CLI call at a line's start.
REMAKE = re.compile(r"^(make \w|(\.venv/bin/)?qlk-cosim \w|(xvfb-run -a )?\.venv/bin/)", re.M)


def top_entries() -> set[str]:
    """Names directly under results/ that git tracks or would add (ignored files left
    out); the folder's own listing where git is not available."""
    try:
        out = subprocess.run(
            ["git", "ls-files", "--cached", "--others", "--exclude-standard", "results"],
            cwd=ROOT,
            capture_output=True,
            text=True,
            check=True,
        ).stdout
    except (OSError, subprocess.CalledProcessError):
        return {p.name for p in RESULTS.iterdir()}
    return {Path(line).parts[1] for line in out.splitlines() if len(Path(line).parts) > 1}


def studies() -> list[str]:
    """The study folders: every folder directly under results/ but history/ and tuning/."""
    return sorted(e for e in top_entries() - NOT_STUDIES if (RESULTS / e).is_dir())


def check_out_path(out: str) -> str | None:
    """Why ``out`` is not inside a study folder or results/tuning/<study>/ (None if it is)."""
    parts = Path(out).parts
    if len(parts) < 2 or parts[0] != "results":
        return f"{out!r} is not inside results/<study>/"
    if parts[1] == "tuning":
        return None if len(parts) >= 3 else f"{out!r}: a tuning study needs its own folder"
    if parts[1] not in studies():
        return f"{out!r}: results/{parts[1]}/ is not a study folder"
    return None


def test_results_holds_only_study_folders_history_tuning_and_the_index() -> None:
    files = sorted(e for e in top_entries() - NOT_STUDIES if not (RESULTS / e).is_dir())
    assert not files, f"loose files in results/ (move them into a study folder): {files}"
    assert {"history", "tuning", "README.md"} <= top_entries()
    assert {"table2", "table1", "interaction", "faults", "anytime", "rate"} <= set(studies())


@pytest.mark.parametrize("study", studies())
def test_every_study_folder_has_a_readme_with_its_remake_command_and_commit(study) -> None:
    readme = RESULTS / study / "README.md"
    assert readme.is_file(), f"results/{study}/ has no README.md"
    text = readme.read_text(encoding="utf-8")
    assert REMAKE.search(text), f"{readme}: no remake command (a make target or qlk-cosim call)"
    assert re.search(r"commit", text, re.I), f"{readme}: does not name the commit of its rows"


def test_the_index_links_every_study_history_and_tuning() -> None:
    index = (RESULTS / "README.md").read_text(encoding="utf-8")
    for name in [*studies(), "history", "tuning"]:
        assert f"]({name}/" in index, f"results/README.md does not link {name}/"
    assert "## How these numbers compare with the paper" in index


@pytest.mark.parametrize("config", sorted((ROOT / "configs").glob("*.yaml")), ids=lambda p: p.name)
def test_every_config_writes_into_a_study_or_tuning_folder(config) -> None:
    raw = yaml.safe_load(config.read_text(encoding="utf-8"))
    assert "out" in raw, f"{config.name}: no out (the default would write into results/ itself)"
    problem = check_out_path(str(raw["out"]))
    assert problem is None, f"{config.name}: out: {problem}"


def test_every_results_path_of_the_makefile_lies_in_a_study_folder() -> None:
    paths = re.findall(r"results/[\w./-]+", (ROOT / "Makefile").read_text(encoding="utf-8"))
    assert paths, "the Makefile names no results path (make run's trace)"
    problems = [p for p in map(check_out_path, paths) if p]
    assert not problems, problems


@pytest.mark.parametrize(
    ("out", "ok"),
    [
        ("results/table2", True),
        ("results/table2/quick", True),
        ("results/tuning/margin", True),
        ("results", False),
        ("results/tuning", False),
        ("results/quick", False),
        ("/tmp/t2", False),
    ],
)
def test_out_path_check_accepts_study_and_tuning_folders_only(out, ok) -> None:
    assert (check_out_path(out) is None) is ok
