"""The Q-table cache folder from $QLK_QTABLE_CACHE, concurrent builders of one file, and a
bounded wait for a lock held by a stuck process ($QLK_QTABLE_LOCK_WAIT)."""

from __future__ import annotations

import multiprocessing

import numpy as np
import pytest
from process_helpers import lock_held

from planner import levelk
from planner.grid import GridConfig
from planner.levelk import CACHE_ENV, LOCK_WAIT_ENV, CacheLockTimeout, load_or_build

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


def test_a_lock_held_by_a_stuck_process_is_named_once_then_given_up(
    tmp_path, monkeypatch, caplog
) -> None:
    path = levelk.cache_path(SMALL, 2, tmp_path)
    monkeypatch.setenv(LOCK_WAIT_ENV, "1.5")
    monkeypatch.setattr(levelk, "LOCK_NOTICE", 0.3)
    with lock_held(path) as holder, pytest.raises(CacheLockTimeout) as err:
        load_or_build(SMALL, k_max=2, cache_dir=tmp_path)
    lock = f"{path}.lock"
    assert str(err.value) == (
        f"Q-table cache: {lock} is held by pid {holder.pid}, gave up after 1.5 s "
        f"(${LOCK_WAIT_ENV}); end that process if it is stuck, or wait longer"
    )
    notices = [r.getMessage() for r in caplog.records if "waiting for" in r.getMessage()]
    assert len(notices) == 1
    assert lock in notices[0] and f"held by pid {holder.pid}" in notices[0]
    assert not path.exists()  # it gave up without building
    assert load_or_build(SMALL, k_max=2, cache_dir=tmp_path).build_seconds > 0  # holder gone


@pytest.mark.parametrize("text", ["-1", "soon", "inf", "nan"])
def test_a_bad_lock_wait_is_a_value_error_naming_the_variable(monkeypatch, text) -> None:
    monkeypatch.setenv(LOCK_WAIT_ENV, text)
    with pytest.raises(ValueError, match=rf"^\${LOCK_WAIT_ENV}: must be a number of seconds"):
        levelk.lock_wait()
