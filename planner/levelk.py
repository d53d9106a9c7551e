"""Level-k value iteration on the two-player game and the on-disk cache of Q tables.

Level 0 is non-strategic: it treats the other agent as a static obstacle where it
stands. Level k >= 1 is the best response to an opponent playing level k-1 (the
opponent's level-(k-1) policy is the argmax of its Q, ties split evenly). We store the
human's Q at levels 1..k_max (and level 0), and the ego's at levels 0..k_max+1: ego
level k+1 is the best response to a level-k human, so the ego's best action under each
hypothesis k of the belief is read from ``ego[k + 1]`` (the value of information,
``planner.voi``); quantal policies are formed online from them for any rationality.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import json
import logging
import math
import os
import socket
import time
import uuid
from collections.abc import Iterator
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numba import njit, prange

from planner.grid import EgoAction, GridConfig
from planner.pairspace import PairSpace, Transitions, build_transitions

#: Bump when the dynamics or the solver change, so old caches are not reused.
MODEL_VERSION = 10  # 6: issue 8 level model / issue 9 collision margin; 7: both;
# 8: a lane change can be aborted while the body is in its own lane (issue 34); 9: speed
# steps (issue 33); 10: the ego's levels to k_max + 1 (issue 34's value of information)
DEFAULT_CACHE = Path(".cache") / "qtables"
#: Environment variable naming the cache folder (e.g. one on a filesystem all workers share).
CACHE_ENV = "QLK_QTABLE_CACHE"

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class QTables:
    """Q tables of the pair game. ``human[k]`` has shape (n_states, 3), ``ego[k]`` (n, 5)."""

    cfg: GridConfig
    k_max: int
    space: PairSpace
    human: tuple[np.ndarray, ...]  # levels 0..k_max
    ego: tuple[np.ndarray, ...]  # levels 0..k_max+1 (level k+1: against a level-k human)
    build_seconds: float = 0.0

    def human_q(self, k: int, index: int) -> np.ndarray:
        """Q values (ACCEL, DECEL, KEEP) of a level-k human at a pair-state index."""
        return self.human[k][index]


def greedy_policy(q: np.ndarray, tie_tol: float = 1e-6) -> np.ndarray:
    """Argmax policy with ties split evenly; shape like ``q``."""
    best = q.max(axis=1, keepdims=True)
    mask = (q >= best - tie_tol).astype(np.float32)
    return mask / mask.sum(axis=1, keepdims=True)


def _solve(
    reward: np.ndarray,
    cont: np.ndarray,
    nxt: np.ndarray,
    weights: np.ndarray,
    tol: float,
    max_iter: int,
    start: np.ndarray | None = None,
) -> np.ndarray:
    """Value iteration for one agent against a fixed opponent policy.

    reward/cont have shape (n_own, n_opp, n), ``nxt`` (n, n_own, n_opp) (state-major, as
    the sweep reads it: :func:`_ego_view`, :func:`_human_view`); weights (n_opp, n) is the opponent
    policy; ``start`` the first guess of the values (zeros if None: a warm start from a
    neighbouring level's Q converges in fewer sweeps to the same fixed point, within
    ``tol``). Returns Q of shape (n, n_own).
    """
    n_own, n_opp, n = reward.shape
    # Expected reward and discount times opponent probability, computed as before, then
    # laid out state-major so that a state's terms are adjacent in memory for the sweep.
    exp_r = np.ascontiguousarray(np.einsum("aon,on->an", reward, weights).T)
    wc = np.ascontiguousarray((cont * weights[None]).transpose(2, 0, 1))
    v = np.zeros(n, dtype=np.float32) if start is None else start.astype(np.float32)
    new_v = np.empty(n, dtype=np.float32)
    q = np.empty((n, n_own), dtype=np.float32)
    for it in range(max_iter):
        delta = float(_sweep(exp_r, wc, nxt, v, q, new_v))
        v, new_v = new_v, v
        if delta < tol:
            log.debug("value iteration: %d sweeps", it + 1)
            break
    else:
        raise RuntimeError(f"value iteration did not reach tol={tol} in {max_iter} iterations")
    return q


@njit(cache=True, parallel=True)
def _sweep(exp_r, wc, nxt, v, q, new_v):
    """One synchronous Bellman sweep in float32 on state-major arrays (``exp_r[s, a]``,
    ``wc[s, a, o]``, ``nxt[s, a, o]``, ``q[s, a]``): ``q[s, a] = exp_r[s, a] + sum_o
    wc[s, a, o] * v[nxt[s, a, o]]``, the terms added in o order (as the numpy loop before
    it did), so the tables are the same bit for bit; ``new_v = max_a q`` (a NaN wins, as
    numpy's max); returns max |new_v - v|. A zero-weight term (the opponent's greedy
    level-k policy never takes o there, or the game ends) adds a signed zero, which
    changes the sum only if it is a zero itself, so it is skipped (no look-up of v)
    unless it is. States are split over the cores: each state's sums keep their order,
    so the result does not depend on the number of threads."""
    n, n_own, n_opp = wc.shape
    for s in prange(n):
        best = np.float32(0.0)
        for a in range(n_own):
            qs = exp_r[s, a]
            for o in range(n_opp):
                w = wc[s, a, o]
                if w != 0 or qs == 0:
                    qs += w * v[nxt[s, a, o]]
            q[s, a] = qs
            if a == 0 or qs > best or math.isnan(qs):
                best = qs
        new_v[s] = best
    delta = np.float32(0.0)
    for s in range(n):
        d = abs(new_v[s] - v[s])
        if d > delta or math.isnan(d):
            delta = d
    return delta


def _ego_view(t: Transitions) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The ego's (reward, cont, next state) for :func:`_solve`, the next states laid out
    state-major once for all its solves."""
    return t.ego_reward, t.ego_cont, np.ascontiguousarray(t.next_index.transpose(2, 0, 1))


