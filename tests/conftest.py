"""Shared fixtures: the Q tables of the default grid (the paper's road) are built once, in
the Q-table cache the runs use (``$QLK_QTABLE_CACHE``, else .cache/qtables), so the
co-simulation tests on the paper's road find them and the test workers build them once
(the cache's lock)."""

from __future__ import annotations

from pathlib import Path

import pytest

from planner.grid import GridConfig
from planner.levelk import QTables, default_cache_dir, load_or_build


@pytest.fixture(scope="session")
def qtable_cache() -> Path:
    """The Q-table cache folder the runs use (holds the default grid's tables)."""
    return default_cache_dir().resolve()


@pytest.fixture(scope="session")
def tables(qtable_cache: Path) -> QTables:
    return load_or_build(GridConfig(), k_max=2, cache_dir=qtable_cache)
