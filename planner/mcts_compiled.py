"""The compiled search engine: the same Algorithm 1 as ``planner.mcts.MCTS``, in arrays.

``CompiledMCTS`` has the reference engine's interface (``search``, ``advance``,
``reset``) and makes the same choices: unsampled ego actions first (at random), then UCT;
opponents' actions sampled from the belief-weighted quantal level-k policy; the Bayes
update of each child's beliefs (through the in-tree gate); the bounded information gain;
the leaf value; the Lagrangian collision cost and the chance constraint's risk pass;
root reuse; budgets in seconds or rollouts. It consumes the random stream the same way
(blocks of 4096 uniforms, a new block once 4000 are used, checked at each step), so for
equal seeds and rollout budgets both engines give the same tree, bit for bit
(``tests/test_mcts_engines.py``); the arithmetic is done in the same order.

Storage: a pool of nodes in preallocated arrays (``_Tree``), grown by doubling; the
children of a node are a table keyed by ego action and joint opponent action (``-1``:
not expanded). A child's index is larger than its parent's, and the children of one
(node, ego action) were created in increasing index order, which is the reference's
insertion order (the risk pass sums over them in that order). After a reused root, the
pool is compacted only when it is full. Rollouts run in compiled batches; a seconds
budget is checked between batches, each sized to about 1 ms.

Memos (``_Memo``): a forecast leaf is computed once per node state and search, an
opponent's policy rows once per pair-state index; a memo returns the value it would
compute, so the tree is unchanged. Reference counts: numba counts a reference to every
array of a tuple a kernel binds (per call, and per binding of an inlined kernel) and to
every view it makes, and those counts once took most of a search's time; so a rollout and
its expansion run in ``run_rollouts``' loop on arrays taken out of ``_Model`` / ``_Tree``
once per batch, the kernels in that loop take the arrays they read and index rows
instead of slicing them, and the small ones are inlined (``inline="always"``).

The compiled functions are cached on disk (``cache=True``): the first process compiles
them (seconds), later ones load them.
"""

from __future__ import annotations

import math
import time
from collections import namedtuple

import numpy as np
from numba import njit

from planner import belief as bl
from planner.gates import Gate
from planner.grid import (
    EGO_ACTIONS,
    FORCED_BRAKING_CAP,
    HUMAN_DV,
    EgoAction,
    GridConfig,
    GridState,
    Human,
    lateral_target,
    root_tails,
    sensed_far,
    sensed_tails,
    stream_speed,
)
from planner.levelk import QTables
from planner.mcts import BACKUPS, MCTS, Budget, MctsConfig, SearchResult, constrained_choice
from planner.pairspace import PairSpace
from planner.policy import PolicyTable

_N_EGO = len(EGO_ACTIONS)
_INDICATE = int(EgoAction.INDICATE)
_LANE_CHANGE = int(EgoAction.LANE_CHANGE)
_KEEP_H = 2
#: Uniforms per block and the index past which a new block starts (as ``mcts._Uniforms``).
_BLOCK = 4096
_REFILL_AT = 4000
_N_BLOCKS = 16
#: Slots of the search's memos (powers of two; ``_Memo``). A search's new nodes repeat
#: few states (onramp_50 at 86,000 rollouts: 40,253 leaves at depth H in 2,149 states),
#: and a forecast leaf is a function of the node's state and the search's constants, an
#: opponent's policy rows one of its pair-state index and the tables: each is computed
#: once per state and kept in a direct-mapped slot (a colliding state replaces it), so
#: the values, and the tree, are those computed without the memo.
_MEMO_SLOTS = 1 << 15
_ROWS_SLOTS = 1 << 13
_HASH_MASK = (1 << 40) - 1
_HASH_MUL = 1000003
_FIB = 2654435769  # 2^32 / golden ratio: Fibonacci hashing of pair-state indices
#: Wall time (s) a batch of rollouts aims at under a seconds budget.
_BATCH_SECONDS = 0.001

# Integer parameters (``_Model.ip``).
(
    IP_H,
    IP_NOPP,
    IP_NH,
    IP_NTHETA,
    IP_NLAM,
    IP_NGROUPS,
    IP_MERGE,
    IP_NUDGE,
    IP_VMAX,
    IP_VDES,
    IP_GATE,
    IP_GATE_OVERLAP,
    IP_GATE_ALONGSIDE,
    IP_GATE_SLOWER,
    IP_WINDOW,
    IP_NV,
    IP_NREL,
    IP_ND,
    IP_NJOINT,
    IP_MAXB,
    IP_NODE_VPI,
    IP_PAIR_LEAF,
    IP_RSS,
    IP_FORECAST,
    IP_TAIL_REAR,
    IP_TAIL_FRONT,
    IP_TAIL_H,
    IP_FAR_REAR,
    IP_FAR_FRONT,
    IP_FAR_H,
    IP_MATCH_V,
    IP_MATCH_EITHER,
    IP_MATCH_SLOW,
    IP_COURTESY_OVERLAP,
    IP_LC_MATCH,
    IP_LC_V,
    IP_RSS_RESUME,
    IP_SIZE,
) = range(38)
# Float parameters (``_Model.fp``).
(
    FP_GAMMA,
    FP_C,
    FP_PHI,
    FP_FLOOR,
    FP_LAGR,
    FP_SCALE,
    FP_LAT_UNIT,
    FP_Y_IN,
    FP_Y_OUT,
    FP_CONTACT,
    FP_D_FAIL,
    FP_STEP_R,
    FP_COLL_R,
    FP_FAIL_R,
    FP_CAR_LENGTH,
    FP_SPEED_UNIT,
    FP_CELL,
    FP_RSS_EGO_REACTION,
    FP_RSS_EGO_BRAKE,
    FP_RSS_LEAD_BRAKE,
    FP_RSS_HUMAN_REACTION,
    FP_RSS_HUMAN_ACCEL,
    FP_RSS_HUMAN_BRAKE,
    FP_RSS_MARGIN,
    FP_RSS_MIN_CLOSING,
    FP_RSS_DV,
    FP_COURTESY,
    FP_COURTESY_FREE,
    FP_STANDSTILL,
    FP_COURTESY_HEADWAY,
    FP_COURTESY_ACCEL,
    FP_RSS_FOLLOWER_GAP,
    FP_RSS_FOLLOWER_HEADWAY,
    FP_RSS_MARGIN_RESUME,
    FP_SIZE,
) = range(35)
# Integer columns of a node (``_Tree.ints``).
C_EX, C_EV, C_ELAT, C_D, C_TERM, C_COLL, C_HIT, C_VISITS, C_NUNS, C_CUMS, C_SIZE = range(11)
# Search state (``_Tree.state``): nodes in use, current uniform block and index, root,
# the search's number (the forecast memo's stamp).
S_COUNT, S_BLOCK, S_UI, S_ROOT, S_GEN = range(5)

#: The model: parameters and lookup tables (read-only in the compiled code).
_Model = namedtuple(
    "_Model",
    [
        "ip",  # int64[IP_SIZE]
        "fp",  # float64[FP_SIZE]
        "lat_next",  # int64[lat, ego action, v]: grid.lateral_target
        "lat_reach",  # float64[v]: grid.lat_reach
        "moved",  # int64[v]: cells per period at speed step v (= v)
        "leaf",  # float64[lat, v]: the leaf value (0 without MctsConfig.leaf_value)
        "lat_lookup",  # int64[lat]: PairSpace.lat_lookup
        "ego_dv",  # int64[5]
        "human_dv",  # int64[3]
        "qh",  # float32[k_max, n_states, 3]: the humans' Q, levels 1..k_max
        "qe",  # float32[k_max, n_states, 5]: the ego's Q against each of those levels
        "lams",  # float64[n_lambda]
        "theta_group",  # int64[n_theta]: index of each hypothesis's level
        "lanes",  # int64[n_humans]
        "opp",  # int64[n_opp]: indices of the opponents among the humans
        "far_x",  # int64[n_far]: grid.sensed_far's positions (cells, the tree's frame)
        "far_v",  # int64[n_far]: their speeds (speed steps)
        "room",  # int64[lat, v]: grid.cells_to_merge
        "need",  # float64[2, v, v]: the RSS gaps (m) of grid.human_conflict, ego at v0, human at v1
    ],
)
#: The tree: a node pool, per-node statistics and the random stream (mutated in place).
_Tree = namedtuple(
    "_Tree",
    [
        "ints",  # int32[N, C_SIZE]
        "na",  # int32[N, 5]: visits per ego action
        "uns",  # int8[N, 5]: unsampled ego actions (first ints[C_NUNS] in use)
        "hx",  # int32[N, n_humans]
        "hv",  # int32[N, n_humans]
        "child",  # int32[N, 5 * 3^n_opp]
        "r",  # float64[N]: reward of the step into the node (with the gain)
        "q",  # float64[N, 5]
        "bel",  # float64[N, n_opp, n_theta]
        "ent",  # float64[N, n_opp]: normalised k-entropy over the number of opponents
        "cums",  # float64[N, n_opp, 2]: cumulative ACCEL, ACCEL+DECEL probabilities
        "leafv",  # float64[N]: the node's leaf value in this search (nan: not yet computed)
        "ubuf",  # float64[_N_BLOCKS, _BLOCK]
        "state",  # int64[5]
    ],
)
#: The fields of ``_Tree`` held per node (moved by compaction, copied when it grows).
_NODE_FIELDS = _Tree._fields[:-2]
#: The search's memos (not per node): forecast leaves by node state, valid for the
#: search that stamped them; policy rows by pair-state index, valid for the tables.
_Memo = namedtuple(
    "_Memo",
    [
        "key",  # int32[_MEMO_SLOTS, 4 + 2 n_humans]: (ex, ev, elat, d, hx..., hv...)
        "val",  # float64[_MEMO_SLOTS]: the forecast leaf value of that state
        "stamp",  # int64[_MEMO_SLOTS]: the search (S_GEN) that wrote the slot
        "rkey",  # int64[_ROWS_SLOTS]: the pair-state index of a slot's rows (-1: none)
        "rval",  # float64[_ROWS_SLOTS, n_theta, 3]: _policy_rows of that index
    ],
)


