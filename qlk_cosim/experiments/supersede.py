"""Which rows of a runs CSV an older version of the code made (``sweep --rerun-before``).

A run id names the run (scenario, planner, seed, budget), not the code, so a resumed
sweep keeps rows made before a behaviour change. ``--rerun-before COMMIT`` counts a row
as done only if its ``commit`` is COMMIT or a descendant of it in the code's git history;
the others (an older commit, an unknown one, ``+dirty`` or none) are moved out of the
runs CSV, kept in ``<name>.superseded-<n>``, and run again.
"""

from __future__ import annotations

import subprocess
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path

from qlk_cosim.experiments.provenance import CODE_ROOT

#: A function of the runs file's rows giving the run ids to run again.
Stale = Callable[[Iterable[Mapping[str, str]]], set[str]]


class CommitError(ValueError):
    """The --rerun-before revision is not a commit of the code's checkout."""


def _git(root: Path, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(["git", *args], cwd=root, capture_output=True, text=True)


def resolve(rev: str, root: Path = CODE_ROOT) -> str:
    """Full hash of ``rev`` in the checkout at ``root``; CommitError if there is none."""
    try:
        out = _git(root, "rev-parse", "--verify", "--quiet", f"{rev}^{{commit}}")
    except OSError as exc:
        raise CommitError(f"--rerun-before: cannot run git ({exc.strerror or exc})") from None
    if out.returncode != 0:
        raise CommitError(f"--rerun-before: {rev!r} is not a commit of the checkout at {root}")
    return out.stdout.strip()


def stale_since(base: str, ids: set[str], root: Path = CODE_ROOT) -> Stale:
    """The rows among ``ids`` whose commit is not ``base`` (a full hash) or after it."""
    current: dict[str, bool] = {}

    def after_base(commit: str) -> bool:
        if commit not in current:
            ok = bool(commit) and "+" not in commit
            if ok:
                ok = _git(root, "merge-base", "--is-ancestor", base, commit).returncode == 0
            current[commit] = ok
        return current[commit]

    def stale(rows: Iterable[Mapping[str, str]]) -> set[str]:
        return {
            r["run_id"] for r in rows if r["run_id"] in ids and not after_base(r.get("commit", ""))
        }

    return stale
