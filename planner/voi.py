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
  once it may save the ego a period.
"""

from __future__ import annotations

from planner import belief as bl
from planner.grid import GridState
from planner.levelk import QTables

#: Values of ``PlannerConfig.voi``.
VOI_MODES = ("off", "choice", "vpi")


def opponent_vpi(
    tables: QTables, state: GridState, vid: str, belief: bl.Belief, groups
) -> tuple[float, bool]:
    """(VPI in reward units, whether the hypotheses' best ego actions differ) of human
    ``vid`` of ``state`` under ``belief`` (its k-marginal from ``groups``, levels 1..)."""
    h = next(h for h in state.humans if h.vid == vid)
    s = tables.space.index(state.ego_lat, state.ego_v, h.x, h.v, state.obstacle_d)
    pk = [sum(belief[i] for i in g) for g in groups]
    qs = [tables.ego[k + 1][s] for k in range(1, len(groups) + 1)]
    best = [int(q.argmax()) for q in qs]
    n_a = len(qs[0])
    mixed = max(sum(p * float(q[a]) for p, q in zip(pk, qs, strict=True)) for a in range(n_a))
    informed = sum(p * float(q.max()) for p, q in zip(pk, qs, strict=True))
    return max(informed - mixed, 0.0), len(set(best)) > 1


def info_weight(
    mode: str,
    tables: QTables,
    state: GridState,
    opponents: tuple[str, ...],
    beliefs: dict[str, bl.Belief],
    groups,
) -> float:
    """The weight (0..1) of the information bonus at the root under ``mode``."""
    if mode == "off" or not opponents:
        return 1.0
    got = [opponent_vpi(tables, state, v, beliefs[v], groups) for v in opponents]
    if mode == "choice":
        return 1.0 if any(differs for _, differs in got) else 0.0
    step = abs(tables.cfg.ego_step_reward)
    return min(1.0, max(vpi for vpi, _ in got) / step) if step > 0 else 1.0