# --------------------------------------------------------------------- compiled kernels
@njit(cache=True)
def _overlap_in(r0, r1, t0, t1, lo, hi):
    """grid.overlap_in."""
    t0 = max(t0, 0.0)
    t1 = min(t1, 1.0)
    if t0 > t1:
        return False
    a = r0 + (r1 - r0) * t0
    b = r0 + (r1 - r0) * t1
    if a > b:
        a, b = b, a
    return a < hi and b > lo


@njit(cache=True)
def _rss_gap(v_rear, v_front, rho, accel, b_rear, b_front):
    """planner.rss.rss_gap."""
    v = v_rear + accel * rho
    stop_rear = v * v / (2 * b_rear)
    d = v_rear * rho + 0.5 * accel * rho * rho + stop_rear - v_front * v_front / (2 * b_front)
    return max(d, 0.0)


@njit(cache=True)
def _need_table(fp, n_v):
    """The RSS gaps grid.human_conflict needs, per (ego speed step, human speed step): [0] the
    ego's behind a human ahead of it, [1] a human's behind the ego (m; planner.rss.rear_need);
    the same arithmetic, done once per model instead of once per check."""
    out = np.empty((2, n_v, n_v), np.float64)
    su = fp[FP_SPEED_UNIT]
    dv = fp[FP_RSS_DV]
    for ev in range(n_v):
        ve = ev * su
        for v in range(n_v):
            vh = v * su
            out[0, ev, v] = _rss_gap(
                ve + dv,
                max(vh - dv, 0.0),
                fp[FP_RSS_EGO_REACTION],
                0.0,
                fp[FP_RSS_EGO_BRAKE],
                fp[FP_RSS_LEAD_BRAKE],
            )
            rear = _rss_gap(
                vh + dv,
                max(ve - dv, 0.0),
                fp[FP_RSS_HUMAN_REACTION],
                fp[FP_RSS_HUMAN_ACCEL],
                fp[FP_RSS_HUMAN_BRAKE],
                fp[FP_RSS_EGO_BRAKE],
            )
            floor = fp[FP_RSS_FOLLOWER_GAP] + fp[FP_RSS_FOLLOWER_HEADWAY] * (vh + dv)
            out[1, ev, v] = max(rear, floor)
    return out


@njit(cache=True, inline="always")
def _conflict(fp, need, rel, ev, v):
    """planner.grid.human_conflict (the same arithmetic in the same order), its RSS gaps
    looked up in ``need`` (``_Model.need``)."""
    return _conflict_m(fp, need, rel, ev, v, fp[FP_RSS_MARGIN])


@njit(cache=True, inline="always")
def _conflict_m(fp, need, rel, ev, v, margin):
    """_conflict with ``margin`` (m) for the RSS margin (and rounding) it adds."""
    c = fp[FP_CELL]
    car = fp[FP_CAR_LENGTH]
    su = fp[FP_SPEED_UNIT]
    ahead = (rel - car) * c
    behind = (-car - rel) * c
    if ahead >= 0:
        if ev * su - v * su < fp[FP_RSS_MIN_CLOSING]:
            return False
        return ahead < need[0, ev, v] + margin
    elif behind >= 0:
        if v * su - ev * su < fp[FP_RSS_MIN_CLOSING]:
            return False
        return behind < need[1, ev, v] + margin
    return True


@njit(cache=True, inline="always")
def _end_conflict(fp, need, lanes, human_dv, moved, vmax, x1, v1, hx, hv, row, acts):
    """planner.grid._end_conflict: _rss_conflict at the end of a step, the ego at ``x1``,
    ``v1`` and every human of row ``row`` moved on under ``acts``, with the layer's
    hysteresis on the margin."""
    for i in range(hx.shape[1]):
        if lanes[i] == 1:
            v2 = min(max(hv[row, i] + human_dv[acts[i]], 0), vmax)
            x2 = hx[row, i] + moved[v2]
            if _conflict_m(fp, need, x2 - x1, v1, v2, fp[FP_RSS_MARGIN_RESUME]):
                return True
    return False


@njit(cache=True, inline="always")
def _rss_conflict(fp, need, lanes, ex, ev, hx, hv, row):
    """planner.grid.crossing_conflict (the same arithmetic in the same order) of the
    humans in row ``row`` of ``hx``/``hv``; the ``_Model`` arrays it reads are passed one
    by one, and rows by index (the kernels below too: numba counts a reference to every
    array of a tuple it binds and to every view it makes)."""
    for i in range(hx.shape[1]):
        if lanes[i] == 1 and _conflict(fp, need, hx[row, i] - ex, ev, hv[row, i]):
            return True
    return False


@njit(cache=True, inline="always")
def _rss_conflict_moved(fp, need, lanes, moved, ex1, ev, hx, hv, shift):
    """_rss_conflict with the ego at ``ex1`` and every human moved on ``shift`` periods at
    its speed."""
    for i in range(hx.shape[0]):
        if lanes[i] == 1 and _conflict(fp, need, (hx[i] + moved[hv[i]] * shift) - ex1, ev, hv[i]):
            return True
    return False


@njit(cache=True, inline="always")
def _tail_conflict(fp, need, rel0, ev, v, h, direction):
    """planner.grid._tail_conflict."""
    j0 = rel0 // h if direction < 0 else (-rel0) // h
    if j0 < 1:
        j0 = 1
    for j in range(j0 - 1, j0 + 2):
        if j >= 1 and _conflict(fp, need, rel0 + direction * h * j, ev, v):
            return True
    return False


@njit(cache=True)
def _forecast_leaf(m, t, node, bound):
    """planner.grid.forecast_leaf at ``node`` (the same arithmetic in the same order), with
    the root's ``IP_MATCH_V`` (MctsConfig.forecast_match; -1: off or the target lane
    empty); with ``IP_MATCH_EITHER`` the better of that and the constant-speed forecast
    (MctsConfig.forecast_either), computed once where matching would not change the ego's
    speed (the two forecasts are then the same)."""
    match_v = m.ip[IP_MATCH_V]
    top = min(match_v, m.ip[IP_VMAX])
    ev = t.ints[node, C_EV]
    if match_v < 0 or top == ev or (top < ev and m.ip[IP_MATCH_SLOW] == 0):
        return _forecast_leaf_to(m, t, node, bound, -1)  # the matching forecast keeps ev
    ret = _forecast_leaf_to(m, t, node, bound, match_v)
    if m.ip[IP_MATCH_EITHER] != 0:
        ret = max(ret, _forecast_leaf_to(m, t, node, bound, -1))
    return ret