def _human_view(t: Transitions) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    # Swap to (human action, ego action, n); the next states to (n, human, ego).
    return (
        t.human_reward.transpose(1, 0, 2),
        t.human_cont.transpose(1, 0, 2),
        np.ascontiguousarray(t.next_index.transpose(2, 1, 0)),
    )


def ego_policy(q_ego: np.ndarray, merged: np.ndarray) -> np.ndarray:
    """Greedy ego policy from its Q; a merged ego keeps its speed. Shape (5, n)."""
    pol = greedy_policy(q_ego)
    pol[merged] = 0.0
    pol[merged, EgoAction.KEEP] = 1.0
    return np.ascontiguousarray(pol.T)


def build_tables(
    cfg: GridConfig, k_max: int = 2, tol: float = 1e-4, max_iter: int = 2000
) -> QTables:
    """Run value iteration for levels 0..k_max. Takes seconds to tens of seconds."""
    if k_max < 1:
        raise ValueError("k_max must be >= 1")
    t0 = time.perf_counter()
    space = PairSpace.build(cfg)
    n = space.size
    one = np.ones((1, n), dtype=np.float32)
    # Level 0: the other agent is frozen where it stands.
    t_static_h = build_transitions(space, human_static=True)
    q_e = [_solve(*_ego_view(t_static_h), one, tol, max_iter)]
    del t_static_h
    t_static_e = build_transitions(space, ego_static=True)
    q_h = [_solve(*_human_view(t_static_e), one, tol, max_iter)]
    del t_static_e
    full = build_transitions(space)
    ego_full, human_full = _ego_view(full), _human_view(full)
    for k in range(1, k_max + 1):
        pe = ego_policy(q_e[k - 1], full.merged)
        # Warm starts: the level below's values (level 0 for level 1).
        q_h.append(_solve(*human_full, pe, tol, max_iter, q_h[k - 1].max(axis=1)))
        ph = np.ascontiguousarray(greedy_policy(q_h[k - 1]).T)
        q_e.append(_solve(*ego_full, ph, tol, max_iter, q_e[k - 1].max(axis=1)))
    ph = np.ascontiguousarray(greedy_policy(q_h[k_max]).T)
    q_e.append(_solve(*ego_full, ph, tol, max_iter, q_e[k_max].max(axis=1)))
    return QTables(cfg, k_max, space, tuple(q_h), tuple(q_e), time.perf_counter() - t0)


#: Version of GridConfig.lane_change_speed "match"'s dynamics in the pair game, in its
#: tables' key (an earlier form's tables under the same config are not these).
LANE_CHANGE_RULE = 3


