"""Value of information at the root: how much knowing each opponent's level k is worth.

The information-gain bonus (``MctsConfig.phi``) pays for learning who will yield. It
is worth paying for only where the answer can change the ego's choice. Under the
hypothesis that a human is level k, the ego's best response is the level-(k+1) ego of
the pair game (``QTables.ego[k + 1]``, value iteration against the greedy level-k
human), so for one opponent with k-marginal p(k) the expected value of perfect
information at the root is

    VPI = sum_k p(k) max_a Q_{k+1}(s, a) - max_a sum_k p(k) Q_{k+1}(s, a)  (>= 0),

zero when every hypothesis has the same best action (or the belief is certain). The
planner scales phi at the root by a weight in [0, 1] from it (``PlannerConfig.voi``):

- ``"off"``: 1 (the bonus everywhere, the planner before this option);
- ``"choice"``: 1 if some opponent's hypotheses disagree on the best ego action, else 0;
- ``"vpi"``: the largest VPI over the opponents in units of one decision period's cost
  (``|GridConfig.ego_step_reward|``), capped at 1: learning is worth the full bonus
  once it may save the ego a period;
- ``"vpi-node"``: the same weight at every node of the tree, from the node's state and
  beliefs, on the gain of each step out of it (``MctsConfig.node_vpi``): the search
  pays for information where, further on, it could change the ego's choice.
"""

from __future__ import annotations

import math

from planner import belief as bl
from planner.grid import GridState
from planner.levelk import QTables

#: Values of ``PlannerConfig.voi``.
VOI_MODES = ("off", "choice", "vpi", "vpi-node")


def vpi(qs, pk) -> float:
    """E_k[max_a Q_k(a)] - max_a E_k[Q_k(a)] (>= 0) for the ego's action values ``qs[k]``
    under each level and the k-marginal ``pk``. The compiled engine repeats this
    arithmetic in this order (``mcts_compiled._node_weight``)."""
    informed = 0.0
    for p, q in zip(pk, qs, strict=True):
        informed += p * max(float(x) for x in q)
    return max(informed - mixed_value(qs, pk), 0.0)


def mixed_value(qs, pk) -> float:
    """max_a E_k[Q_k(a)]: the ego's value when it must act before it knows the level (the
    second term of ``vpi``, in the same arithmetic; ``mcts_compiled._pair_leaf``)."""
    mixed = -math.inf
    for a in range(len(qs[0])):
        x = 0.0
        for p, q in zip(pk, qs, strict=True):
            x += p * float(q[a])
        if x > mixed:
            mixed = x
    return mixed


def k_marginal(belief: bl.Belief, groups) -> list[float]:
    """P(k) per level group, summed in index order."""
    out = []
    for g in groups:
        p = 0.0
        for i in g:
            p += belief[i]
        out.append(p)
    return out


def ego_rows(tables: QTables, index: int) -> list:
    """The ego's action values at pair state ``index`` against each human level 1..k_max."""
    return [tables.ego[k + 1][index] for k in range(1, tables.k_max + 1)]


def opponent_vpi(
    tables: QTables, state: GridState, vid: str, belief: bl.Belief, groups
) -> tuple[float, bool]:
    """(VPI in reward units, whether the hypotheses' best ego actions differ) of human
    ``vid`` of ``state`` under ``belief`` (its k-marginal from ``groups``, levels 1..)."""
    h = next(h for h in state.humans if h.vid == vid)
    qs = ego_rows(
        tables, tables.space.index(state.ego_lat, state.ego_v, h.x, h.v, state.obstacle_d)
    )
    best = [int(q.argmax()) for q in qs]
    return vpi(qs, k_marginal(belief, groups)), len(set(best)) > 1


def info_weight(
    mode: str,
    tables: QTables,
    state: GridState,
    opponents: tuple[str, ...],
    beliefs: dict[str, bl.Belief],
    groups,
) -> float:
    """The weight (0..1) of the information bonus at the root under ``mode``."""
    if mode in ("off", "vpi-node") or not opponents:
        return 1.0
    got = [opponent_vpi(tables, state, v, beliefs[v], groups) for v in opponents]
    if mode == "choice":
        return 1.0 if any(differs for _, differs in got) else 0.0
    return weight_of(max(v for v, _ in got), tables.cfg.ego_step_reward)


def weight_of(value: float, step_reward: float) -> float:
    """A VPI (reward units) as a weight: in units of one period's cost, capped at 1."""
    step = abs(step_reward)
    return min(1.0, value / step) if step > 0 else 1.0