@njit(cache=True)
def _forecast_leaf_to(m, t, node, bound, match_v):
    """planner.grid.forecast_leaf at ``node`` with ``match_v`` (-1: the ego keeps its speed)
    and ``match_slow`` = ``IP_MATCH_SLOW``."""
    ints = t.ints
    ex = ints[node, C_EX]
    ev = ints[node, C_EV]
    elat = ints[node, C_ELAT]
    d = ints[node, C_D]
    hx = t.hx[node]
    hv = t.hv[node]
    fp = m.fp
    need = m.need
    lanes = m.lanes
    moved = m.moved
    if elat * fp[FP_LAT_UNIT] >= fp[FP_Y_OUT]:
        return bound
    steps = m.ip[IP_FORECAST]
    gamma = fp[FP_GAMMA]
    rear = m.ip[IP_TAIL_REAR]
    front = m.ip[IP_TAIL_FRONT]
    h = m.ip[IP_TAIL_H]
    top = min(match_v, m.ip[IP_VMAX])
    up = m.ego_dv[0]
    down = -m.ego_dv[1] if m.ip[IP_MATCH_SLOW] != 0 and match_v >= 0 else 0
    acc = 0.0
    g = 1.0
    k = 0
    gone = 0
    while True:
        if d - gone - fp[FP_D_FAIL] < m.room[elat, ev]:
            return acc + g * fp[FP_FAIL_R]
        ex1 = ex + gone
        blocked = _rss_conflict_moved(fp, need, lanes, moved, ex1, ev, hx, hv, k)
        if not blocked and rear >= 0:
            rel0 = (hx[rear] + m.moved[hv[rear]] * k) - ex1
            blocked = _tail_conflict(fp, need, rel0, ev, hv[rear], h, -1)
        if not blocked and front >= 0:
            rel0 = (hx[front] + m.moved[hv[front]] * k) - ex1
            blocked = _tail_conflict(fp, need, rel0, ev, hv[front], h, 1)
        for j in range(m.far_x.shape[0]):
            if blocked:
                break
            fv = m.far_v[j]
            rel = (m.far_x[j] + m.moved[fv] * (m.ip[IP_H] + k)) - ex1
            blocked = _conflict(fp, need, rel, ev, fv)
        for j, direction in ((m.ip[IP_FAR_REAR], -1), (m.ip[IP_FAR_FRONT], 1)):
            if not blocked and j >= 0:
                fv = m.far_v[j]
                rel0 = (m.far_x[j] + m.moved[fv] * (m.ip[IP_H] + k)) - ex1
                blocked = _tail_conflict(fp, need, rel0, ev, fv, m.ip[IP_FAR_H], direction)
        if k == steps or not blocked:
            return acc + g * bound
        if ev < top:
            ev = min(ev + up, top)
        elif down != 0 and ev > top:
            ev = max(ev - down, top)
        gone += m.moved[ev]
        if d - gone < fp[FP_D_FAIL]:
            return acc + g * fp[FP_FAIL_R]
        acc += g * fp[FP_STEP_R]
        g *= gamma
        k += 1


@njit(cache=True)
def _step(
    ip,
    fp,
    ego_dv,
    human_dv,
    moved,
    lat_next,
    lat_reach,
    lanes,
    need,
    ex,
    ev,
    elat,
    d,
    hx,
    hv,
    row,
    a,
    acts,
    nhx,
    nhv,
    nrow,
):
    """grid.step_raw of the humans in row ``row`` of ``hx``/``hv`` into row ``nrow`` of
    ``nhx``/``nhv``; returns (x1, v1, lat1, d1, reward, collision,
    merged, failed); the ``_Model`` arrays it reads passed one by one."""
    merge = ip[IP_MERGE]
    vmax = ip[IP_VMAX]
    matching = False  # a matching lane change (GridConfig.ego_speed_change, lateral_speed)
    if elat >= merge:
        vdes = ip[IP_VDES]
        dv = (1 if vdes > ev else 0) - (1 if vdes < ev else 0)
    elif a == _LANE_CHANGE and ip[IP_LC_MATCH] != 0:
        matching = True
        dv = min(max(ip[IP_LC_V] - ev, 0), ego_dv[0])
    else:
        dv = ego_dv[a]
    v1 = min(max(ev + dv, 0), vmax)
    x1 = ex + moved[v1]
    v_lat = min(ev, v1) if matching else v1
    lat1 = lat_next[elat, a, v_lat]
    lat_unit = fp[FP_LAT_UNIT]
    if (
        ip[IP_RSS] != 0
        and lat1 > ip[IP_NUDGE]
        and lat1 > elat
        and elat * lat_unit < fp[FP_Y_OUT]
        and _rss_conflict(fp, need, lanes, ex, ev, hx, hv, row)
    ):
        held = lat_next[elat, _INDICATE, v_lat]
        if ip[IP_RSS_RESUME] != 0 and not _end_conflict(
            fp, need, lanes, human_dv, moved, vmax, x1, v1, hx, hv, row, acts
        ):
            lat1 = held + (lat1 - held) // 2
        else:
            lat1 = held
    rate = max(lat_reach[v_lat], abs(lat1 - elat) * lat_unit)
    y0 = elat * lat_unit
    y1 = lat1 * lat_unit
    y_in = fp[FP_Y_IN]
    y_out = fp[FP_Y_OUT]
    if y0 > y_in:
        tau_in = -1.0
    elif y1 > y_in:
        tau_in = (y_in - y0) / rate
    else:
        tau_in = 2.0
    if y0 >= y_out:
        tau_out = -1.0
    elif y1 >= y_out:
        tau_out = (y_out - y0) / rate
    else:
        tau_out = 2.0
    d1 = d - (x1 - ex)
    collision = elat < merge and tau_out > 0.0 and _overlap_in(d, d1, 0.0, tau_out, -np.inf, 0.0)
    big_l = fp[FP_CONTACT]
    for i in range(hx.shape[1]):
        v2 = min(max(hv[row, i] + human_dv[acts[i]], 0), vmax)
        x2 = hx[row, i] + moved[v2]
        if not collision:
            if lanes[i] == 1:
                collision = _overlap_in(hx[row, i] - ex, x2 - x1, tau_in, 1.0, -big_l, big_l)
            else:
                collision = _overlap_in(hx[row, i] - ex, x2 - x1, 0.0, tau_out, -big_l, big_l)
        nhx[nrow, i] = x2
        nhv[nrow, i] = v2
    merged = lat1 >= merge
    failed = (not merged) and (not collision) and d1 < fp[FP_D_FAIL]
    if elat >= merge:
        reward = 0.0
    elif collision:
        reward = fp[FP_COLL_R]
    elif merged:
        reward = 0.0
    elif failed:
        reward = fp[FP_FAIL_R]
    else:
        reward = fp[FP_STEP_R]
    return x1, v1, lat1, d1, reward, collision, merged, failed


@njit(cache=True, inline="always")
def _pair_index(ip, lat_lookup, lat, ve, rel, hv, d):
    """PairSpace.index."""
    n_look = lat_lookup.shape[0]
    li = lat_lookup[min(max(lat, 0), n_look - 1)]
    n_v = ip[IP_NV]
    ve = min(max(ve, 0), n_v - 1)
    hv = min(max(hv, 0), n_v - 1)
    window = ip[IP_WINDOW]
    ri = ip[IP_NREL] - 1 if abs(rel) > window else rel + window
    n_d = ip[IP_ND]
    di = min(max(d, 0), n_d - 1)
    return (((li * n_v + ve) * ip[IP_NREL] + ri) * n_v + hv) * n_d + di


@njit(cache=True, inline="always")
def _policy_rows(ip, qh, lams, index, rows, s):
    """PolicyTable.rows into ``rows[s]`` (n_theta, 3): quantal_row per (k, lambda)."""
    n_lam = ip[IP_NLAM]
    for k in range(qh.shape[0]):
        q0 = np.float64(qh[k, index, 0])
        q1 = np.float64(qh[k, index, 1])
        q2 = np.float64(qh[k, index, 2])
        top = q0
        if q1 > top:
            top = q1
        if q2 > top:
            top = q2
        for j in range(n_lam):
            lam = lams[j]
            e0 = math.exp(lam * (q0 - top))
            e1 = math.exp(lam * (q1 - top))
            e2 = math.exp(lam * (q2 - top))
            total = 0.0 + e0 + e1 + e2
            th = k * n_lam + j
            rows[s, th, 0] = e0 / total
            rows[s, th, 1] = e1 / total
            rows[s, th, 2] = e2 / total


@njit(cache=True, inline="always")
def _opp_index(ip, lat_lookup, opp, ints, hx, hv, node, j):
    """The pair-state index of opponent ``j`` with the ego at ``node``."""
    i = opp[j]
    return _pair_index(
        ip,
        lat_lookup,
        ints[node, C_ELAT],
        ints[node, C_EV],
        hx[node, i] - ints[node, C_EX],
        hv[node, i],
        ints[node, C_D],
    )


@njit(cache=True, inline="always")
def _node_rows(ip, lat_lookup, opp, qh, lams, ints, hx, hv, rkey, rval, node, j):
    """The slot of ``rval`` (``_Memo``) that holds the policy rows (n_theta, 3) of
    opponent ``j`` at ``node``, valid until the next call."""
    index = _opp_index(ip, lat_lookup, opp, ints, hx, hv, node, j)
    s = ((index * _FIB) >> 20) & (rkey.shape[0] - 1)
    if rkey[s] != index:
        _policy_rows(ip, qh, lams, index, rval, s)
        rkey[s] = index
    return s


