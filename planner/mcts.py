"""Monte Carlo tree search with an information-gain reward (the paper's Algorithm 1).

Nodes hold the grid state, the belief over each opponent's (k, lambda), visit counts
and per-ego-action values. A rollout descends to depth H: unsampled ego actions first
(at random), then UCT; opponents' actions are sampled from the belief-weighted ql-k
policy, other humans keep their speed. Children are keyed by (ego action, opponent
actions); a new child's belief is the Bayes update on the opponents' actions, and its
reward is r + phi * gain. The gain is the drop, averaged over the opponents, of the
entropy of each one's k-marginal normalised by ln(k_max) (``belief.k_entropy``): it
counts what decides the merge (who yields), not lambda; it is at most 1 per step, and
along any path the discounted gains telescope to at most the root's normalised entropy
(<= 1), so a rollout's information bonus is at most phi <= PHI_MAX, half the collision
penalty. After a real step, the child matching what happened becomes the root.

**Chance constraint** (issue 9; ``MctsConfig.delta``): the root action is chosen among
those whose estimated probability of a collision within the horizon is at most delta.
The estimate of an action is the probability, under the belief-weighted opponent model
(each sampled outcome weighted by its exact model probability, over the outcomes the
search expanded), that a collision follows *whatever the ego does afterwards*: at every
later node the ego takes its least risky visited action (an RSS-style "proper response
exists" reading; the ego re-plans every step under the same constraint); an action a
node has not tried yet counts by the collision probability of its next step alone
(``step_raw`` over every joint opponent action). Averaging over
the tree policy instead would charge an action with the exploratory continuations UCT
tries (a lane change into a human two steps later), so that nearly every action would
exceed a 1 % limit. Rollouts that end in a collision flag their path (a bit per ego
action), and the risk pass after the search only descends into flagged subtrees, so it
costs little. If no action meets the limit, the least risky one is taken.
"""

from __future__ import annotations

import gc
import itertools
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from planner import belief as bl
from planner import voi
from planner.budget import Budget
from planner.fields import check_fields
from planner.gates import Gate, ego_can_influence, human_can_be_influenced
from planner.grid import (
    EGO_ACTIONS,
    EgoAction,
    GridConfig,
    GridState,
    HumanAction,
    forced_braking,
    forecast_leaf,
    root_tails,
    sensed_far,
    sensed_tails,
    step_raw,
    stream_speed,
)
from planner.pairspace import PairSpace
from planner.policy import PolicyTable
from planner.rss import SafetyConfig

_KEEP = int(HumanAction.KEEP)
_N_EGO = len(EGO_ACTIONS)


#: Values of ``MctsConfig.engine``.
ENGINES = ("compiled", "python")
#: Values of ``MctsConfig.backup``.
BACKUPS = ("mean", "max", "max1")

#: Largest information-gain weight: half the ego's collision penalty (20), so that the
#: information bonus of a whole rollout (at most phi, see ``MCTS``) cannot buy a collision.
PHI_MAX = 10.0


