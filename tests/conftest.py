"""Shared fixtures: the Q tables are built once per test session (in a temp cache)."""

from __future__ import annotations

from pathlib import Path

import pytest

from planner.grid import GridConfig
from planner.levelk import QTables, load_or_build


@pytest.fixture(scope="session")
def qtable_cache(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The session's Q-table cache folder (holds the default grid's tables)."""
    return tmp_path_factory.mktemp("qtables")


@pytest.fixture(scope="session")
def tables(qtable_cache: Path) -> QTables:
    return load_or_build(GridConfig(), k_max=2, cache_dir=qtable_cache)
