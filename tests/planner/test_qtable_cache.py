"""The Q-table cache folder from $QLK_QTABLE_CACHE, and concurrent builders of one file."""

from __future__ import annotations

import multiprocessing

import numpy as np

from planner import levelk
from planner.grid import GridConfig
from planner.levelk import CACHE_ENV, load_or_build

SMALL = GridConfig(half_window=8.0, v_max=4, d_max=12, d_fail=4.0, v_des=3)


def _build(folder: str, start, out) -> None:
    start.wait()
    t = load_or_build(SMALL, k_max=2, cache_dir=folder)
    out.put((t.build_seconds, float(sum(q.sum() for q in t.human + t.ego))))


def test_the_default_cache_folder_comes_from_the_environment(tmp_path, monkeypatch) -> None:
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "shared"))
    load_or_build(SMALL, k_max=2)
    assert [p.name for p in (tmp_path / "shared").glob("q_*.npz")] == [
        levelk.cache_path(SMALL, 2).name
    ]
    assert levelk.cache_path(SMALL, 2).parent == tmp_path / "shared"


def test_concurrent_builders_leave_one_whole_file_and_agree(tmp_path) -> None:
    ctx = multiprocessing.get_context("spawn")
    start, out = ctx.Event(), ctx.Queue()
    procs = [ctx.Process(target=_build, args=(str(tmp_path), start, out)) for _ in range(3)]
    for p in procs:
        p.start()
    start.set()
    got = [out.get(timeout=120) for _ in procs]
    for p in procs:
        p.join(timeout=30)
        assert p.exitcode == 0
    assert sum(seconds > 0 for seconds, _ in got) == 1  # one built, the others loaded its file
    assert len({total for _, total in got}) == 1
    assert [p.name for p in tmp_path.iterdir() if not p.name.endswith(".lock")] == [
        levelk.cache_path(SMALL, 2, tmp_path).name
    ]
    again = load_or_build(SMALL, k_max=2, cache_dir=tmp_path)
    assert np.isclose(float(sum(q.sum() for q in again.human + again.ego)), got[0][1])