@dataclass(frozen=True)
class MctsConfig:
    """Search parameters: horizon H (steps), discount, info-gain weight phi (0..PHI_MAX),
    UCT c."""

    horizon: int = 4
    gamma: float = 0.9
    # Information-gain weight: PHI_MAX = 10, chosen with the in-tree belief gate
    # (PlannerConfig.gate_in_tree) on tuning seeds: of phi = 1, 5, 10 the one whose ql-k
    # ego's beliefs point the right way most often (direction check, min of yielders and
    # aggressors: 43 / 78 / 81%), among those with no more collisions and timeouts than
    # phi = 0 and a paired time to merge no longer (configs/gate_phi_tuning.yaml;
    # results/history/README.md, "phi with the in-tree gate"). Ungated at phi = 1 before.
    phi: float = 10.0
    c_uct: float = 10.0
    likelihood_floor: float = 0.05
    # Value of an unmerged leaf at depth H: the discounted step costs of the fewest steps
    # the ego still needs to merge on its own (GridConfig.steps_to_merge, an optimistic
    # bound). Without it a slow ego sees no merge within H = 4 steps whatever it does
    # (from rest it needs 6: speed first, then sideways), so every action ties and a
    # standing ego never starts. False: the paper's plain truncation (leaf value 0).
    leaf_value: bool = True
    # Chance constraint (issue 9): the largest estimated probability of a collision
    # within the horizon that a chosen root action may have (module docstring); None
    # switches it off (the paper's unconstrained choice).
    delta: float | None = 0.01
    # Lagrangian weight on a collision inside the search (issue 9; CC-POMCP's multiplier,
    # held fixed): a rollout that ends in a collision returns -lagrangian on top of the
    # collision reward, so the values of the actions that lead *toward* a constrained
    # choice already count its risk (a wait beside a gap that stays too risky is worth
    # less than dropping back to open it). Only with delta set.
    lagrangian: float = 0.0
    # Search engine: "compiled" (planner.mcts_compiled, the default) or "python" (this
    # module's MCTS, the reference); equal seeds and rollout budgets give the same tree.
    engine: str = "compiled"
    # What a node passes up to its parent's action value: "mean", the return of the
    # rollout that went through it (the paper's UCT); "max", its best visited action's
    # value (the ego takes its best action at every later step; opponents' outcomes are
    # still averaged as sampled). With "mean" an action whose subtrees have not been
    # explored yet is charged with the exploratory continuations tried in them (a lane
    # change into the stream one step after speeding up), so a standing ego beside
    # traffic, where no continuation can collide, rarely starts (issue 25). "max1" (the
    # default): only the root's children pass their best value up (deeper nodes pass the
    # rollout's), so a root action is judged by the best the ego can do one step later.
    # Chosen on seeds 1000-1019 with PlannerConfig.nudge_backup = "mean" (the search at
    # the nudge keeps the mean; results/history/README.md, issue 25).
    backup: str = "max1"
    # Weight each step's information gain by the value of perfect information at the
    # node it leaves (planner.voi, "vpi-node"): learning counts only where it could
    # change the ego's choice. False: the gain as it is.
    node_vpi: bool = False
    # Value of an unmerged leaf at depth H against the opponents (issue 33): the lower of
    # ``leaf_value``'s bound and, for each opponent, the ego's pair-game value against it
    # (``QTables.ego[k + 1]`` at the leaf's pair state, max over the ego's actions of its
    # belief-weighted Q: planner.voi.mixed_value), the hardest opponent's. The pair game
    # sees past the horizon: a gap that opens only if the ego first matches the stream's
    # speed, a lane end that comes before a human will let it in. False: the bound alone.
    pair_leaf: bool = False
    # The grid's lane change as the co-simulation's safety layer lets it go (issue 33):
    # a crossing that starts (or goes on, the body still in its own lane) while a
    # target-lane human is closer than its RSS gap is aborted toward the nudge
    # (planner.rss, grid.step_raw), so a merge into a faster stream must first match its
    # speed. False: the grid's contact test alone (a cut-in a human cannot brake for is
    # planned, and the layer holds the ego at the nudge). On by default with
    # ``gap_forecast`` (chosen on tuning seeds, results/tuning/rss_forecast/sensed/); off
    # for a planner with ``safety`` false (no layer to predict).
    rss_abort: bool = True
    # With ``rss_abort``: only target-lane humans that close in on the ego at least this
    # fast (m/s: a human behind faster than the ego by it, one ahead slower by it) make
    # the grid abort a crossing; slower closings are left to the contact test and the
    # gap filter, as without ``rss_abort``. None: every human within its RSS gap.
    rss_min_closing: float | None = None
    # With ``rss_abort``: a lane change the grid aborts for a human inside its RSS gap at the
    # step's start still starts within the step where the gap (with the layer's
    # hysteresis) is open at its end, as the layer resumes a held lane change in SUMO when
    # its gap opens (grid.step_raw's ``rss_resume``). False: held for the whole step.
    rss_resume: bool = False
    # The RSS parameters the grid predicts the safety layer with (``rss_abort``): the
    # layer's own for the planner's episodes (the option ``rss_human_brake`` sets both).
    rss: SafetyConfig = SafetyConfig()
    # With ``rss_abort``: the grid's allowance for its own rounding in those RSS checks
    # (SafetyConfig.rounding, which this sets): this fraction of half a cell off every gap
    # and of half a speed step on every closing speed. A state rounded to 3 m cells and
    # 3 m/s steps can look a safe gap where the layer measures an unsafe one, and the ego
    # then kept pace beside a gap the layer never let it take (onramp_100, tuning seeds).
    # 0: the rounded state as it is.
    rss_rounding: float = 0.0
    # With ``rss_abort``: an unmerged leaf at depth H is valued as waiting for the first
    # RSS gap of a constant-speed forecast up to this many periods ahead, or failing where
    # the ego's lane ends first (planner.grid.forecast_leaf), so the search sees the
    # stream's tail (the target lane's vehicles sensed beyond the window, GridState.
    # sensed) and the road left; 0: the steps-to-merge bound alone. Alone (the window's
    # humans only) it did not stop the dense stream's timeouts; with the sensed vehicles
    # and the road a merge needs (GridConfig.cells_to_merge) it did (results/tuning/
    # rss_forecast/).
    gap_forecast: int = 20
    # With ``gap_forecast``: the forecast leaf's ego speeds up toward the target-lane
    # stream's speed (planner.grid.stream_speed, the root's; one ACCEL step a period, up to
    # the grid's v_max, never slowing) instead of keeping its speed, so a crossing the
    # layer would refuse at a speed below the stream's is not valued as a gap (onramp_100:
    # an ego 6 m/s below a 20 m/s stream). False: the constant-speed forecast. No effect
    # without ``gap_forecast``.
    forecast_match: bool = True
    # With ``forecast_match``: the leaf is the better of the matching forecast and the
    # constant-speed one (the ego may still stand back and let a gapless stream pass, as
    # in dense_stream, where the matching forecast alone timed out on tuning seeds). On by
    # default with ``forecast_match`` (chosen on tuning seeds, results/tuning/
    # forecast_match/: onramp_100 2 -> 0 timeouts of 40, 9.52 -> 8.50 s).
    forecast_either: bool = True
    # With ``forecast_match``: the matching forecast also slows an ego faster than the
    # stream toward its speed (its DECEL step a period), so ``forecast_either``'s better of
    # two forecasts is offered to an ego above the stream as to one below it (with the
    # speeding-up forecast alone, an ego below the stream is valued the more hopefully,
    # and beside an aggressive dense stream it held back at the nudge instead of driving
    # on ahead: dense_stream tuning seed 1013, 13.6 -> 36.2 s). False: never slowing.
    forecast_slow: bool = False
    # Courtesy (issue 33, MOBIL's politeness in the search's reward): each step the ego
    # ends signalling or crossing (offset at or past the nudge, not merged before it) is
    # charged this many decision periods per m/s^2 by which the braking it forces on the
    # target-lane human behind it (planner.grid.forced_braking) exceeds ``courtesy_free``
    # m/s^2, so a merge that fits the stream is worth more than one that forces it open.
    # 0: off (the follower's braking costs the ego nothing).
    courtesy: float = 0.0
    courtesy_free: float = 1.0
    # With ``courtesy``: the follower's forced braking also counts the IDM's gap term
    # (planner.grid.forced_braking) with this desired time headway (s) and
    # ``courtesy_accel`` (m/s^2, the humans' vType accel): an IDM human brakes for a short
    # gap even behind an ego faster than it. 0: the kinematic braking alone.
    courtesy_headway: float = 0.0
    courtesy_accel: float = 2.0
    # With ``courtesy``: only the steps that end with the ego's body over the target lane's
    # line are charged (an IDM human reacts to the ego once its body overlaps its lane; a
    # yielding one's answer to the signal is its own choice). False: every step at or past
    # the nudge.
    courtesy_overlap: bool = False

    def __post_init__(self) -> None:
        check_fields(
            "MctsConfig",
            {
                "horizon": self.horizon >= 1,
                "gamma": 0 < self.gamma <= 1,
                "phi": 0 <= self.phi <= PHI_MAX,
                "c_uct": self.c_uct >= 0,
                "likelihood_floor": 0 <= self.likelihood_floor < 1,
                "delta": self.delta is None or 0 <= self.delta < 1,
                "lagrangian": self.lagrangian >= 0,
                "engine": self.engine in ENGINES,
                "backup": self.backup in BACKUPS,
                "gap_forecast": self.gap_forecast >= 0,
                "rss_rounding": self.rss_rounding >= 0,
                "courtesy": self.courtesy >= 0,
                "courtesy_free": self.courtesy_free >= 0,
                "courtesy_headway": self.courtesy_headway >= 0,
                "courtesy_accel": self.courtesy_accel >= 0,
            },
        )
        if self.gap_forecast > 0 and not self.rss_abort:
            raise ValueError("MctsConfig: gap_forecast needs rss_abort (it forecasts the RSS gap)")

    @property
    def grid_rss(self) -> SafetyConfig:
        """The RSS parameters the grid's checks use: ``rss`` with ``rss_rounding``."""
        return replace(self.rss, rounding=self.rss_rounding)

    @property
    def min_closing(self) -> float:
        """``rss_min_closing`` as the grid's checks take it (m/s; -inf: every human)."""
        return -math.inf if self.rss_min_closing is None else self.rss_min_closing