def cache_key(cfg: GridConfig, k_max: int) -> str:
    """Hash of everything the tables depend on."""
    fields = asdict(cfg)
    if fields["lane_change_speed"] in ("keep", "match-search"):  # the tables of keep (their
        del fields["lane_change_speed"]  # key from before the field)
    else:  # the rule of a matching lane change: its ego speeds up toward the pair's human,
        fields["lane_change_rule"] = LANE_CHANGE_RULE  # sideways on its speed before
    blob = json.dumps({"cfg": fields, "k_max": k_max, "v": MODEL_VERSION}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def default_cache_dir() -> Path:
    """The cache folder: ``$QLK_QTABLE_CACHE`` if set, else ``.cache/qtables``."""
    return Path(os.environ.get(CACHE_ENV) or DEFAULT_CACHE)


#: Environment variable: how long (s) a run waits for another process's lock on a cache
#: file before it gives up (:class:`CacheLockTimeout`); default LOCK_WAIT_DEFAULT.
LOCK_WAIT_ENV = "QLK_QTABLE_LOCK_WAIT"
LOCK_WAIT_DEFAULT = 900.0  # s; building the default grid's tables takes well under a minute
LOCK_NOTICE = 5.0  # s of waiting before one line names the lock and its holder
LOCK_POLL = 0.1  # s between tries to take the lock


class CacheLockTimeout(RuntimeError):
    """Another process held a cache file's lock longer than ``$QLK_QTABLE_LOCK_WAIT``."""


def lock_wait() -> float:
    """The longest wait (s) for a cache lock: ``$QLK_QTABLE_LOCK_WAIT`` (a number >= 0),
    else LOCK_WAIT_DEFAULT; ValueError naming the variable on a bad value."""
    text = os.environ.get(LOCK_WAIT_ENV, "").strip()
    if not text:
        return LOCK_WAIT_DEFAULT
    try:
        wait = float(text)
    except ValueError:
        wait = math.nan
    if not 0 <= wait < math.inf:
        raise ValueError(f"${LOCK_WAIT_ENV}: must be a number of seconds >= 0, got {text!r}")
    return wait


def _holder(fd: int) -> str:
    """Who holds the lock, as its holder wrote it into the lock file ("pid N on HOST")."""
    try:
        pid, _, host = os.pread(fd, 256, 0).decode(errors="replace").strip().partition(" ")
    except OSError:
        pid = host = ""
    if not pid.isdigit():
        return "another process (pid not known yet)"
    return f"pid {pid}" + ("" if host in ("", socket.gethostname()) else f" on {host}")


def _acquire(fd: int, lock: Path, wait: float) -> bool:
    """Take the exclusive lock on ``fd``, trying every LOCK_POLL s: one warning naming
    ``lock`` and its holder after LOCK_NOTICE s, CacheLockTimeout after ``wait`` s.
    False where the filesystem has no locks."""
    t0 = time.monotonic()
    told = False
    while True:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return True
        except BlockingIOError:
            pass
        except OSError:  # a filesystem without locks: unique temp names
            return False
        waited = time.monotonic() - t0
        if waited >= wait:
            raise CacheLockTimeout(
                f"Q-table cache: {lock} is held by {_holder(fd)}, gave up after {wait:g} s "
                f"(${LOCK_WAIT_ENV}); end that process if it is stuck, or wait longer"
            )
        if not told and waited >= LOCK_NOTICE:
            told = True
            log.warning(
                "waiting for the Q-table cache lock %s, held by %s (building the tables?); "
                "giving up after %g s ($%s)",
                lock,
                _holder(fd),
                wait,
                LOCK_WAIT_ENV,
            )
        time.sleep(LOCK_POLL)


@contextlib.contextmanager
def _build_lock(path: Path) -> Iterator[None]:
    """Hold an exclusive lock on ``<path>.lock``, so one builder per cache file at a time
    (the others wait, then load its file; see :func:`_acquire`); the holder writes its
    pid and host into the file. No lock where none can be taken."""
    lock = path.with_name(path.name + ".lock")
    wait = lock_wait()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError:  # the write fails later and is warned about
        yield
        return
    try:
        if _acquire(fd, lock, wait):
            with contextlib.suppress(OSError):
                os.ftruncate(fd, 0)
                os.pwrite(fd, f"{os.getpid()} {socket.gethostname()}\n".encode(), 0)
        yield
    finally:
        os.close(fd)  # releases the lock


def load_or_build(
    cfg: GridConfig | None = None,
    k_max: int = 2,
    cache_dir: Path | str | None = DEFAULT_CACHE,
) -> QTables:
    """Load the Q tables from ``cache_dir`` or build and store them there.

    ``cache_dir=None`` disables the cache; the default ``.cache/qtables`` gives way to
    ``$QLK_QTABLE_CACHE`` when that is set (:func:`default_cache_dir`). The file is
    written to a temp file of a unique name and renamed, and carries the config hash;
    concurrent builders (processes or machines sharing the folder) take a lock file
    first, so one builds and the others load its result (a lock held longer than
    ``$QLK_QTABLE_LOCK_WAIT`` s is a :class:`CacheLockTimeout`). A file that cannot be read,
    has another hash, or arrays of the wrong shape, dtype or non-finite values is
    rebuilt with a one-line warning naming it. A cache that cannot be written is only
    warned about.
    """
    cfg = cfg or GridConfig()
    if cache_dir is None:
        return build_tables(cfg, k_max)
    path = cache_path(cfg, k_max, cache_dir)
    got = _load(path, cfg, k_max)
    if got is not None:
        return got
    with _build_lock(path):
        got = _load(path, cfg, k_max, warn=False)  # another builder may have finished
        if got is not None:
            return got
        tables = build_tables(cfg, k_max)
        try:
            _write_cache(path, tables)
        except OSError as exc:
            log.warning("%s: cannot store the Q tables (%s); they are rebuilt next time", path, exc)
        return tables


def _load(path: Path, cfg: GridConfig, k_max: int, warn: bool = True) -> QTables | None:
    """The tables in ``path`` if it holds usable ones (a bad file is warned about)."""
    if path.exists():
        space = PairSpace.build(cfg)
        got = read_cache(path, cfg, k_max, space.size)
        if not isinstance(got, str):
            return QTables(cfg, k_max, space, got[0], got[1], 0.0)
        if warn:
            log.warning("%s: bad Q-table cache (%s); rebuilding it", path, got)
    return None


def _write_cache(path: Path, tables: QTables) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    unique = f"{socket.gethostname()}.{os.getpid()}.{uuid.uuid4().hex[:12]}"
    tmp = path.with_name(f"{path.stem}.{unique}.tmp.npz")  # unique on a shared filesystem
    arrays: dict[str, Any] = {f"h{k}": q for k, q in enumerate(tables.human)}
    arrays.update({f"e{k}": q for k, q in enumerate(tables.ego)})
    arrays["key"] = np.array(cache_key(tables.cfg, tables.k_max))
    try:
        np.savez(tmp, **arrays)
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)