@njit(cache=True, inline="always")
def _opponent_cums(ip, lat_lookup, opp, qh, lams, ints, hx, hv, bel, cums, rkey, rval, node):
    """MCTS._opponent_rows: the belief-weighted action distribution of each opponent."""
    n_theta = ip[IP_NTHETA]
    for j in range(ip[IP_NOPP]):
        s = _node_rows(ip, lat_lookup, opp, qh, lams, ints, hx, hv, rkey, rval, node, j)
        p0 = 0.0
        p1 = 0.0
        for th in range(n_theta):
            p0 += bel[node, j, th] * rval[s, th, 0]
        for th in range(n_theta):
            p1 += bel[node, j, th] * rval[s, th, 1]
        cums[node, j, 0] = p0
        cums[node, j, 1] = p0 + p1
    ints[node, C_CUMS] = 1


@njit(cache=True, inline="always")
def _k_entropy(ip, fp, theta_group, bel, node, j, acc):
    """belief.k_entropy of ``bel[node, j]`` times the info scale (``acc``: scratch)."""
    n_groups = ip[IP_NGROUPS]
    if n_groups < 2:
        return 0.0
    for g in range(acc.shape[0]):
        acc[g] = 0.0
    for th in range(ip[IP_NTHETA]):
        acc[theta_group[th]] += bel[node, j, th]
    h = 0.0
    for g in range(n_groups):
        p = acc[g]
        if p > 0:
            h -= p * math.log(p)
    return h / math.log(n_groups) * fp[FP_SCALE]


@njit(cache=True, inline="always")
def _update(bel, parent, child, j, rows, s, action, floor):
    """belief.update of ``bel[parent, j]`` into ``bel[child, j]`` (min_prob 1e-6)."""
    n = bel.shape[2]
    lik_floor = floor / 3
    total = 0.0
    for th in range(n):
        p = bel[parent, j, th] * ((1.0 - floor) * rows[s, th, action] + lik_floor)
        bel[child, j, th] = p
        total += p
    if not total > 0 or math.isnan(total):
        for th in range(n):
            bel[child, j, th] = 1.0 / n
        return
    total2 = 0.0
    for th in range(n):
        p = max(bel[child, j, th] / total, 1e-6)
        bel[child, j, th] = p
        total2 += p
    for th in range(n):
        bel[child, j, th] = bel[child, j, th] / total2


@njit(cache=True, inline="always")
def _init_node(ints, na, q, uns, child, rs, leafv, node, r, term, coll):
    """A fresh node (the ``_Tree`` arrays it writes passed one by one)."""
    ints[node, C_TERM] = term
    ints[node, C_COLL] = coll
    ints[node, C_HIT] = 0
    ints[node, C_VISITS] = 0
    ints[node, C_NUNS] = 5
    ints[node, C_CUMS] = 0
    for a in range(5):
        na[node, a] = 0
        q[node, a] = 0.0
        uns[node, a] = a
    for k in range(child.shape[1]):
        child[node, k] = -1
    rs[node] = r
    leafv[node] = np.nan


@njit(cache=True)
def _k_marginal(m, t, node, j, acc):
    """planner.voi.k_marginal of opponent ``j``'s belief at ``node`` into ``acc``."""
    acc[:] = 0.0
    for th in range(m.ip[IP_NTHETA]):
        acc[m.theta_group[th]] += t.bel[node, j, th]


@njit(cache=True)
def _mixed_value(m, idx, acc):
    """planner.voi.mixed_value: max_a sum_k acc[k] Q_{k+1}(idx, a)."""
    mixed = -math.inf
    for a in range(m.qe.shape[2]):
        x = 0.0
        for k in range(m.ip[IP_NGROUPS]):
            x += acc[k] * np.float64(m.qe[k, idx, a])
        if x > mixed:
            mixed = x
    return mixed


@njit(cache=True)
def _node_weight(m, t, node, acc):
    """MCTS._node_weight: the largest VPI of the opponents at ``node`` (planner.voi.vpi,
    the same arithmetic in the same order) over one period's cost, capped at 1."""
    n_a = m.qe.shape[2]
    best = 0.0
    for j in range(m.ip[IP_NOPP]):
        idx = _opp_index(m.ip, m.lat_lookup, m.opp, t.ints, t.hx, t.hv, node, j)
        _k_marginal(m, t, node, j, acc)
        informed = 0.0
        for k in range(m.ip[IP_NGROUPS]):
            top = -math.inf
            for a in range(n_a):
                qv = np.float64(m.qe[k, idx, a])
                if qv > top:
                    top = qv
            informed += acc[k] * top
        v = max(informed - _mixed_value(m, idx, acc), 0.0)
        if v > best:
            best = v
    step = abs(m.fp[FP_STEP_R])
    return min(1.0, best / step) if step > 0 else 1.0


@njit(cache=True)
def _pair_leaf(m, t, node, acc):
    """MCTS._pair_value: the lowest over the opponents of max_a sum_k p(k) Q_{k+1}(s, a)
    at ``node`` (planner.voi.mixed_value, the same arithmetic in the same order)."""
    worst = math.inf
    for j in range(m.ip[IP_NOPP]):
        _k_marginal(m, t, node, j, acc)
        idx = _opp_index(m.ip, m.lat_lookup, m.opp, t.ints, t.hx, t.hv, node, j)
        mixed = _mixed_value(m, idx, acc)
        if mixed < worst:
            worst = mixed
    return worst


@njit(cache=True)
def _forced_braking(m, ex, ev, hx, hv):
    """grid.forced_braking of the ego at (``ex``, ``ev``) and the humans ``hx``/``hv``."""
    fp = m.fp
    car = fp[FP_CAR_LENGTH]
    best = -1
    for i in range(hx.shape[0]):
        if m.lanes[i] == 1 and ex - hx[i] >= car and (best < 0 or hx[i] > hx[best]):
            best = i
    if best < 0:
        return 0.0
    gap = (ex - hx[best] - car) * fp[FP_CELL]
    dv = (hv[best] - ev) * fp[FP_SPEED_UNIT]
    b = 0.0
    if dv > 0.0:
        room = gap - fp[FP_STANDSTILL]
        if room <= 0.0:
            return FORCED_BRAKING_CAP
        b = dv * dv / (2.0 * room)
    headway = fp[FP_COURTESY_HEADWAY]
    if headway > 0.0:
        if gap <= 0.0:
            return FORCED_BRAKING_CAP
        want = fp[FP_STANDSTILL] + headway * hv[best] * fp[FP_SPEED_UNIT]
        if gap < want:
            b = max(b, fp[FP_COURTESY_ACCEL] * ((want / gap) ** 2 - 1.0))
    return min(b, FORCED_BRAKING_CAP)


@njit(cache=True, inline="always")
def _memo_slot(key, stamp, gen, ints, hx, hv, node):
    """The slot of ``node``'s state in the forecast memo (``_Memo.key``, ``stamp``), and
    whether it holds that state's value from search ``gen``."""
    n = hx.shape[1]
    h = np.int64(ints[node, C_EX]) & _HASH_MASK
    h = (h * _HASH_MUL + ints[node, C_EV]) & _HASH_MASK
    h = (h * _HASH_MUL + ints[node, C_ELAT]) & _HASH_MASK
    h = (h * _HASH_MUL + ints[node, C_D]) & _HASH_MASK
    for i in range(n):
        h = (h * _HASH_MUL + hx[node, i]) & _HASH_MASK
        h = (h * _HASH_MUL + hv[node, i]) & _HASH_MASK
    s = (h ^ (h >> 17)) & (stamp.shape[0] - 1)
    if stamp[s] != gen:
        return s, False
    if (
        key[s, 0] != ints[node, C_EX]
        or key[s, 1] != ints[node, C_EV]
        or key[s, 2] != ints[node, C_ELAT]
        or key[s, 3] != ints[node, C_D]
    ):
        return s, False
    for i in range(n):
        if key[s, 4 + i] != hx[node, i] or key[s, 4 + n + i] != hv[node, i]:
            return s, False
    return s, True


@njit(cache=True, inline="always")
def _memo_put(key, val, stamp, gen, ints, hx, hv, node, s, value):
    """Keep ``value`` as the forecast leaf of ``node``'s state in slot ``s``."""
    key[s, 0] = ints[node, C_EX]
    key[s, 1] = ints[node, C_EV]
    key[s, 2] = ints[node, C_ELAT]
    key[s, 3] = ints[node, C_D]
    n = hx.shape[1]
    for i in range(n):
        key[s, 4 + i] = hx[node, i]
        key[s, 4 + n + i] = hv[node, i]
    val[s] = value
    stamp[s] = gen