def courtesy_charged(grid: GridConfig, cfg: MctsConfig, lat0: int, lat1: int) -> bool:
    """Whether ``MctsConfig.courtesy`` charges a step from offset ``lat0`` to ``lat1``
    (lat units): the ego not merged before it and, at its end, its body over the target
    lane's line (``courtesy_overlap``) or its offset at or past the nudge."""
    if lat0 >= grid.merge_units:
        return False
    if cfg.courtesy_overlap:
        return lat1 * grid.lat_unit > grid.y_enter_target
    return lat1 >= grid.nudge_units


@dataclass(frozen=True)
class SearchResult:
    """What a search returns. values/visits/risks are indexed by EgoAction (nan =
    unvisited); ``risks`` is each root action's estimated collision probability (all nan
    without the chance constraint); ``constrained``: the constraint changed the choice."""

    action: EgoAction
    values: tuple[float, ...]
    visits: tuple[int, ...]
    rollouts: int
    seconds: float
    reused: bool
    root_visits: int
    risks: tuple[float, ...] = (math.nan,) * _N_EGO
    constrained: bool = False


def constrained_choice(
    tried: Sequence[int], q: Sequence[float], risks: Sequence[float], delta: float | None
) -> int:
    """The chance constraint's root choice among the ``tried`` actions: the best-valued
    one (``q``) whose estimated risk is at most ``delta``; if there is none, the least
    risky one (ties: the better value). ``delta`` None: the best-valued one."""
    feasible = [a for a in tried if delta is None or risks[a] <= delta]
    if feasible:
        return max(feasible, key=lambda a: q[a])
    return min(tried, key=lambda a: (risks[a], -q[a]))


