"""The state space of the two-player game (one human in the target lane, the ego).

A pair state is (ego lateral offset, ego speed, human position relative to the ego,
human speed, ego distance to the obstacle). The human position takes 2W+1 cell values
plus ABSENT (the human has left the window and no longer interacts). Lateral offsets are
the ones reachable from the lane centre; others map to the nearest (ties upward).
Everything here is vectorised with numpy over the whole space.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from planner.grid import HUMAN_DV, EgoAction, GridConfig, HumanAction, lateral_target


def reachable_lats(cfg: GridConfig) -> tuple[int, ...]:
    """Lateral offsets (units) reachable from 0 under the ego's actions at any speed."""
    seen = {0}
    frontier = [0]
    while frontier:
        lat = frontier.pop()
        for a in EgoAction:
            for v in range(cfg.v_max + 1):
                nxt = lateral_target(cfg, lat, a, v)
                if nxt not in seen:
                    seen.add(nxt)
                    frontier.append(nxt)
    return tuple(sorted(seen))


@dataclass(frozen=True)
class PairSpace:
    """Index arithmetic of the pair state space. Built from a GridConfig."""

    cfg: GridConfig
    lats: tuple[int, ...]
    lat_lookup: tuple[int, ...]  # any offset 0..target -> index into lats
    n_lat: int
    n_v: int
    n_rel: int  # 2W+1 cells + ABSENT
    n_d: int
    window: int

    @classmethod
    def build(cls, cfg: GridConfig) -> PairSpace:
        lats = reachable_lats(cfg)
        lookup = []
        for y in range(cfg.lat_target_units + 1):
            best = min(range(len(lats)), key=lambda i: (abs(lats[i] - y), -lats[i]))
            lookup.append(best)
        w = cfg.window_cells
        return cls(cfg, lats, tuple(lookup), len(lats), cfg.v_max + 1, 2 * w + 2, cfg.d_max + 1, w)

    @property
    def absent(self) -> int:
        """Relative-position index meaning "the human is not in the window"."""
        return self.n_rel - 1

    @property
    def size(self) -> int:
        return self.n_lat * self.n_v * self.n_rel * self.n_v * self.n_d

    def index(self, lat: int, ve: int, rel: int | None, hv: int, d: int) -> int:
        """Flat index of a pair state; rel None or outside the window means ABSENT."""
        li = self.lat_lookup[min(max(lat, 0), len(self.lat_lookup) - 1)]
        vmax = self.n_v - 1
        ve = min(max(ve, 0), vmax)
        hv = min(max(hv, 0), vmax)
        ri = self.absent if rel is None or abs(rel) > self.window else rel + self.window
        di = min(max(d, 0), self.n_d - 1)
        return (((li * self.n_v + ve) * self.n_rel + ri) * self.n_v + hv) * self.n_d + di

    def components(self) -> dict[str, np.ndarray]:
        """Arrays (one entry per state) of lat (units), ve, rel, hv, d and an absent flag."""
        li, ve, ri, hv, d = np.unravel_index(
            np.arange(self.size), (self.n_lat, self.n_v, self.n_rel, self.n_v, self.n_d)
        )
        lat = np.asarray(self.lats)[li]
        absent = ri == self.absent
        rel = np.where(absent, 0, ri - self.window)
        return {"lat": lat, "ve": ve, "rel": rel, "hv": hv, "d": d, "absent": absent}

    def flat(self, li, ve, rel, absent, hv, d) -> np.ndarray:
        ri = np.where(absent, self.absent, rel + self.window)
        di = np.clip(d, 0, self.n_d - 1)
        return (((li * self.n_v + ve) * self.n_rel + ri) * self.n_v + hv) * self.n_d + di


@dataclass(frozen=True)
class Transitions:
    """Joint-action transition tables, each of shape (n_ego_actions, n_human_actions, n)."""

    next_index: np.ndarray  # int32
    ego_reward: np.ndarray  # float32
    human_reward: np.ndarray  # float32, includes the free-driving tail where the game ends
    ego_cont: np.ndarray  # float32: gamma, or 0 where the ego's game ends
    human_cont: np.ndarray  # float32: gamma, or 0 where the human's game ends
    merged: np.ndarray  # bool per state: the ego is merged (its actions are moot)


def _lane_tau(cfg: GridConfig, lat0: np.ndarray, lat1: np.ndarray, ve1: np.ndarray):
    """Vectorised grid.lane_intervals with grid.lateral_rate at speed ``ve1``."""
    y0 = lat0 * cfg.lat_unit
    y1 = lat1 * cfg.lat_unit
    limit = np.asarray(cfg.lat_reach)[ve1]
    rate = np.maximum(np.maximum(limit, np.abs(y1 - y0)), 1e-9)  # moot where y1 == y0
    y_in, y_out = cfg.y_enter_target, cfg.y_leave_ego
    tau_in = np.where(y0 > y_in, -1.0, np.where(y1 > y_in, (y_in - y0) / rate, 2.0))
    tau_out = np.where(y0 >= y_out, -1.0, np.where(y1 >= y_out, (y_out - y0) / rate, 2.0))
    return tau_in, tau_out