@njit(cache=True)
def run_rollouts(m, t, fm, count):
    """Up to ``count`` rollouts (MCTS._rollout from the root, each in the loop's body: a
    kernel of its own would count references to every model and tree array per call);
    returns how many ran (fewer when the node pool or the uniform blocks could run out in
    the next one: the caller makes room)."""
    ip = m.ip
    fp = m.fp
    horizon = ip[IP_H]
    n_opp = ip[IP_NOPP]
    n_joint = ip[IP_NJOINT]
    c_uct = fp[FP_C]
    ints = t.ints
    ubuf = t.ubuf
    uns = t.uns
    q = t.q
    na = t.na
    cums = t.cums
    children = t.child
    rs = t.r
    leafv = t.leafv
    hx = t.hx
    hv = t.hv
    bel = t.bel
    ent = t.ent
    rkey = fm.rkey
    rval = fm.rval
    opp = m.opp
    lat_lookup = m.lat_lookup
    qh = m.qh
    lams = m.lams
    theta_group = m.theta_group
    ego_dv = m.ego_dv
    human_dv = m.human_dv
    moved = m.moved
    lat_next = m.lat_next
    lat_reach = m.lat_reach
    lanes = m.lanes
    need = m.need
    path = np.empty(horizon + 1, np.int64)
    path_a = np.empty(horizon + 1, np.int64)
    oa = np.empty(max(n_opp, 1), np.int64)
    acts = np.empty(max(ip[IP_NH], 1), np.int64)
    acc = np.empty(max(ip[IP_NGROUPS], 1), np.float64)
    st = t.state
    cap = t.ints.shape[0]
    n_blocks = t.ubuf.shape[0]
    done = 0
    while done < count:
        if st[S_COUNT] + horizon > cap or st[S_BLOCK] + horizon + 1 >= n_blocks:
            break
        node = st[S_ROOT]
        depth = 0
        while depth < horizon and ints[node, C_TERM] == 0:
            if st[S_UI] >= _REFILL_AT:
                st[S_BLOCK] += 1
                st[S_UI] = 0
            blk = st[S_BLOCK]
            nu = ints[node, C_NUNS]
            if nu > 0:
                j = int(ubuf[blk, st[S_UI]] * nu)
                st[S_UI] += 1
                a = uns[node, j]
                for k in range(j, nu - 1):
                    uns[node, k] = uns[node, k + 1]
                ints[node, C_NUNS] = nu - 1
            else:
                logn = math.log(ints[node, C_VISITS])
                a = 0
                best = -np.inf
                for k in range(_N_EGO):
                    s = q[node, k] + c_uct * math.sqrt(logn / na[node, k])
                    if s > best:
                        best = s
                        a = k
            if ints[node, C_CUMS] == 0:
                _opponent_cums(
                    ip, lat_lookup, opp, qh, lams, ints, hx, hv, bel, cums, rkey, rval, node
                )
            code = 0
            for j in range(n_opp):
                x = ubuf[blk, st[S_UI]]
                st[S_UI] += 1
                if x < cums[node, j, 0]:
                    o = 0
                elif x < cums[node, j, 1]:
                    o = 1
                else:
                    o = 2
                oa[j] = o
                code = code * 3 + o
            key = a * n_joint + code
            child = children[node, key]
            if child < 0:  # MCTS._expand: a new child under (a, oa)
                c = st[S_COUNT]
                st[S_COUNT] = c + 1
                acts[:] = _KEEP_H
                for j in range(n_opp):
                    acts[opp[j]] = oa[j]
                ex = ints[node, C_EX]
                ev = ints[node, C_EV]
                elat = ints[node, C_ELAT]
                x1, v1, lat1, d1, reward, collision, merged, failed = _step(
                    ip,
                    fp,
                    ego_dv,
                    human_dv,
                    moved,
                    lat_next,
                    lat_reach,
                    lanes,
                    need,
                    ex,
                    ev,
                    elat,
                    ints[node, C_D],
                    hx,
                    hv,
                    node,
                    a,
                    acts,
                    hx,
                    hv,
                    c,
                )
                ints[c, C_EX] = x1
                ints[c, C_EV] = v1
                ints[c, C_ELAT] = lat1
                ints[c, C_D] = d1
                floor = fp[FP_FLOOR]
                gated = ip[IP_GATE] != 0
                ego_ok = True
                if gated:
                    if max(elat, lat1) < ip[IP_NUDGE]:
                        ego_ok = False
                    elif ip[IP_GATE_OVERLAP] != 0:
                        ego_ok = lat1 * fp[FP_LAT_UNIT] <= fp[FP_Y_IN]
                    else:
                        ego_ok = elat < ip[IP_MERGE]
                car = fp[FP_CAR_LENGTH]
                for j in range(n_opp):
                    upd = ego_ok
                    if gated and ego_ok:
                        i = opp[j]
                        dx = hx[node, i] - ex
                        near = dx < car if ip[IP_GATE_ALONGSIDE] != 0 else dx <= -car
                        upd = near and (ip[IP_GATE_SLOWER] != 0 or hv[node, i] >= ev)
                    if upd:
                        slot = _node_rows(
                            ip, lat_lookup, opp, qh, lams, ints, hx, hv, rkey, rval, node, j
                        )
                        _update(bel, node, c, j, rval, slot, oa[j], floor)
                    else:
                        for th in range(bel.shape[2]):
                            bel[c, j, th] = bel[node, j, th]
                s0 = 0.0
                s1 = 0.0
                for j in range(n_opp):
                    e = _k_entropy(ip, fp, theta_group, bel, c, j, acc)
                    ent[c, j] = e
                    s0 += ent[node, j]
                    s1 += e
                gain = s0 - s1
                if ip[IP_NODE_VPI] != 0:
                    gain = _node_weight(m, t, node, acc) * gain
                r = reward + fp[FP_PHI] * gain
                if fp[FP_COURTESY] > 0.0 and elat < ip[IP_MERGE]:
                    if ip[IP_COURTESY_OVERLAP] != 0:
                        charged = lat1 * fp[FP_LAT_UNIT] > fp[FP_Y_IN]
                    else:
                        charged = lat1 >= ip[IP_NUDGE]
                    if charged:
                        brake = _forced_braking(m, x1, v1, hx[c], hv[c])
                        r -= fp[FP_COURTESY] * max(brake - fp[FP_COURTESY_FREE], 0.0)
                term = 1 if (collision or merged or failed) else 0
                _init_node(ints, na, q, uns, children, rs, leafv, c, r, term, 1 if collision else 0)
                child = c
                children[node, key] = child
            path[depth] = node
            path_a[depth] = a
            node = child
            depth += 1
        path[depth] = node
        ret = 0.0
        if depth == horizon and ints[node, C_TERM] == 0:
            # a function of the node's state and this search's constants: computed once per
            # node and search (``search`` clears the memo)
            ret = leafv[node]
            if math.isnan(ret):
                ret = m.leaf[ints[node, C_ELAT], ints[node, C_EV]]
                if ip[IP_RSS] != 0 and ip[IP_FORECAST] > 0:
                    gen = st[S_GEN]
                    ms, hit = _memo_slot(fm.key, fm.stamp, gen, ints, hx, hv, node)
                    if hit:
                        ret = fm.val[ms]
                    else:
                        ret = _forecast_leaf(m, t, node, ret)
                        _memo_put(fm.key, fm.val, fm.stamp, gen, ints, hx, hv, node, ms, ret)
                leafv[node] = ret
            if ip[IP_PAIR_LEAF] != 0:
                ret = min(ret, _pair_leaf(m, t, node, acc))
        elif ints[node, C_COLL] != 0:
            ret = fp[FP_LAGR]
            for i in range(depth):
                ints[path[i], C_HIT] |= 1 << path_a[i]
        gamma = fp[FP_GAMMA]
        for i in range(depth - 1, -1, -1):
            n = path[i]
            a = path_a[i]
            ret = rs[path[i + 1]] + gamma * ret
            ints[n, C_VISITS] += 1
            k = na[n, a] + 1
            na[n, a] = k
            q[n, a] += (ret - q[n, a]) / k
            if ip[IP_MAXB] == 1 or (ip[IP_MAXB] == 2 and i == 1):
                ret = -np.inf
                for b in range(_N_EGO):
                    if na[n, b] > 0 and q[n, b] > ret:
                        ret = q[n, b]
        done += 1
    return done


@njit(cache=True)
def root_entropies(m, t, node):
    """Entropies of the beliefs at ``node`` (after the caller wrote them)."""
    acc = np.empty(max(m.ip[IP_NGROUPS], 1), np.float64)
    for j in range(m.ip[IP_NOPP]):
        t.ent[node, j] = _k_entropy(m.ip, m.fp, m.theta_group, t.bel, node, j, acc)