def outcome_probability(cums, oa) -> float:
    """Model probability of the opponents' joint action ``oa`` (ACCEL, DECEL, KEEP as
    0, 1, 2) at a node whose cumulative opponent probabilities are ``cums``."""
    p = 1.0
    for (lo, hi), o in zip(cums, oa, strict=True):
        p *= lo if o == 0 else (hi - lo if o == 1 else 1.0 - hi)
    return p


class _Node:
    __slots__ = (
        "ego_x",
        "ego_v",
        "ego_lat",
        "obstacle_d",
        "human_x",
        "human_v",
        "terminal",
        "collided",
        "collided_actions",
        "beliefs",
        "entropies",
        "reward",
        "node_visits",
        "action_visits",
        "action_values",
        "children",
        "unsampled",
        "policy_rows",
        "cum_probs",
    )

    def __init__(
        self,
        ego_x: int,
        ego_v: int,
        ego_lat: int,
        obstacle_d: int,
        human_x: tuple[int, ...],
        human_v: tuple[int, ...],
        terminal: bool,
        beliefs: tuple[bl.Belief, ...],
        entropies: tuple[float, ...],
        reward: float,
        collided: bool = False,
    ):
        self.ego_x = ego_x
        self.ego_v = ego_v
        self.ego_lat = ego_lat
        self.obstacle_d = obstacle_d
        self.human_x = human_x
        self.human_v = human_v
        self.terminal = terminal
        self.collided = collided  # this node was reached by a collision
        # bit a: a rollout through (this node, ego action a) collided
        self.collided_actions = 0
        self.beliefs = beliefs
        self.entropies = entropies
        self.reward = reward  # of the step into this node, with the information gain
        self.node_visits = 0
        self.action_visits = [0] * _N_EGO
        self.action_values = [0.0] * _N_EGO
        self.children: dict = {}
        self.unsampled = list(range(_N_EGO))
        # Filled on the first visit (MCTS._opponent_rows): per opponent its policy rows
        # and the cumulative probabilities of (ACCEL, DECEL); Any keeps the hot path bare.
        self.policy_rows: Any = None
        self.cum_probs: Any = None


class _Uniforms:
    """Blocks of uniform draws from one numpy Generator (cheap per draw, reproducible)."""

    __slots__ = ("rng", "buf", "i")

    def __init__(self, rng: np.random.Generator):
        self.rng = rng
        self.buf: list[float] = []
        self.i = 0
        self.refill()

    def refill(self) -> None:
        self.buf = self.rng.random(4096).tolist()
        self.i = 0