def _overlap(r0, r1, t0, t1, lo, hi) -> np.ndarray:
    """Vectorised grid.overlap_in."""
    t0 = np.maximum(t0, 0.0)
    t1 = np.minimum(t1, 1.0)
    a = r0 + (r1 - r0) * t0
    b = r0 + (r1 - r0) * t1
    lo_ab = np.minimum(a, b)
    hi_ab = np.maximum(a, b)
    return (t0 <= t1) & (lo_ab < hi) & (hi_ab > lo)


def free_human_values(cfg: GridConfig, tol: float = 1e-6) -> np.ndarray:
    """Value (per speed) of a human driving alone: the tail used where the game ends."""
    v = np.arange(cfg.v_max + 1)
    val = np.zeros(cfg.v_max + 1)
    while True:
        q = []
        for dv in HUMAN_DV:
            v1 = np.clip(v + dv, 0, cfg.v_max)
            q.append(_speed_reward(cfg, v1) - _comfort_cost(cfg, v, v1) + cfg.gamma * val[v1])
        new = np.max(q, axis=0)
        if np.max(np.abs(new - val)) < tol:
            return new
        val = new


def _speed_reward(cfg: GridConfig, v1: np.ndarray) -> np.ndarray:
    return -cfg.human_speed_weight * np.abs(v1 - cfg.v_des) / max(cfg.v_des, 1)


def _comfort_cost(cfg: GridConfig, v0: np.ndarray, v1: np.ndarray) -> np.ndarray:
    """The human's comfort cost of a speed change from ``v0`` to ``v1`` (m/s)."""
    return cfg.human_comfort_weight * np.abs(v1 - v0)


def pair_step(
    space: PairSpace,
    comp: dict[str, np.ndarray],
    a_e: int,
    a_h: int,
    ego_static: bool = False,
    human_static: bool = False,
) -> dict[str, np.ndarray]:
    """Vectorised one-step dynamics of the pair game for every state.

    ``ego_static``/``human_static`` freeze that agent where it stands (the level-0 view
    of the other agent). A merged ego drives on toward v_des whatever ``a_e``.
    """
    cfg = space.cfg
    lat, ve, rel, hv, d, absent = (comp[k] for k in ("lat", "ve", "rel", "hv", "d", "absent"))
    merged0 = lat >= cfg.merge_units
    # a matching lane change (GridConfig.ego_speed_change, lateral_speed) of the pair's ego
    matching = a_e == EgoAction.LANE_CHANGE and cfg.lane_change_speed == "match"
    if ego_static:
        ve1, lat1, moved = ve, lat, np.zeros_like(ve)
        v_lat = ve1
    else:
        if matching:  # the pair's human as the stream (v_des if absent)
            stream = np.where(absent, cfg.v_des, hv)
            own = np.clip(stream - ve, 0, cfg.ego_accel_step)
        else:
            own = np.full_like(ve, cfg.ego_dv[a_e])
        dv = np.where(merged0, np.sign(cfg.v_des - ve), own)
        ve1 = np.clip(ve + dv, 0, cfg.v_max)
        table = np.array(
            [
                [lateral_target(cfg, int(y), a_e, v) for v in range(cfg.v_max + 1)]
                for y in range(lat.max() + 1)
            ]
        )
        v_lat = np.where(merged0, ve1, np.minimum(ve, ve1)) if matching else ve1
        lat1 = table[lat, v_lat]
        moved = ve1  # cells: one speed step covers one cell per period
    if human_static:
        hv1, hmoved = hv, np.zeros_like(hv)
    else:
        hv1 = np.clip(hv + HUMAN_DV[a_h], 0, cfg.v_max)
        hmoved = hv1
    d1 = d - moved
    rel1 = rel + hmoved - moved
    tau_in, tau_out = _lane_tau(cfg, lat, lat1, v_lat)
    hit_obstacle = (~merged0) & _overlap(d, d1, 0.0, tau_out, -np.inf, 0.0)
    hit_human = (~absent) & _overlap(rel, rel1, tau_in, 1.0, -cfg.contact_cells, cfg.contact_cells)
    collision = hit_obstacle | hit_human
    merged1 = lat1 >= cfg.merge_units
    failed = (~merged1) & (~collision) & (d1 < cfg.d_fail_cells)
    absent1 = absent | (np.abs(rel1) > space.window)
    # Ego reward.
    ego_r = np.where(
        collision,
        cfg.ego_collision_reward,
        np.where(merged1, 0.0, np.where(failed, cfg.ego_fail_reward, cfg.ego_step_reward)),
    )
    # Headway shortfall (0..1) of the human behind an ego in its lane.
    ego_in_target = lat1 * cfg.lat_unit > cfg.y_enter_target
    gap = -rel1 - cfg.car_cells
    safe = cfg.safe_gap_cells(hv1)
    pen = np.where(
        (~absent1) & ego_in_target & (rel1 < 0), np.clip(1.0 - gap / safe, 0.0, 1.0), 0.0
    )
    ego_r = np.where(merged0, 0.0, ego_r)
    # Human reward: speed tracking plus the headway penalty behind an ego in its lane.
    human_r = _speed_reward(cfg, hv1) - cfg.human_headway_weight * pen - _comfort_cost(cfg, hv, hv1)
    human_r = np.where(hit_human, cfg.human_collision_reward, human_r)
    return {
        "lat1": lat1,
        "ve1": ve1,
        "rel1": rel1,
        "hv1": hv1,
        "d1": d1,
        "absent1": absent1,
        "collision": collision,
        "hit_human": hit_human,
        "merged0": merged0,
        "merged1": merged1,
        "failed": failed,
        "ego_r": ego_r,
        "human_r": human_r,
        "shortfall": pen,
    }


