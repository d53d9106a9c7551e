"""The ql-k planner as an agent: beliefs across steps, opponent selection, MCTS.

Each decision step, ``act(state)``: (1) updates the belief of every target-lane human
seen in the previous and the current state that the ego could have influenced, from the
likelihood of its measured speed change;
(2) selects the opponents; (3) reuses the matching subtree or starts a fresh root;
(4) searches within the budget and returns a :class:`Decision`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from planner import belief as bl
from planner.budget import Budget
from planner.decision import Decision, DecisionInfo
from planner.gates import OBSERVE_UNTIL, Gate, ego_can_influence, human_can_be_influenced
from planner.grid import (
    EgoAction,
    GridConfig,
    GridState,
    Human,
    gap_wait,
    layer_rounded,
    target_lane_pairs,
)
from planner.levelk import QTables, load_or_build
from planner.mcts import BACKUPS, MctsConfig, SearchResult, constrained_choice
from planner.mcts_compiled import make_tree
from planner.opponents import select_opponents
from planner.policy import PolicyTable
from planner.voi import VOI_MODES, info_weight

#: Values of ``PlannerConfig.gap_filter``.
GAP_FILTERS = ("signal", "best", "off")


@dataclass(frozen=True)
class PlannerConfig:
    """Everything that defines a ql-k planner (units: s, m, m/s)."""

    grid: GridConfig = field(default_factory=GridConfig)
    mcts: MctsConfig = field(default_factory=MctsConfig)
    k_max: int = 2
    lambdas: tuple[float, ...] = (1.0, 3.0, 5.0)
    # Per decision; the paper's T = 1 s of wall clock (a rollout count is reproducible).
    budget: Budget = field(default_factory=lambda: Budget(seconds=1.0))
    # Spread (m/s) of a measured speed change around each action's (belief.OBS_SIGMA).
    obs_sigma: float = bl.OBS_SIGMA
    # Update beliefs from every decision period, not only where the ego could have
    # influenced the human (could_influence): for humans that are ql-k agents themselves.
    observe_all: bool = False
    # Last moment of an update (could_influence): "merged" (until the ego has merged) or
    # "overlap" (no period in which the ego's body entered the target lane: from then on
    # every driver brakes for it as for a leader; chosen on tuning seeds,
    # results/history/README.md).
    observe_until: str = "overlap"
    # Also update for humans alongside the ego (front less than a car length behind the
    # ego's front), not only for those behind it, in front of whom a cut-in lands.
    observe_alongside: bool = True
    # Also update for humans slower than the ego (grid speeds): the ego pulls away from
    # them, so the gap opens whatever they do and their speed change shows speed
    # tracking, not yielding (off: chosen on tuning seeds, results/history/README.md).
    observe_slower: bool = False
    # The search's in-tree belief updates follow the same gate (planner.gates), so the
    # information bonus rewards only what the real beliefs will learn; False: every
    # simulated step updates them (the planner before this option).
    gate_in_tree: bool = True
    # Decisions in a row that the ego may signal or cross (offset at or past the nudge,
    # not merged) with the information bonus; from the next one on it searches without
    # it (phi = 0, with ``nudge_backup``) until it is back in its lane (issue 25). A
    # human that does not react to the signal never gives the information the bonus
    # pays for, and the ego waited at the nudge for it up to 30 s (Table II, one_vehicle
    # seed 25). 0 (the bonus only while the ego approaches the nudge) chosen on seeds
    # 1000-1019 among 0..4, with the gap filter, and checked on Table I's tuning seeds
    # (results/history/README.md); None: always (the paper's planner).
    probe_patience: int | None = 0
    # Root filter (issue 25, one notion of a safe gap): where the state says a lane change
    # started now would be aborted at once (``GridState.gap_unsafe``, the co-simulation's
    # safety-layer check), the root does not start it: "signal" takes INDICATE instead
    # (what the layer's abort would have done: to the nudge at the same speed), "best"
    # the best-valued other action; both keep the chance constraint (gap_filtered).
    # "off": the search's choice as it is (the planner before it). "signal" chosen on
    # seeds 1000-1019 (aborts 0; "best" as fast; results/history/README.md).
    gap_filter: str = "signal"
    # The backup (MctsConfig.backup) of the search used from the nudge on (the second
    # tree, after probe_patience); None: the first tree's. "mean" (the default) beside
    # MctsConfig.backup = "max1": max1 gets a standing ego going, the mean lets it stop
    # at the nudge beside a stream that never yields (max1 in both trees timed out in 2
    # of 20 dense_stream tuning runs, this in none; results/history/README.md). A planner without
    # the bonus (phi = 0) then also searches with two trees.
    nudge_backup: str | None = "mean"
    # With MctsConfig.rss_abort: the search's root moves each window human that the
    # safety layer finds inside its RSS gap (GridState.unsafe, real positions and speeds)
    # but the rounded state does not up to two cells toward the ego, until the grid
    # agrees (planner.grid.layer_rounded); beliefs and the gap filter see the state as
    # mapped. False: the rounded state as it is, which can call safe a gap the layer
    # refuses (onramp_100 tuning seed 1043: the ego kept pace beside one to the timeout).
    # True chosen on tuning seeds 1018-1057 (onramp_100 aggressive humans: 8 -> 2 of 40
    # timeouts; 53 of 54 runs on nine other scenarios bit-identical).
    layer_rounding: bool = True
    # How many cells ``layer_rounding`` may move a human toward the ego (planner.grid.
    # layer_rounded), at least 1. 2 kept on onramp_100 seeds 1018-1057
    # (configs/layer_cells_tuning.yaml, results/tuning/layer_cells/): 4 and 6 the same
    # timeouts, 1.05 x slower.
    layer_rounding_cells: int = 2
    # Where the information bonus is paid (planner.voi): "off", everywhere; "choice",
    # only at roots where some opponent's level hypotheses disagree on the ego's best
    # action (from the level-k ego Q tables); "vpi", phi scaled by the root's value of
    # perfect information in units of one period's cost, capped at 1 (issue 34);
    # "vpi-node", that weight at every node of the search (MctsConfig.node_vpi). "vpi"
    # chosen on seeds 1000-1003 (configs/voi_tuning.yaml, results/tuning/voi/): the
    # only variant no slower than qlk-noig on Table II's scenarios (1.00 on all three,
    # "off" 1.08-1.14, "choice" 0.99-1.06) that keeps most of the probing's gain where a
    # gap has to be made (platoon_beside 0.71, dense_stream 0.79 x qlk-noig).
    voi: str = "vpi"
    # Decisions in an episode at which a lane change would have been aborted at once
    # (``GridState.gap_unsafe``: a target-lane vehicle inside the safety layer's gap)
    # with the ego short of the nudge, slower than ``probe_blocked_below`` m/s and at
    # least ``probe_blocked_stream`` target-lane humans in the game (a stream, not one
    # car that will pass), after which the information bonus is paid in full whatever
    # ``voi`` says: the stream has left the ego no gap, so the only way in is a human who
    # yields, and learning who will is worth the bonus (issue 34: the root's VPI from
    # the level-k ego tables is 0 in a dense stream, where probing halved the time to
    # merge). 0, 2 m/s and 2 humans chosen on seeds 1000-1005
    # (configs/probe_blocked_tuning.yaml, results/tuning/probe_blocked/): 0.87 / 0.80 /
    # 0.83 x qlk-noig on dense_stream / narrow_bend / platoon_beside, where vpi alone was
    # 1.35 / 1.00 / 1.00, and 1.00 / 0.99 / 1.07 on Table II's roads (one human:
    # 1.07 on one_vehicle; three humans: 1.12 on platoon_beside). ``probe_blocked_slowed``:
    # count only once the ego has been at that speed or faster (not its start from
    # rest; 1.30 x on dense_stream: the probing comes too late). None: ``voi`` alone
    # (only the ql-k planners with the safety layer get the flag).
    probe_blocked: int | None = 0
    probe_blocked_below: float = 2.0
    probe_blocked_slowed: bool = False
    probe_blocked_stream: int = 2
    # With a count of periods, a stream must also leave no gap: the constant-speed
    # forecast from the state (planner.grid.gap_wait, the forecast leaf's, with the
    # vehicles sensed past the window) finds none for the ego within this many periods,
    # so waiting does not open one, where two humans that will pass by (Table II's
    # two_vehicles) do not block the approach. None: ``probe_blocked_stream`` alone.
    # None kept on seeds 1000-1019 (configs/probe_wait_tuning.yaml,
    # results/tuning/probe_wait/): 6 gave two_vehicles 1.068 -> 1.050 x qlk-noig, left
    # six_vehicles at 1.152 and cost platoon_beside 0.924 -> 0.981.
    probe_blocked_wait: int | None = None
    # True: once flagged, the full bonus pauses while the ego drives its approach (short
    # of the nudge at ``probe_blocked_below`` m/s or faster: it is not blocked then) and
    # holds again when it is slow or at the nudge, where the signal is given. False: the
    # flag holds for the rest of the episode (Table II's starts at rest beside a stream:
    # the ego, already moving, stops accelerating to signal at the nudge). False kept on
    # seeds 1000-1019 (configs/probe_pause_tuning.yaml, results/tuning/probe_pause/):
    # True gave six_vehicles 1.152 -> 1.024 x qlk-noig but platoon_beside 0.924 -> 0.994.
    probe_blocked_pause: bool = False

    def __post_init__(self) -> None:
        if not self.obs_sigma > 0:
            raise ValueError(f"PlannerConfig: invalid field(s) obs_sigma (got {self.obs_sigma})")
        if self.nudge_backup is not None and self.nudge_backup not in BACKUPS:
            raise ValueError(
                f"PlannerConfig: invalid field(s) nudge_backup (got {self.nudge_backup!r}, "
                f"want None or one of {', '.join(BACKUPS)})"
            )
        if self.gap_filter not in GAP_FILTERS:
            raise ValueError(
                f"PlannerConfig: invalid field(s) gap_filter (got {self.gap_filter!r}, "
                f"want one of {', '.join(GAP_FILTERS)})"
            )
        if self.voi not in VOI_MODES:
            raise ValueError(
                f"PlannerConfig: invalid field(s) voi (got {self.voi!r}, "
                f"want one of {', '.join(VOI_MODES)})"
            )
        if self.observe_until not in OBSERVE_UNTIL:
            raise ValueError(
                f"PlannerConfig: invalid field(s) observe_until (got {self.observe_until!r}, "
                f"want one of {', '.join(OBSERVE_UNTIL)})"
            )
        for name in ("probe_blocked", "probe_patience", "probe_blocked_wait"):  # counts
            n = getattr(self, name)
            if n is not None and (isinstance(n, bool) or not isinstance(n, int) or n < 0):
                raise ValueError(
                    f"PlannerConfig: invalid field(s) {name} (got {n!r}, "
                    "want None or a whole number of decisions >= 0)"
                )

        n = self.layer_rounding_cells
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise ValueError(
                f"PlannerConfig: invalid field(s) layer_rounding_cells (got {n!r}, "
                "want a whole number of cells >= 1)"
            )

    @property
    def gate(self) -> Gate | None:
        """The belief-update gate (None: every period updates, ``observe_all``)."""
        if self.observe_all:
            return None
        return Gate(self.observe_until, self.observe_alongside, self.observe_slower)


def could_influence(
    grid: GridConfig,
    prev: GridState,
    now: GridState,
    human: Human,
    until: str = "merged",
    alongside: bool = True,
    slower: bool = True,
) -> bool:
    """Whether the ego could have influenced ``human`` (as it was in ``prev``) over the
    period from ``prev`` to ``now``: the ego signalled or crossed during it (its offset
    reached the nudge, and it was not merged at the start) and the human was behind or
    alongside it (its front less than a car length ahead of the ego's). Elsewhere
    yielding and aggressive humans drive alike (IDM), so their speed changes say nothing
    about k and would only feed model error into it.

    ``until="overlap"`` also requires that the ego's body did not enter the target lane
    during the period (offset <= ``grid.y_enter_target`` at its end): once it is in the
    human's lane every driver brakes for it as for a leader, whatever its level.
    ``alongside=False`` counts only humans behind the ego (front at or behind the ego's
    rear), the ones a cut-in lands in front of. ``slower=False`` skips humans slower than
    the ego at the start of the period (grid speeds), from which it pulls away.
    The rule is ``planner.gates``' (the search's in-tree updates use it too)."""
    gate = Gate(until, alongside, slower)
    return ego_can_influence(grid, gate, prev.ego_lat, now.ego_lat) and (
        human_can_be_influenced(grid, gate, human.x, human.v, prev.ego_v)
    )


def gap_filtered(
    result: SearchResult,
    state: GridState,
    grid: GridConfig,
    delta: float | None,
    mode: str = "signal",
) -> SearchResult:
    """``result`` with another root action where it starts a lane change that the state
    flags as unsafe (``state.gap_unsafe``, the ego not past the nudge). ``mode="signal"``:
    INDICATE if it was tried and its estimated risk is at most ``delta`` (or there is no
    constraint); otherwise, and with ``"best"``, the best-valued other tried action whose
    risk is at most ``delta``, else the least risky one; INDICATE if no other was tried.
    ``"off"``: ``result`` unchanged."""
    if not (
        mode != "off"
        and state.gap_unsafe
        and result.action == EgoAction.LANE_CHANGE
        and state.ego_lat <= grid.nudge_units
    ):
        return result
    values, risks = result.values, result.risks
    tried = [
        a for a in range(len(values)) if a != EgoAction.LANE_CHANGE and not math.isnan(values[a])
    ]
    signal = EgoAction.INDICATE
    if not tried or (
        mode == "signal" and signal in tried and (delta is None or risks[signal] <= delta)
    ):
        return replace(result, action=signal)
    return replace(result, action=EgoAction(constrained_choice(tried, values, risks, delta)))


class QlkPlanner:
    """Game-theoretic planner with ql-k opponents and active learning (phi > 0)."""

    def __init__(
        self,
        config: PlannerConfig | None = None,
        seed: int = 0,
        tables: QTables | None = None,
    ):
        self.config = config or PlannerConfig()
        cfg = self.config
        self.tables = tables or load_or_build(cfg.grid, cfg.k_max)
        if self.tables.k_max != cfg.k_max or self.tables.cfg != cfg.grid:
            raise ValueError("Q tables were built for another grid config or k_max")
        self.policies = PolicyTable(self.tables, cfg.lambdas)
        self._groups = bl.k_groups(self.policies.thetas)
        self.seed = seed
        self.reset()

    def reset(self) -> None:
        """Forget beliefs and the tree; restart the random stream from the seed."""
        self.rng = np.random.default_rng(self.seed)
        cfg = self.config
        gate = cfg.gate if cfg.gate_in_tree else None
        probing = replace(cfg.mcts, node_vpi=True) if cfg.voi == "vpi-node" else cfg.mcts
        self._probing_tree = make_tree(cfg.grid, self.policies, probing, self.rng, gate)
        # Its own random stream (the compiled engine draws its uniforms in blocks, so two
        # trees on one stream would not draw as the reference engine does).
        nudge_mcts = replace(cfg.mcts, phi=0.0, backup=cfg.nudge_backup or cfg.mcts.backup)
        self._plain_tree = (
            make_tree(
                cfg.grid,
                self.policies,
                nudge_mcts,
                np.random.default_rng([self.seed, 2]),
                gate,
            )
            if cfg.probe_patience is not None and nudge_mcts != cfg.mcts
            else self._probing_tree  # one tree: the patience cannot change the search
        )
        #: The tree of the last search (the one a real step advances).
        self.tree = self._probing_tree
        self._at_nudge = 0  # decisions in a row with the ego signalling or crossing
        self._blocked = 0  # decisions short of the nudge with the gap unsafe (episode)
        self._was_fast = False  # the ego has been at probe_blocked_below or faster
        self.beliefs: dict[str, bl.Belief] = {}
        self._prev: GridState | None = None
        self._prev_action: EgoAction | None = None
        self._prev_opponents: tuple[str, ...] = ()

    def belief_k(self, vid: str) -> dict[int, float]:
        b = self.beliefs.get(vid) or bl.uniform(len(self.policies.thetas))
        return bl.marginal_k(b, self.policies.thetas)

    def observe(self, prev: GridState, now: GridState) -> dict[str, int]:
        """Bayes-update the beliefs of the target-lane humans seen in both states that the
        ego could have influenced (:func:`could_influence`; all of them with
        ``observe_all``), from the likelihood of each one's measured speed change under
        each action (``belief.action_likelihoods``).

        Returns the discrete action (grid speeds) of every target-lane human seen in both,
        which keys the search tree's reuse.
        """
        space = self.tables.space
        actions: dict[str, int] = {}
        floor = self.config.mcts.likelihood_floor
        sigma = self.config.obs_sigma
        grid = self.config.grid
        for p, h in target_lane_pairs(prev, now):
            actions[h.vid] = bl.observed_action(p.v, h.v)  # grid speeds, as the tree's
            gate = self.config.gate
            if gate is not None and not (
                ego_can_influence(grid, gate, prev.ego_lat, now.ego_lat)
                and human_can_be_influenced(grid, gate, p.x, p.v, prev.ego_v)
            ):
                continue
            rows = self.policies.rows(
                space.index(prev.ego_lat, prev.ego_v, p.x, p.v, prev.obstacle_d)
            )
            b = self.beliefs.get(h.vid) or bl.uniform(len(rows))
            dv = h.measured_speed - p.measured_speed
            self.beliefs[h.vid] = bl.update_measured(
                b, rows, bl.action_likelihoods(dv, sigma), floor
            )
        return actions

    def observe_last(self, state: GridState) -> None:
        """Update the beliefs from the last decision's state to ``state`` (episode end)."""
        if self._prev is not None:
            self.observe(self._prev, state)
            self._prev = state
            self._prev_action = None

    def _choose_tree(self, state: GridState) -> None:
        """The probing tree, or after ``probe_patience`` decisions at the nudge the one
        without the information bonus; a switch starts the new tree from a fresh root."""
        grid = self.config.grid
        nudged = grid.nudge_units <= state.ego_lat < grid.merge_units
        self._at_nudge = self._at_nudge + 1 if nudged else 0
        patience = self.config.probe_patience
        if self._plain_tree is self._probing_tree or patience is None:
            return
        tree = self._plain_tree if self._at_nudge > patience else self._probing_tree
        if tree is not self.tree:
            tree.reset()
            self.tree = tree

    def _blocked_now(self, state: GridState) -> bool:
        """Count ``state`` if it blocks the approach (``PlannerConfig.probe_blocked``);
        whether the episode has now had more such decisions than that count (and, with
        ``probe_blocked_pause``, the ego is not driving its approach at speed)."""
        cfg = self.config
        slow = cfg.grid.mps(state.ego_v) < cfg.probe_blocked_below
        self._was_fast = self._was_fast or not slow
        slowed = slow and (self._was_fast or not cfg.probe_blocked_slowed)
        short = state.ego_lat < cfg.grid.nudge_units  # on its approach, short of the nudge
        if state.gap_unsafe and short and slowed and self._stream(state):
            self._blocked += 1
        flagged = cfg.probe_blocked is not None and self._blocked > cfg.probe_blocked
        return flagged and not (cfg.probe_blocked_pause and short and not slow)

    def _stream(self, state: GridState) -> bool:
        """Whether the target lane is a stream for ``probe_blocked``: enough humans
        (``probe_blocked_stream``) and, with ``probe_blocked_wait``, no gap in the forecast."""
        cfg = self.config
        if sum(1 for h in state.humans if h.lane == 1) < cfg.probe_blocked_stream:
            return False
        if cfg.probe_blocked_wait is None:
            return True
        m = cfg.mcts
        return gap_wait(cfg.grid, m.grid_rss, state, m.min_closing, cfg.probe_blocked_wait) is None

    def act(self, state: GridState) -> Decision:
        """Choose the ego action for ``state`` (see the module docstring)."""
        observed: dict[str, int] = {}
        if self._prev is not None:
            observed = self.observe(self._prev, state)
            if self._prev_action is not None:
                opp_acts = tuple(observed.get(v, -1) for v in self._prev_opponents)
                self.tree.advance(self._prev_action, opp_acts)
        self._choose_tree(state)
        n_theta = len(self.policies.thetas)
        for h in state.humans:
            if h.lane == 1 and h.vid not in self.beliefs:
                self.beliefs[h.vid] = bl.uniform(n_theta)
        opponents = select_opponents(state)
        cfg = self.config
        blocked = self._blocked_now(state)  # every decision counts, whichever tree
        weight = 1.0
        if self.tree is self._probing_tree and cfg.mcts.phi > 0 and not blocked:
            groups = self._groups
            weight = info_weight(cfg.voi, self.tables, state, opponents, self.beliefs, groups)
        root = state
        if cfg.layer_rounding and cfg.mcts.rss_abort:
            root = layer_rounded(
                cfg.grid, cfg.mcts.grid_rss, state, cfg.mcts.min_closing, cfg.layer_rounding_cells
            )
        result = self.tree.search(root, opponents, self.beliefs, cfg.budget, weight)
        result = gap_filtered(result, state, cfg.grid, cfg.mcts.delta, cfg.gap_filter)
        self._prev = state
        self._prev_action = result.action
        self._prev_opponents = opponents
        info = DecisionInfo(
            rollouts=result.rollouts,
            planner_time=result.seconds,
            reused=result.reused,
            opponents=tuple(opponents),
            values=result.values,
            visits=result.visits,
            risks=result.risks,
            constrained=result.constrained,
            beliefs={vid: self.belief_k(vid) for vid in self.beliefs},
        )
        return Decision(result.action, info)