@njit(cache=True)
def _outcome_p(t, node, code, n_opp):
    """outcome_probability of the joint action ``code`` (first opponent most
    significant) at ``node``."""
    p = 1.0
    div = 1
    for _ in range(n_opp - 1):
        div *= 3
    for j in range(n_opp):
        o = (code // div) % 3
        div //= 3
        lo = t.cums[node, j, 0]
        hi = t.cums[node, j, 1]
        p *= lo if o == 0 else (hi - lo if o == 1 else 1.0 - hi)
    return p


@njit(cache=True)
def _step_risk(m, t, node, a):
    """MCTS._step_risk: probability that ego action ``a`` collides in the next step."""
    n_opp = m.ip[IP_NOPP]
    nh = m.ip[IP_NH]
    acts = np.empty(max(nh, 1), np.int64)
    acts[:] = _KEEP_H
    nhx = np.empty((1, max(nh, 1)), np.int32)
    nhv = np.empty((1, max(nh, 1)), np.int32)
    ints = t.ints
    total = 0.0
    for code in range(m.ip[IP_NJOINT]):
        p = _outcome_p(t, node, code, n_opp)
        if p <= 0.0:
            continue
        div = m.ip[IP_NJOINT] // 3
        for j in range(n_opp):
            acts[m.opp[j]] = (code // div) % 3
            div //= 3
        out = _step(
            m.ip,
            m.fp,
            m.ego_dv,
            m.human_dv,
            m.moved,
            m.lat_next,
            m.lat_reach,
            m.lanes,
            m.need,
            ints[node, C_EX],
            ints[node, C_EV],
            ints[node, C_ELAT],
            ints[node, C_D],
            t.hx,
            t.hv,
            node,
            a,
            acts,
            nhx,
            nhv,
            0,
        )
        if out[5]:
            total += p
    return total


@njit(cache=True)
def action_risk(m, t, node, a, depth):
    """MCTS._action_risk (with MCTS._node_risk of each child inlined)."""
    ints = t.ints
    if not (ints[node, C_HIT] >> a) & 1:
        return 0.0
    n_joint = m.ip[IP_NJOINT]
    n_opp = m.ip[IP_NOPP]
    horizon = m.ip[IP_H]
    kids = np.empty(n_joint, np.int64)
    codes = np.empty(n_joint, np.int64)
    n_kids = 0
    for code in range(n_joint):  # children in creation (= index) order
        ch = t.child[node, a * n_joint + code]
        if ch < 0:
            continue
        k = n_kids
        while k > 0 and kids[k - 1] > ch:
            kids[k] = kids[k - 1]
            codes[k] = codes[k - 1]
            k -= 1
        kids[k] = ch
        codes[k] = code
        n_kids += 1
    num = 0.0
    den = 0.0
    for i in range(n_kids):
        ch = kids[i]
        p = _outcome_p(t, node, codes[i], n_opp)
        if ints[ch, C_COLL] != 0:
            risk = 1.0
        elif ints[ch, C_TERM] != 0 or depth + 1 >= horizon or ints[ch, C_HIT] == 0:
            risk = 0.0
        else:
            clean = False
            for b in range(_N_EGO):
                if t.na[ch, b] > 0 and not (ints[ch, C_HIT] >> b) & 1:
                    clean = True
            if clean:
                risk = 0.0
            else:
                risk = np.inf
                tried = False
                for b in range(_N_EGO):
                    if t.na[ch, b] > 0:
                        tried = True
                        risk = min(risk, action_risk(m, t, ch, b, depth + 1))
                if not tried:
                    risk = 0.0
                for u in range(ints[ch, C_NUNS]):
                    if risk <= 0.0:
                        break
                    risk = min(risk, _step_risk(m, t, ch, t.uns[ch, u]))
        num += p * risk
        den += p
    return num / den if den > 0 else 0.0


@njit(cache=True)
def compact(t, keep):
    """Move the subtree under the root to the front of the pool, keeping the nodes'
    order; returns the new node count. ``keep``: scratch (int64, pool size)."""
    st = t.state
    root = st[S_ROOT]
    count = st[S_COUNT]
    keep[:count] = -1
    keep[root] = 0
    new = 0
    # children have larger indices than parents: one ascending pass finds the subtree
    for n in range(root, count):
        if keep[n] < 0:
            continue
        keep[n] = new
        new += 1
        for c in range(t.child.shape[1]):
            ch = t.child[n, c]
            if ch >= 0:
                keep[ch] = 0
    for n in range(root, count):
        dst = keep[n]
        if dst < 0:
            continue
        t.ints[dst] = t.ints[n]
        t.na[dst] = t.na[n]
        t.uns[dst] = t.uns[n]
        t.hx[dst] = t.hx[n]
        t.hv[dst] = t.hv[n]
        t.r[dst] = t.r[n]
        t.q[dst] = t.q[n]
        t.bel[dst] = t.bel[n]
        t.ent[dst] = t.ent[n]
        t.cums[dst] = t.cums[n]
        t.leafv[dst] = t.leafv[n]
        for c in range(t.child.shape[1]):
            ch = t.child[n, c]
            t.child[dst, c] = keep[ch] if ch >= 0 else -1
    st[S_ROOT] = 0
    st[S_COUNT] = new
    return new


# --------------------------------------------------------------------- Python side
def _new_tree(capacity: int, n_humans: int, n_opp: int, n_theta: int, ubuf, state) -> _Tree:
    """An empty pool (uninitialised: ``_init_node`` and an expansion write every field a
    node uses, the cumulative probabilities once its flag says so)."""
    n_joint = 3**n_opp
    return _Tree(
        np.empty((capacity, C_SIZE), np.int32),
        np.empty((capacity, _N_EGO), np.int32),
        np.empty((capacity, _N_EGO), np.int8),
        np.empty((capacity, n_humans), np.int32),
        np.empty((capacity, n_humans), np.int32),
        np.empty((capacity, _N_EGO * n_joint), np.int32),
        np.empty(capacity, np.float64),
        np.empty((capacity, _N_EGO), np.float64),
        np.empty((capacity, n_opp, n_theta), np.float64),
        np.empty((capacity, n_opp), np.float64),
        np.empty((capacity, n_opp, 2), np.float64),
        np.empty(capacity, np.float64),
        ubuf,
        state,
    )


def _new_memo(n_humans: int, n_theta: int, rows: _Memo | None = None) -> _Memo:
    """An empty forecast memo (no slot stamped by a search: searches count from 1) for
    ``n_humans``, with the policy rows of ``rows`` (valid for the tables) or empty ones."""
    return _Memo(
        np.empty((_MEMO_SLOTS, 4 + 2 * n_humans), np.int32),
        np.empty(_MEMO_SLOTS, np.float64),
        np.zeros(_MEMO_SLOTS, np.int64),
        np.full(_ROWS_SLOTS, -1, np.int64) if rows is None else rows.rkey,
        np.empty((_ROWS_SLOTS, n_theta, 3), np.float64) if rows is None else rows.rval,
    )


def _grown(t: _Tree, capacity: int) -> _Tree:
    """``t`` with a pool of ``capacity`` nodes (the nodes in use copied)."""
    n = int(t.state[S_COUNT])
    out = _new_tree(capacity, t.hx.shape[1], t.bel.shape[1], t.bel.shape[2], t.ubuf, t.state)
    for name in _NODE_FIELDS:
        getattr(out, name)[:n] = getattr(t, name)[:n]
    return out


class CompiledMCTS:
    """The search tree over one set of opponents, compiled (module docstring); the same
    interface and results as ``planner.mcts.MCTS``."""

    #: Nodes of a fresh pool (allocated uninitialised, so its pages are only touched as
    #: nodes are created: a pool this size grows only after ~10^5 rollouts); the pool
    #: grows (or is compacted) to leave room for at least ``room_rollouts`` more
    #: rollouts; uniform blocks held at a time.
    initial_capacity = 1 << 18
    room_rollouts = 256
    n_blocks = _N_BLOCKS

    def __init__(
        self,
        grid: GridConfig,
        policies: PolicyTable,
        config: MctsConfig | None = None,
        rng: np.random.Generator | None = None,
        gate: Gate | None = None,
    ):
        self.grid = grid
        self.gate = gate
        self.cfg = config or MctsConfig()
        self.policies = policies
        self.space: PairSpace = policies.tables.space
        self.rng = rng if rng is not None else np.random.default_rng(0)
        tables = policies.tables
        self._qh = np.ascontiguousarray(
            np.stack([tables.human[k] for k in range(1, tables.k_max + 1)]), dtype=np.float32
        )
        self._qe = np.ascontiguousarray(
            np.stack([tables.ego[k + 1] for k in range(1, tables.k_max + 1)]), dtype=np.float32
        )
        self._lams = np.asarray(policies.lambdas, dtype=np.float64)
        groups = bl.k_groups(policies.thetas)
        self._theta_group = np.zeros(len(policies.thetas), np.int64)
        for gi, members in enumerate(groups):
            self._theta_group[list(members)] = gi
        self._n_groups = len(groups)
        cfg = self.cfg
        target = grid.lat_target_units
        n_v = grid.v_max + 1
        self._lat_next = np.array(
            [
                [[lateral_target(grid, lat, a, v) for v in range(n_v)] for a in range(_N_EGO)]
                for lat in range(target + 1)
            ],
            dtype=np.int64,
        )
        g, step_reward = cfg.gamma, grid.ego_step_reward
        self._room = np.array(grid.cells_to_merge, np.int64)
        self._leaf = np.array(
            [
                [
                    step_reward * sum(g**k for k in range(n - 1)) if cfg.leaf_value else 0.0
                    for n in row
                ]
                for row in grid.steps_to_merge
            ],
            dtype=np.float64,
        )
        self._moved = np.arange(n_v, dtype=np.int64)  # cells per period at each speed step
        self._lat_reach = np.array(grid.lat_reach, dtype=np.float64)
        self._lat_lookup = np.asarray(self.space.lat_lookup, dtype=np.int64)
        n_blocks = max(self.n_blocks, self.cfg.horizon + 3)  # a rollout spans <= H blocks
        self._ubuf = np.empty((n_blocks, _BLOCK), np.float64)
        for b in range(n_blocks):
            self._ubuf[b] = self.rng.random(_BLOCK)
        self._state = np.zeros(5, np.int64)
        self._model: _Model | None = None
        self._tree: _Tree | None = None
        self._memo = _new_memo(0, len(policies.thetas))
        self._has_root = False
        self._ids: tuple[str, ...] = ()
        self._lanes: tuple[int, ...] = ()
        self._opp: tuple[int, ...] = ()
        self._pending: int | None = None
        self._keep: np.ndarray | None = None
        _load_kernels(tables)

    # ----------------------------------------------------------------- public API
    @property
    def tree(self) -> _Tree:
        """The node pool (built by the first search)."""
        assert self._tree is not None, "no search has built the node pool yet"
        return self._tree

    def search(
        self,
        state: GridState,
        opponents: tuple[str, ...],
        beliefs: dict[str, bl.Belief],
        budget: Budget,
        info_weight: float = 1.0,
    ) -> SearchResult:
        """Run rollouts from ``state`` until the budget is spent; pick the best action
        (``info_weight`` as in ``MCTS.search``)."""
        clock = time.perf_counter
        t0 = clock()
        reused = self._try_reuse(state, opponents)
        if not reused:
            self._new_root(state, opponents, beliefs)
        m, t = self._model, self.tree
        assert m is not None  # set by _new_root
        m.fp[FP_PHI] = self.cfg.phi * info_weight
        root = int(t.state[S_ROOT])
        if self.cfg.gap_forecast > 0 and (state.sensed is not None or m.far_x.shape[0]):
            far = sensed_far(state, int(t.ints[root, C_EX]))
            m.ip[IP_FAR_REAR], m.ip[IP_FAR_FRONT], m.ip[IP_FAR_H] = sensed_tails(self.grid, state)
            m = self._model = m._replace(
                far_x=np.array([x for x, _ in far], np.int64),
                far_v=np.array([v for _, v in far], np.int64),
            )
        match = self.cfg.forecast_match and self.cfg.gap_forecast > 0
        m.ip[IP_MATCH_V] = stream_speed(state) if match else -1
        # a matching lane change's target, v_des where the lane is empty (a reused subtree
        # keeps the transitions of the search that grew it, as in the Python engine)
        stream = stream_speed(state)
        m.ip[IP_LC_V] = stream if stream >= 0 else self.grid.v_des
        for j, v in enumerate(opponents):
            t.bel[root, j] = beliefs[v]
        root_entropies(m, t, root)
        # leaf values hold for this search's constants (the stream speed, the sensed
        # vehicles): cleared (a reused root is a level down, so its leaves are new nodes
        # anyway; this keeps the memo right if reuse ever keeps a root)
        t.leafv[: int(t.state[S_COUNT])] = np.nan
        t.state[S_GEN] += 1  # and the forecast memo (its slots stamped by an earlier one)
        deadline = None if budget.seconds is None else t0 + budget.seconds
        left = budget.rollouts
        done = 0
        batch = 32
        while left is None or left > 0:
            if deadline is not None and clock() >= deadline:
                break
            # a rollout budget alone runs in one call (it returns early to make room)
            want = left if deadline is None else batch if left is None else min(batch, left)
            tb = clock()
            got = run_rollouts(m, t, self._memo, want)
            if got < want:
                if deadline is not None and clock() + self._room_seconds() >= deadline:
                    break  # making room would overrun the time budget
                self._make_room()
                t = self.tree
            done += got
            if left is not None:
                left -= got
            if deadline is not None and got:
                now = clock()
                per = max((now - tb) / got, 1e-9)
                # about _BATCH_SECONDS, at most half the time left, at most twice the last
                aim = min(_BATCH_SECONDS, (deadline - now) / 2)
                batch = max(1, min(2 * batch, 4096, int(aim / per)))
        root = int(t.state[S_ROOT])
        na = t.na[root]
        q = t.q[root]
        visits = tuple(int(x) for x in na)
        values = tuple(float(q[a]) if na[a] else math.nan for a in range(_N_EGO))
        tried = [a for a in range(_N_EGO) if na[a]]
        best = max(tried, key=lambda a: q[a], default=int(EgoAction.KEEP))
        risks: tuple[float, ...] = (math.nan,) * _N_EGO
        chosen = best
        if self.cfg.delta is not None and tried:
            risks = tuple(
                float(action_risk(m, t, root, a, 0)) if na[a] else math.nan for a in range(_N_EGO)
            )
            chosen = constrained_choice(tried, q, risks, self.cfg.delta)
        return SearchResult(
            EgoAction(chosen),
            values,
            visits,
            done,
            clock() - t0,
            reused,
            int(t.ints[root, C_VISITS]),
            risks,
            chosen != best,
        )

    def advance(self, ego_action: int, opponent_actions: tuple[int, ...]) -> None:
        """Remember the child reached by a real step; ``search`` reuses it if it matches."""
        self._pending = None
        if not self._has_root:
            return
        n_opp = len(self._opp)
        if len(opponent_actions) != n_opp or not all(0 <= o <= 2 for o in opponent_actions):
            return
        code = 0
        for o in opponent_actions:
            code = code * 3 + int(o)
        t = self.tree
        child = int(t.child[int(t.state[S_ROOT]), int(ego_action) * 3**n_opp + code])
        self._pending = child if child >= 0 else None

    def reset(self) -> None:
        self._has_root = False
        self._pending = None

    # ----------------------------------------------------------------- tree set-up
    def _model_for(self, n_humans: int, n_opp: int) -> _Model:
        grid, cfg, gate = self.grid, self.cfg, self.gate
        ip = np.zeros(IP_SIZE, np.int64)
        ip[IP_H] = cfg.horizon
        ip[IP_NOPP] = n_opp
        ip[IP_NH] = n_humans
        ip[IP_NTHETA] = len(self.policies.thetas)
        ip[IP_NLAM] = len(self._lams)
        ip[IP_NGROUPS] = self._n_groups
        ip[IP_MERGE] = grid.merge_units
        ip[IP_NUDGE] = grid.nudge_units
        ip[IP_VMAX] = grid.v_max
        ip[IP_VDES] = grid.v_des
        ip[IP_GATE] = gate is not None
        ip[IP_GATE_OVERLAP] = gate is not None and gate.until == "overlap"
        ip[IP_GATE_ALONGSIDE] = gate is not None and gate.alongside
        ip[IP_GATE_SLOWER] = gate is not None and gate.slower
        ip[IP_WINDOW] = self.space.window
        ip[IP_NV] = self.space.n_v
        ip[IP_NREL] = self.space.n_rel
        ip[IP_ND] = self.space.n_d
        ip[IP_NJOINT] = 3**n_opp
        ip[IP_MAXB] = BACKUPS.index(cfg.backup)  # 0: mean, 1: every node, 2: depth 1
        ip[IP_NODE_VPI] = cfg.node_vpi
        ip[IP_PAIR_LEAF] = cfg.pair_leaf
        ip[IP_RSS] = cfg.rss_abort
        ip[IP_FORECAST] = cfg.gap_forecast
        ip[IP_MATCH_V] = -1  # set per search (MctsConfig.forecast_match)
        ip[IP_MATCH_EITHER] = cfg.forecast_either
        ip[IP_MATCH_SLOW] = cfg.forecast_slow
        ip[IP_COURTESY_OVERLAP] = cfg.courtesy_overlap
        ip[IP_LC_MATCH] = grid.ego_matches
        ip[IP_LC_V] = grid.v_des  # set per search (the root's stream speed)
        ip[IP_RSS_RESUME] = cfg.rss_resume
        fp = np.zeros(FP_SIZE, np.float64)
        fp[FP_GAMMA] = cfg.gamma
        fp[FP_C] = cfg.c_uct
        fp[FP_PHI] = cfg.phi
        fp[FP_FLOOR] = cfg.likelihood_floor
        fp[FP_LAGR] = -cfg.lagrangian if cfg.delta is not None else 0.0
        fp[FP_SCALE] = 1.0 / max(n_opp, 1)
        fp[FP_LAT_UNIT] = grid.lat_unit
        fp[FP_Y_IN] = grid.y_enter_target
        fp[FP_Y_OUT] = grid.y_leave_ego
        fp[FP_CONTACT] = grid.contact_cells
        fp[FP_D_FAIL] = grid.d_fail_cells
        fp[FP_STEP_R] = grid.ego_step_reward
        fp[FP_COLL_R] = grid.ego_collision_reward
        fp[FP_FAIL_R] = grid.ego_fail_reward
        fp[FP_CAR_LENGTH] = grid.car_cells
        fp[FP_SPEED_UNIT] = grid.speed_unit
        fp[FP_CELL] = grid.cell
        rss = cfg.grid_rss
        fp[FP_RSS_EGO_REACTION] = rss.ego_reaction
        fp[FP_RSS_EGO_BRAKE] = rss.ego_brake
        fp[FP_RSS_LEAD_BRAKE] = rss.lead_brake_max
        fp[FP_RSS_HUMAN_REACTION] = rss.human_reaction
        fp[FP_RSS_HUMAN_ACCEL] = rss.human_accel
        fp[FP_RSS_HUMAN_BRAKE] = rss.human_brake
        fp[FP_RSS_MARGIN] = rss.margin + rss.rounding * 0.5 * grid.cell
        fp[FP_RSS_DV] = rss.rounding * 0.5 * grid.speed_unit
        fp[FP_RSS_FOLLOWER_GAP] = rss.follower_gap
        fp[FP_RSS_FOLLOWER_HEADWAY] = rss.follower_headway
        fp[FP_RSS_MARGIN_RESUME] = (rss.margin + rss.hysteresis) + rss.rounding * 0.5 * grid.cell
        fp[FP_RSS_MIN_CLOSING] = cfg.min_closing
        fp[FP_COURTESY] = cfg.courtesy
        fp[FP_COURTESY_FREE] = cfg.courtesy_free
        fp[FP_STANDSTILL] = grid.standstill_gap
        fp[FP_COURTESY_HEADWAY] = cfg.courtesy_headway
        fp[FP_COURTESY_ACCEL] = cfg.courtesy_accel
        return _Model(
            ip,
            fp,
            self._lat_next,
            self._lat_reach,
            self._moved,
            self._leaf,
            self._lat_lookup,
            np.asarray(grid.ego_dv, np.int64),
            np.asarray(HUMAN_DV, np.int64),
            self._qh,
            self._qe,
            self._lams,
            self._theta_group,
            np.asarray(self._lanes, np.int64),
            np.asarray(self._opp, np.int64),
            np.zeros(0, np.int64),
            np.zeros(0, np.int64),
            self._room,
            _need_table(fp, grid.v_max + 1),
        )

    def _new_root(self, state: GridState, opponents, beliefs) -> None:
        ids = tuple(h.vid for h in state.humans)
        missing = [v for v in opponents if v not in ids]
        if missing:
            raise ValueError(f"opponents {missing} are not humans of the state")
        if not 0 <= state.ego_lat <= self.grid.lat_target_units:
            raise ValueError(
                f"ego_lat must be in 0..{self.grid.lat_target_units}, got {state.ego_lat}"
            )
        self._ids = ids
        self._lanes = tuple(h.lane for h in state.humans)
        self._opp = tuple(ids.index(v) for v in opponents)
        n_h, n_opp, n_theta = len(ids), len(opponents), len(self.policies.thetas)
        self._model = self._model_for(n_h, n_opp)
        ip = self._model.ip
        ip[IP_TAIL_REAR], ip[IP_TAIL_FRONT], ip[IP_TAIL_H] = (-1, -1, 0)
        ip[IP_FAR_REAR], ip[IP_FAR_FRONT], ip[IP_FAR_H] = (-1, -1, 0)
        if self.cfg.gap_forecast > 0:  # the stream past the window
            ip[IP_TAIL_REAR], ip[IP_TAIL_FRONT], ip[IP_TAIL_H] = root_tails(self.grid, state)
        t = self._tree
        if t is None or t.hx.shape[1] != n_h or t.bel.shape[1] != n_opp:
            cap = self.initial_capacity if t is None else t.ints.shape[0]
            t = _new_tree(cap, n_h, n_opp, n_theta, self._ubuf, self._state)
            self._tree = t
            # the forecast memo's keys have the new number of humans; the rows stay valid
            self._memo = _new_memo(n_h, n_theta, self._memo)
        self._state[S_COUNT] = 1
        self._state[S_ROOT] = 0
        _init_node(t.ints, t.na, t.q, t.uns, t.child, t.r, t.leafv, 0, 0.0, 0, 0)
        t.ints[0, C_EX] = 0
        t.ints[0, C_EV] = state.ego_v
        t.ints[0, C_ELAT] = state.ego_lat
        t.ints[0, C_D] = state.obstacle_d
        t.hx[0] = [h.x for h in state.humans]
        t.hv[0] = [h.v for h in state.humans]
        self._has_root = True
        self._pending = None

    def _try_reuse(self, state: GridState, opponents) -> bool:
        node = self._pending
        self._pending = None
        if node is None:
            return False
        t = self.tree
        ints = t.ints[node]
        if ints[C_TERM]:
            return False
        if tuple(self._ids[i] for i in self._opp) != tuple(opponents):
            return False
        if (int(ints[C_EV]), int(ints[C_ELAT]), int(ints[C_D])) != (
            state.ego_v,
            state.ego_lat,
            state.obstacle_d,
        ):
            return False
        ex = int(ints[C_EX])
        w = self.grid.window_cells
        have = {
            vid: (int(x) - ex, int(v), lane)
            for vid, x, v, lane in zip(self._ids, t.hx[node], t.hv[node], self._lanes, strict=True)
            if abs(int(x) - ex) <= w
        }
        seen = {h.vid: (h.x, h.v, h.lane) for h in state.humans}
        if have != seen:
            return False
        self._state[S_ROOT] = node
        return True

    def _room_seconds(self) -> float:
        """A bound on the time (s) ``_make_room`` may take: copying the nodes in use into
        fresh memory at 0.5 GB/s (0.6 GB/s measured, page faults included) if the pool
        is full (new uniform blocks cost next to nothing)."""
        t = self.tree
        count = int(t.state[S_COUNT])
        if count + self.cfg.horizon * self.room_rollouts <= t.ints.shape[0]:
            return 0.0
        per_node = sum(getattr(t, f)[0].nbytes for f in _NODE_FIELDS)
        return count * per_node / 0.5e9

    def _make_room(self) -> None:
        """Fresh uniform blocks and nodes for at least one more rollout."""
        st = self._state
        b = int(st[S_BLOCK])
        n_blocks = self._ubuf.shape[0]
        if b + self.cfg.horizon + 1 >= n_blocks:
            keep = n_blocks - b
            self._ubuf[:keep] = self._ubuf[b:].copy()
            for i in range(keep, n_blocks):
                self._ubuf[i] = self.rng.random(_BLOCK)
            st[S_BLOCK] = 0
        t = self.tree
        cap = t.ints.shape[0]
        need = self.cfg.horizon * self.room_rollouts
        if int(st[S_COUNT]) + need > cap and int(st[S_ROOT]) > 0:
            if self._keep is None or self._keep.shape[0] < cap:
                self._keep = np.empty(cap, np.int64)
            compact(t, self._keep)
        if int(st[S_COUNT]) + need > cap:
            self._tree = _grown(t, max(2 * cap, int(st[S_COUNT]) + need))


def make_tree(
    grid: GridConfig,
    policies: PolicyTable,
    config: MctsConfig | None = None,
    rng: np.random.Generator | None = None,
    gate: Gate | None = None,
) -> MCTS | CompiledMCTS:
    """The search tree of the engine ``config.engine`` ("compiled" or "python")."""
    config = config or MctsConfig()
    cls = CompiledMCTS if config.engine == "compiled" else MCTS
    return cls(grid, policies, config, rng, gate)


_KERNELS_LOADED = False


def _load_kernels(tables: QTables) -> None:
    """Load (or compile) the kernels once per process, when the first tree is built, so
    that a first search with a time budget does not spend it loading them."""
    global _KERNELS_LOADED
    if not _KERNELS_LOADED:
        _KERNELS_LOADED = True
        warm_up(tables)


def warm_up(tables: QTables) -> float:
    """Compile (or load from the on-disk cache) every kernel of the engine with a small
    search and a compaction; returns the seconds it took."""
    t0 = time.perf_counter()
    policies = PolicyTable(tables, (1.0,))
    tree = CompiledMCTS(tables.cfg, policies, MctsConfig(), None, Gate())
    state = GridState(3, 1, 40, (Human("a", -3, 3), Human("b", 6, 3)))
    beliefs = {v: bl.uniform(len(policies.thetas)) for v in ("a", "b")}
    tree.search(state, ("a", "b"), beliefs, Budget(rollouts=200))
    t = tree.tree
    compact(t, np.empty(t.ints.shape[0], np.int64))
    return time.perf_counter() - t0
