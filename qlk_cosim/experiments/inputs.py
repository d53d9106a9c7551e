"""Which scenario files made a row: a digest per file, checked when a sweep resumes.

A run id names the run (scenario path, planner, seed, budget), not the content of the
scenario's files, so an edited .sumocfg, route or net file would leave a resumed sweep
reusing rows made on the old road. Each row records, in its ``inputs`` column, the
scenario's files and a digest of each (``name:sha256[:12]`` joined by ``;``); on resume
a row whose files changed stops the sweep (:class:`InputsChanged`, exit 2 naming the
file) unless ``--rerun-changed`` asks to move such rows aside and run them again. Rows
without the column (older versions) are not checked.
"""

from __future__ import annotations

import hashlib
import sys
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

from qlk_cosim.experiments.supersede import Stale
from qlk_cosim.sim.scenario import Scenario, ScenarioError, load_scenario

#: Hex digits of SHA-256 kept per file.
DIGEST_CHARS = 12


class InputsChanged(ValueError):
    """Rows of the runs file were made from scenario files that have changed since."""


def scenario_files(scenario: Scenario | str | Path) -> list[Path]:
    """The .sumocfg and the net and route files of ``scenario`` (a path is loaded here;
    only the .sumocfg if it does not load: the run then fails and its row says why)."""
    if isinstance(scenario, Scenario):
        return [scenario.sumocfg, scenario.net_file, *scenario.route_files]
    try:
        return scenario_files(load_scenario(scenario))
    except (ScenarioError, OSError):
        return [Path(scenario)]


def _digest(path: Path) -> str:
    try:
        return hashlib.sha256(path.read_bytes()).hexdigest()[:DIGEST_CHARS]
    except OSError:
        return "missing"


def files_digest(paths: Iterable[Path]) -> str:
    """``name:digest;...`` of ``paths``."""
    return ";".join(f"{p.name}:{_digest(p)}" for p in paths)


def inputs_digest(scenario: Scenario | str | Path) -> str:
    """``name:digest;...`` of the scenario's files (the ``inputs`` column of a row)."""
    return files_digest(scenario_files(scenario))


def _parse(text: str) -> dict[str, str]:
    return dict(item.rpartition(":")[::2] for item in text.split(";") if item)


def changed_files(recorded: str, now: str) -> list[str]:
    """Names of the files whose digest differs between two ``inputs`` values (a file
    added or dropped counts); empty if ``recorded`` is empty (not recorded)."""
    if not recorded:
        return []
    old, new = _parse(recorded), _parse(now)
    return sorted(n for n in old.keys() | new.keys() if old.get(n) != new.get(n))


def stale_inputs(
    scenario_of: Mapping[str, str],
    rerun: bool,
    runs: Path,
    then: Stale | None = None,
    loaded: Mapping[str, Scenario] | None = None,
) -> Stale:
    """A :data:`Stale` for ``run_specs``: the rows (among ``scenario_of``: run id ->
    scenario file) whose scenario files changed, to run again if ``rerun``, else
    InputsChanged naming the files; united with ``then``'s rows (``--rerun-before``).
    ``loaded``: scenario file -> its Scenario, for the files already loaded."""
    now: dict[str, str] = {}
    known = loaded or {}

    def current(scenario_file: str) -> str:
        if scenario_file not in now:
            now[scenario_file] = inputs_digest(known.get(scenario_file, scenario_file))
        return now[scenario_file]

    def stale(rows: Iterable[Mapping[str, str]]) -> set[str]:
        rows = list(rows)
        changed: dict[str, list[str]] = {}
        for r in rows:
            sf = scenario_of.get(r["run_id"])
            if sf is None:
                continue
            files = changed_files(r.get("inputs", ""), current(sf))
            if files:
                changed[r["run_id"]] = [str(Path(sf).parent / f) for f in files]
        if changed and not rerun:
            raise InputsChanged(changed_message(runs, changed))
        if changed:
            names = sorted({f for files in changed.values() for f in files})
            print(
                f"qlk-cosim: {len(changed)} rows made from changed scenario files "
                f"({', '.join(names)}) are run again",
                file=sys.stderr,
            )
        return set(changed) | (then(rows) if then is not None else set())

    return stale


def changed_message(runs: Path, changed: Mapping[str, Sequence[str]]) -> str:
    names = sorted({f for files in changed.values() for f in files})
    return (
        f"{runs}: {len(changed)} rows of this config were made from other scenario files: "
        f"{', '.join(names)} changed since; run with --rerun-changed to run them again "
        "(the old rows are kept in <runs file>.superseded-<n>), or use another --out"
    )