def read_cache(
    path: Path, cfg: GridConfig, k_max: int, n_states: int
) -> tuple[tuple[np.ndarray, ...], tuple[np.ndarray, ...]] | str:
    """(human, ego) Q arrays of a cache file, or the reason it cannot be used."""
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {name: data[name] for name in data.files}
    except Exception as exc:  # zip, CRC, EOF, pickle, OS errors: any unreadable file
        return f"unreadable: {type(exc).__name__}: {exc}"
    key = arrays.get("key")
    if key is None or key.shape != () or str(key) != cache_key(cfg, k_max):
        return "no or another config hash inside"
    want = {f"h{k}": 3 for k in range(k_max + 1)} | {f"e{k}": 5 for k in range(k_max + 2)}
    for name, cols in want.items():
        q = arrays.get(name)
        if q is None:
            return f"array {name} missing"
        if q.shape != (n_states, cols) or q.dtype != np.float32:
            return f"array {name} is {q.dtype}{list(q.shape)}, want float32{[n_states, cols]}"
        if not np.isfinite(q).all():
            return f"array {name} has non-finite values"
    human = tuple(arrays[f"h{k}"] for k in range(k_max + 1))
    return human, tuple(arrays[f"e{k}"] for k in range(k_max + 2))


def cache_path(cfg: GridConfig, k_max: int, cache_dir: Path | str = DEFAULT_CACHE) -> Path:
    """Where the tables of (cfg, k_max) are stored (the default folder as in load_or_build)."""
    folder = default_cache_dir() if Path(cache_dir) == DEFAULT_CACHE else Path(cache_dir)
    return folder / f"q_{cache_key(cfg, k_max)}.npz"