class MCTS:
    """The search tree over one set of opponents. See the module docstring."""

    def __init__(
        self,
        grid: GridConfig,
        policies: PolicyTable,
        config: MctsConfig | None = None,
        rng: np.random.Generator | None = None,
        gate: Gate | None = None,
    ):
        self.grid = grid
        #: in-tree belief updates only where the real observer updates (planner.gates);
        #: None: at every simulated step
        self.gate = gate
        self.cfg = config or MctsConfig()
        self.policies = policies
        self.space: PairSpace = policies.tables.space
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self._u = _Uniforms(self.rng)
        self._root: _Node | None = None
        self._ids: tuple[str, ...] = ()
        self._lanes: tuple[int, ...] = ()
        self._tails: tuple[int, int, int] = (-1, -1, 0)  # grid.stream_tails of the root
        self._far: tuple[tuple[int, int], ...] = ()  # the state's sensed, in the tree's frame
        self._far_tails: tuple[int, int, int] = (-1, -1, 0)  # grid.sensed_tails of the state
        self._match_v = -1  # the forecast leaf's target speed (MctsConfig.forecast_match)
        self._stream_v = -1  # the root's target-lane stream speed (GridConfig.lane_change_speed)
        self._opp: tuple[int, ...] = ()
        self._pending: _Node | None = None
        self._groups = bl.k_groups(policies.thetas)
        self._info_scale = 1.0  # 1 / number of opponents of the current root
        self._phi = self.cfg.phi  # the information-gain weight of the current search
        self._lagrangian = -self.cfg.lagrangian if self.cfg.delta is not None else 0.0
        self._max_backup = BACKUPS.index(self.cfg.backup)
        self._rss = self.cfg.grid_rss if self.cfg.rss_abort else None
        self._rss_closing = self.cfg.min_closing
        self._rss_resume = (
            replace(self._rss, margin=self._rss.margin + self._rss.hysteresis)
            if self._rss is not None and self.cfg.rss_resume
            else None
        )
        tables = policies.tables
        self._ego_q = tuple(tables.ego[k + 1] for k in range(1, tables.k_max + 1))
        g, step = self.cfg.gamma, grid.ego_step_reward
        #: leaf value per [lat][v]: n steps to merge cost step * (1 + g + ... + g^(n-2))
        self._leaf = tuple(
            tuple(
                step * sum(g**t for t in range(n - 1)) if self.cfg.leaf_value else 0.0 for n in row
            )
            for row in grid.steps_to_merge
        )

    # ----------------------------------------------------------------- public API
    def search(
        self,
        state: GridState,
        opponents: tuple[str, ...],
        beliefs: dict[str, bl.Belief],
        budget: Budget,
        info_weight: float = 1.0,
    ) -> SearchResult:
        """Run rollouts from ``state`` until the budget is spent; pick the best action.
        ``info_weight`` (0..1) scales phi for the nodes this search expands (those of a
        reused subtree keep the rewards they were made with; ``planner.voi``)."""
        t0 = time.perf_counter()
        self._phi = self.cfg.phi * info_weight
        reused = self._try_reuse(state, opponents)
        if not reused:
            self._new_root(state, opponents, beliefs)
        root = self._root
        assert root is not None  # set by _new_root or kept by _try_reuse
        if self.cfg.gap_forecast > 0:  # the forecast leaf's view past the window
            self._far = sensed_far(state, root.ego_x)
            self._far_tails = sensed_tails(self.grid, state)
        match = self.cfg.forecast_match and self.cfg.gap_forecast > 0
        self._match_v = stream_speed(state) if match else -1
        self._stream_v = stream_speed(state)  # a matching lane change's target (a reused
        # subtree keeps the transitions of the search that grew it)
        if reused:
            root.beliefs = tuple(beliefs[v] for v in opponents)
            root.entropies = self._entropies(root.beliefs)
        deadline = None if budget.seconds is None else t0 + budget.seconds
        max_r = budget.rollouts
        done = 0
        clock = time.perf_counter
        rollout = self._rollout
        # The tree holds no reference cycles (refcounting frees it), and a cyclic-GC pass
        # over its nodes mid-search costs tens of ms, so the collector is paused while the
        # search runs; the deferred pass then happens in the caller, after the budget.
        gc_was_on = gc.isenabled()
        gc.disable()
        try:
            while True:
                if max_r is not None and done >= max_r:
                    break
                if deadline is not None and clock() >= deadline:
                    break
                rollout(root)
                done += 1
            visits = tuple(root.action_visits)
            values = tuple(
                root.action_values[a] if root.action_visits[a] else math.nan for a in range(_N_EGO)
            )
            tried = [a for a in range(_N_EGO) if root.action_visits[a]]
            best = max(tried, key=lambda a: root.action_values[a], default=int(EgoAction.KEEP))
            risks: tuple[float, ...] = (math.nan,) * _N_EGO
            chosen = best
            if self.cfg.delta is not None and tried:
                risks = tuple(
                    self._action_risk(root, a, 0) if root.action_visits[a] else math.nan
                    for a in range(_N_EGO)
                )
                chosen = constrained_choice(tried, root.action_values, risks, self.cfg.delta)
            return SearchResult(
                EgoAction(chosen),
                values,
                visits,
                done,
                clock() - t0,
                reused,
                root.node_visits,
                risks,
                chosen != best,
            )
        finally:
            if gc_was_on:
                gc.enable()

    def advance(self, ego_action: int, opponent_actions: tuple[int, ...]) -> None:
        """Remember the child reached by a real step; ``search`` reuses it if it matches."""
        self._pending = None
        if self._root is None:
            return
        key = (int(ego_action), tuple(int(a) for a in opponent_actions))
        self._pending = self._root.children.get(key)

    def reset(self) -> None:
        self._root = None
        self._pending = None

    # ----------------------------------------------------------------- tree set-up
    def _new_root(self, state: GridState, opponents, beliefs) -> None:
        self._ids = tuple(h.vid for h in state.humans)
        self._lanes = tuple(h.lane for h in state.humans)
        self._tails = root_tails(self.grid, state) if self.cfg.gap_forecast > 0 else (-1, -1, 0)
        missing = [v for v in opponents if v not in self._ids]
        if missing:
            raise ValueError(f"opponents {missing} are not humans of the state")
        self._opp = tuple(self._ids.index(v) for v in opponents)
        self._info_scale = 1.0 / max(len(opponents), 1)
        bs = tuple(beliefs[v] for v in opponents)
        self._root = _Node(
            0,
            state.ego_v,
            state.ego_lat,
            state.obstacle_d,
            tuple(h.x for h in state.humans),
            tuple(h.v for h in state.humans),
            False,
            bs,
            self._entropies(bs),
            0.0,
        )
        self._pending = None

    def _try_reuse(self, state: GridState, opponents) -> bool:
        node = self._pending
        self._pending = None
        if node is None or node.terminal:
            return False
        if tuple(self._ids[i] for i in self._opp) != tuple(opponents):
            return False
        if (node.ego_v, node.ego_lat, node.obstacle_d) != (
            state.ego_v,
            state.ego_lat,
            state.obstacle_d,
        ):
            return False
        have = {
            vid: (x - node.ego_x, v, lane)
            for vid, x, v, lane in zip(
                self._ids, node.human_x, node.human_v, self._lanes, strict=True
            )
            if abs(x - node.ego_x) <= self.grid.window_cells
        }
        seen = {h.vid: (h.x, h.v, h.lane) for h in state.humans}
        if have != seen:
            return False
        self._root = node
        return True

    def _entropies(self, beliefs: tuple[bl.Belief, ...]) -> tuple[float, ...]:
        """Each opponent's normalised k-marginal entropy over the number of opponents."""
        g = self._groups
        s = self._info_scale
        return tuple(bl.k_entropy(b, g) * s for b in beliefs)

    # ----------------------------------------------------------------- chance constraint
    def _node_risk(self, node: _Node, depth: int) -> float:
        """Collision probability within the horizon from ``node`` when the ego takes its
        least risky visited action at every node (0 beyond the horizon or the tree)."""
        if node.collided:
            return 1.0
        if node.terminal or depth >= self.cfg.horizon or not node.collided_actions:
            return 0.0
        tried = [a for a in range(_N_EGO) if node.action_visits[a]]
        if any(not (node.collided_actions >> a) & 1 for a in tried):
            return 0.0  # an action none of whose rollouts collided
        best = min((self._action_risk(node, a, depth) for a in tried), default=0.0)
        for a in node.unsampled:  # untried here: judged by its next step alone
            if best <= 0.0:
                break
            best = min(best, self._step_risk(node, a))
        return best

    def _step_risk(self, node: _Node, a: int) -> float:
        """Probability, under the opponents' model at ``node``, that ego action ``a``
        collides in the next step (every joint opponent action, by ``step_raw``)."""
        total = 0.0
        acts = [_KEEP] * len(node.human_x)
        for oa in itertools.product(range(3), repeat=len(self._opp)):
            p = outcome_probability(node.cum_probs, oa)
            if p <= 0.0:
                continue
            for i, o in zip(self._opp, oa, strict=True):
                acts[i] = o
            out = self._step(node, a, acts)
            if out[7]:
                total += p
        return total

    def _action_risk(self, node: _Node, a: int, depth: int) -> float:
        """Collision probability within the horizon of ego action ``a`` at ``node``: the
        children's risks weighted by the model probability of the opponents' actions that
        lead to them, normalised over the expanded children."""
        if not (node.collided_actions >> a) & 1:
            return 0.0
        num = 0.0
        den = 0.0
        for (ca, oa), child in node.children.items():
            if ca != a:
                continue
            p = outcome_probability(node.cum_probs, oa)
            num += p * self._node_risk(child, depth + 1)
            den += p
        return num / den if den > 0 else 0.0

    # ----------------------------------------------------------------- hot path
    def _opponent_rows(self, node: _Node) -> None:
        idx = self.space.index
        rows = []
        cums = []
        for i, b in zip(self._opp, node.beliefs, strict=True):
            r = self.policies.rows(
                idx(
                    node.ego_lat,
                    node.ego_v,
                    node.human_x[i] - node.ego_x,
                    node.human_v[i],
                    node.obstacle_d,
                )
            )
            rows.append(r)
            p = bl.mixture(b, r)
            cums.append((p[0], p[0] + p[1]))
        node.policy_rows = rows
        node.cum_probs = cums

    def _rollout(self, root: _Node) -> None:
        cfg = self.cfg
        horizon = cfg.horizon
        gamma = cfg.gamma
        c = cfg.c_uct
        u = self._u
        path = []
        node = root
        depth = 0
        while depth < horizon and not node.terminal:
            if u.i >= 4000:
                u.refill()
            buf = u.buf
            if node.unsampled:
                j = int(buf[u.i] * len(node.unsampled))
                u.i += 1
                a = node.unsampled.pop(j)
            else:
                logn = math.log(node.node_visits)
                na = node.action_visits
                q = node.action_values
                a = 0
                best = -math.inf
                for k in range(_N_EGO):
                    s = q[k] + c * math.sqrt(logn / na[k])
                    if s > best:
                        best = s
                        a = k
            if node.cum_probs is None:
                self._opponent_rows(node)
            oa = []
            for lo, hi in node.cum_probs:
                x = buf[u.i]
                u.i += 1
                oa.append(0 if x < lo else (1 if x < hi else 2))
            key = (a, tuple(oa))
            child = node.children.get(key)
            if child is None:
                child = self._expand(node, a, oa)
                node.children[key] = child
            path.append((node, a, child.reward))
            node = child
            depth += 1
        ret = 0.0
        if depth == horizon and not node.terminal:
            ret = bound = self._leaf[node.ego_lat][node.ego_v]
            if self._rss is not None and self.cfg.gap_forecast > 0:
                args = (
                    self.grid,
                    self._rss,
                    node.ego_x,
                    node.ego_v,
                    node.ego_lat,
                    node.obstacle_d,
                    node.human_x,
                    node.human_v,
                    self._lanes,
                    self._rss_closing,
                    self.cfg.gap_forecast,
                    bound,
                    self.cfg.gamma,
                    self._tails,
                    self._far,
                    horizon,
                    self._far_tails,
                )
                top = min(self._match_v, self.grid.v_max)
                slow = self.cfg.forecast_slow
                if self._match_v < 0 or top == node.ego_v or (top < node.ego_v and not slow):
                    ret = forecast_leaf(*args)  # the matching forecast keeps the ego's speed
                else:
                    ret = forecast_leaf(*args, self._match_v, slow)
                    if self.cfg.forecast_either:  # or keeping its speed, if better
                        ret = max(ret, forecast_leaf(*args))
            if self.cfg.pair_leaf:
                ret = min(ret, self._pair_value(node))
        elif node.collided:  # flag the path for the chance constraint's risk pass
            ret = self._lagrangian
            for n, a, _ in path:
                n.collided_actions |= 1 << a
        best_up = self._max_backup  # 0: mean, 1: every node, 2: the root's children
        for i in range(len(path) - 1, -1, -1):
            n, a, r = path[i]
            ret = r + gamma * ret
            n.node_visits += 1
            k = n.action_visits[a] + 1
            n.action_visits[a] = k
            n.action_values[a] += (ret - n.action_values[a]) / k
            if best_up == 1 or (best_up == 2 and i == 1):
                na = n.action_visits
                q = n.action_values
                ret = max(q[b] for b in range(_N_EGO) if na[b])

    def _opponent_views(self, node: _Node) -> list[tuple[list[np.ndarray], list[float]]]:
        """Per opponent at ``node``: the ego's Q rows against each level at their pair
        state, and the k-marginal of its belief (planner.voi's inputs)."""
        idx = self.space.index
        out = []
        for i, b in zip(self._opp, node.beliefs, strict=True):
            s = idx(
                node.ego_lat,
                node.ego_v,
                node.human_x[i] - node.ego_x,
                node.human_v[i],
                node.obstacle_d,
            )
            out.append(([q[s] for q in self._ego_q], voi.k_marginal(b, self._groups)))
        return out

    def _pair_value(self, node: _Node) -> float:
        """The lowest over the opponents of the ego's pair-game value at ``node``
        (``MctsConfig.pair_leaf``); +inf without opponents."""
        worst = math.inf
        for qs, pk in self._opponent_views(node):
            worst = min(worst, voi.mixed_value(qs, pk))
        return worst

    def _node_weight(self, node: _Node) -> float:
        """The information weight at ``node``: its opponents' largest VPI (planner.voi)
        in units of one period's cost, capped at 1."""
        best = 0.0
        for qs, pk in self._opponent_views(node):
            best = max(best, voi.vpi(qs, pk))
        return voi.weight_of(best, self.grid.ego_step_reward)

    def _step(
        self, node: _Node, a: int, acts: Sequence[int]
    ) -> tuple[int, int, int, int, tuple[int, ...], tuple[int, ...], float, bool, bool, bool]:
        """grid.step_raw from ``node`` under ego action ``a`` and human actions ``acts``,
        with the search's RSS prediction (``rss_abort``)."""
        return step_raw(
            self.grid,
            node.ego_x,
            node.ego_v,
            node.ego_lat,
            node.obstacle_d,
            node.human_x,
            node.human_v,
            self._lanes,
            a,
            acts,
            self._rss,
            self._rss_closing,
            self._stream_v,
            self._rss_resume,
        )

    def _expand(self, node: _Node, a: int, oa: list[int]) -> _Node:
        acts = [_KEEP] * len(node.human_x)
        for i, ai in zip(self._opp, oa, strict=True):
            acts[i] = ai
        x1, v1, lat1, d1, hx1, hv1, reward, collision, merged, failed = self._step(node, a, acts)
        floor = self.cfg.likelihood_floor
        gate = self.gate
        if gate is None:
            beliefs = tuple(
                bl.update(b, rows, ai, floor)
                for b, rows, ai in zip(node.beliefs, node.policy_rows, oa, strict=True)
            )
        elif not ego_can_influence(self.grid, gate, node.ego_lat, lat1):
            beliefs = node.beliefs
        else:
            grid, ex, ev = self.grid, node.ego_x, node.ego_v
            beliefs = tuple(
                bl.update(b, rows, ai, floor)
                if human_can_be_influenced(grid, gate, node.human_x[i] - ex, node.human_v[i], ev)
                else b
                for i, b, rows, ai in zip(
                    self._opp, node.beliefs, node.policy_rows, oa, strict=True
                )
            )
        ents = self._entropies(beliefs)
        gain = sum(node.entropies) - sum(ents)
        if self.cfg.node_vpi:
            gain = self._node_weight(node) * gain
        r = reward + self._phi * gain
        cfg = self.cfg
        if cfg.courtesy > 0.0 and courtesy_charged(self.grid, cfg, node.ego_lat, lat1):
            b = forced_braking(
                self.grid, x1, v1, hx1, hv1, self._lanes, cfg.courtesy_headway, cfg.courtesy_accel
            )
            r -= cfg.courtesy * max(b - cfg.courtesy_free, 0.0)
        terminal = collision or merged or failed
        return _Node(x1, v1, lat1, d1, hx1, hv1, terminal, beliefs, ents, r, collision)
