"""``qlk-cosim precompute``: build (or load) the Q tables and compile the search engine.

Here, not in ``planner.levelk``, because it needs both the tables (``planner.levelk``)
and the compiled engine (``planner.mcts_compiled``), which itself imports the tables.
"""

from __future__ import annotations

import time
from pathlib import Path

from planner.grid import GridConfig
from planner.levelk import DEFAULT_CACHE, cache_path, load_or_build, read_cache
from planner.mcts_compiled import warm_up
from planner.pairspace import PairSpace


def precompute(k_max: int = 2, cache_dir: Path | str = DEFAULT_CACHE) -> str:
    """Build (or load) the default grid's tables and compile (or load) the search
    engine; returns a one-line report."""
    cfg = GridConfig()
    path = cache_path(cfg, k_max, cache_dir)
    n = PairSpace.build(cfg).size
    usable = path.exists() and not isinstance(read_cache(path, cfg, k_max, n), str)
    what = "loaded" if usable else "built"
    t0 = time.perf_counter()
    tables = load_or_build(cfg, k_max, cache_dir)
    dt = time.perf_counter() - t0
    engine = warm_up(tables)
    return (
        f"{what} ql-k Q tables (k_max={k_max}, {tables.space.size} pair states) "
        f"in {dt:.2f} s: {path}; search engine ready in {engine:.2f} s"
    )