def ego_margin_cost(cfg: GridConfig, o: dict[str, np.ndarray], human_static: bool) -> np.ndarray:
    """The level-k ego's cost of cutting in ahead of the human: ``ego_margin_weight``
    times the human's headway shortfall (0..1) after the step, in every step that does not
    collide and does not start merged (the merge step included). Zero against a static
    human (level 0 treats others as obstacles: only collisions count). Not in the MCTS
    reward (``grid.step_raw``): it is the humans' model of a careful ego."""
    if human_static or not cfg.ego_margin_weight:
        return np.zeros_like(o["shortfall"])
    live = ~o["collision"] & ~o["merged0"]
    return np.where(live, cfg.ego_margin_weight * o["shortfall"], 0.0)


def build_transitions(
    space: PairSpace, ego_static: bool = False, human_static: bool = False
) -> Transitions:
    """Tabulate the pair game for every state and joint action.

    A static agent has one (moot) action, so its axis has length 1.
    """
    cfg = space.cfg
    comp = space.components()
    n = space.size
    n_e = 1 if ego_static else len(EgoAction)
    n_h = 1 if human_static else len(HUMAN_DV)
    nxt = np.empty((n_e, n_h, n), dtype=np.int32)
    er = np.empty((n_e, n_h, n), dtype=np.float32)
    hr = np.empty((n_e, n_h, n), dtype=np.float32)
    ec = np.empty((n_e, n_h, n), dtype=np.float32)
    hc = np.empty((n_e, n_h, n), dtype=np.float32)
    free = free_human_values(cfg)
    lat_idx = np.asarray(space.lat_lookup)

    def fill(a_e: int, a_h: int) -> None:
        o = pair_step(
            space,
            comp,
            EgoAction.KEEP if ego_static else a_e,
            HumanAction.KEEP if human_static else a_h,
            ego_static,
            human_static,
        )
        li1 = lat_idx[o["lat1"]]
        d1 = np.clip(o["d1"], 0, cfg.d_max)
        nxt[a_e, a_h] = space.flat(li1, o["ve1"], o["rel1"], o["absent1"], o["hv1"], d1)
        # Ego's game ends at a collision, a failure, or once merged.
        ego_end = o["collision"] | o["failed"] | o["merged1"] | o["merged0"]
        er[a_e, a_h] = o["ego_r"] - ego_margin_cost(cfg, o, human_static)
        ec[a_e, a_h] = np.where(ego_end, 0.0, cfg.gamma)
        # Human's game ends at a collision, or where the ego fails (it will not cut
        # in any more): then the human drives freely.
        hum_end = o["collision"] | o["failed"]
        tail = np.where(o["failed"] & ~o["collision"], cfg.gamma * free[o["hv1"]], 0.0)
        hr[a_e, a_h] = o["human_r"] + tail
        hc[a_e, a_h] = np.where(hum_end, 0.0, cfg.gamma)

    # Each joint action fills its own slices; numpy releases the GIL in its array loops,
    # so threads share the cores (the same tables whatever the order).
    pairs = [(a_e, a_h) for a_e in range(n_e) for a_h in range(n_h)]
    with ThreadPoolExecutor(max_workers=min(len(pairs), os.cpu_count() or 1)) as pool:
        futures = [pool.submit(fill, a_e, a_h) for a_e, a_h in pairs]
        try:
            for done in futures:
                done.result()
        except BaseException:  # Ctrl-C or a failed fill: no more joint actions started
            for f in futures:
                f.cancel()
            raise
    merged = comp["lat"] >= cfg.merge_units
    return Transitions(nxt, er, hr, ec, hc, merged)
