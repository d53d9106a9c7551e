"""Training data for the NNMPC predictor: co-simulated episodes on tuning seeds.

Each episode runs one scenario of ``sumo_scenarios/`` with our IDM humans (yielding or
aggressive, drawn from the seed) and an ego driven by one behaviour of a seeded mix
(:class:`MixedEgo`): the scripted gap merge, an immediate merge, nudge-and-wait, cv-mpc,
or random ±1 m/s / nudge / lane-change sequences. The episode runs on ``run_on`` s
after a merge, so the humans' reaction to the crossing is in the data.

The file (CSV, one row per decision instant and vehicle, :data:`COLUMNS`) holds the
continuous observation (ego-lane frame position of the front bumper ``x`` in m,
``speed`` m/s, lateral offset ``lat`` m from the ego-lane centre, lane) and the grid
view the planner had (``grid_x`` m relative to the ego, blank outside the window;
``grid_v``; ``grid_lat`` ego offset units). The future that followed is the episode's
later rows; :func:`samples` cuts (history, plan, future) windows from it.
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from planner.baselines import ConservativeMpcPlanner, MpcConfig
from planner.decision import Decision
from planner.grid import EgoAction, GridConfig, GridState, Human
from planner.nnmpc.features import HISTORY, HORIZON, human_history
from qlk_cosim.sim.drivers import Driver
from qlk_cosim.sim.episode import EpisodeConfig, default_drivers, run
from qlk_cosim.sim.geometry import grid_config_for
from qlk_cosim.sim.mapping import Observation, to_grid
from qlk_cosim.sim.planners import AlwaysMergePlanner, GapMergePlanner
from qlk_cosim.sim.randomize import Draw
from qlk_cosim.sim.scenario import Scenario, load_scenario
from qlk_cosim.sim.session import STEP_LENGTH

#: Seeds of the protocols are 0..99; data and tuning use these and up.
TUNING_SEED_MIN = 1000
BEHAVIOURS = ("scripted", "always-merge", "nudge-wait", "cv-mpc", "random")
COLUMNS = (
    "episode",
    "scenario",
    "seed",
    "yielding",
    "behaviour",
    "outcome",
    "step",
    "time",
    "vehicle",
    "x",
    "speed",
    "lat",
    "lane",
    "grid_x",
    "grid_v",
    "grid_lat",
)
SCENARIO_DIR = Path(__file__).resolve().parents[2] / "sumo_scenarios"


def default_scenarios() -> tuple[Path, ...]:
    """Every ``.sumocfg`` of ``sumo_scenarios/``, sorted."""
    return tuple(sorted(SCENARIO_DIR.glob("*.sumocfg")))


class MixedEgo:
    """An ego behaviour for data collection, drawn with its parameters from ``rng``.

    ``behaviour``: "scripted" (GapMergePlanner, random cruise and gaps), "always-merge"
    (random cruise), "nudge-wait" (reach a cruise speed, nudge, hold the nudge 1–6
    decisions, change lane), "cv-mpc", "random" (each decision ACCEL/DECEL/KEEP/INDICATE
    at random, LANE_CHANGE with probability 0.15 once moving).
    """

    def __init__(self, behaviour: str, rng: np.random.Generator, grid: GridConfig) -> None:
        if behaviour not in BEHAVIOURS:
            raise ValueError(f"behaviour: unknown {behaviour!r} (known: {', '.join(BEHAVIOURS)})")
        self.behaviour = behaviour
        self.grid = grid
        self._rng = rng
        self.cruise = int(rng.integers(2, 8))
        self.wait = int(rng.integers(1, 7))
        self._inner: Any = None
        if behaviour == "scripted":
            self._inner = GapMergePlanner(
                cruise=self.cruise,
                rear_gap=int(rng.integers(4, 14)),
                front_gap=int(rng.integers(4, 12)),
                dv=grid.ego_dv,
            )
        elif behaviour == "always-merge":
            self._inner = AlwaysMergePlanner(cruise=self.cruise, dv=grid.ego_dv)
        elif behaviour == "cv-mpc":
            self._inner = ConservativeMpcPlanner(MpcConfig(grid=grid))
        self._nudged = 0

    def reset(self) -> None:
        self._nudged = 0

    def act(self, state: GridState) -> Decision:
        if self._inner is not None:
            return self._inner.act(state)
        g = self.grid
        if self.behaviour == "nudge-wait":
            if state.ego_v < self.cruise and self._nudged == 0:
                return Decision(EgoAction.ACCEL)
            if state.ego_lat < g.nudge_units or self._nudged < self.wait:
                self._nudged += 1
                return Decision(EgoAction.INDICATE if state.ego_v > 0 else EgoAction.ACCEL)
            return Decision(EgoAction.LANE_CHANGE)
        # random
        if state.ego_v > 0 and state.ego_lat <= g.nudge_units and self._rng.random() < 0.15:
            return Decision(EgoAction.LANE_CHANGE)
        choice = self._rng.choice(4, p=(0.35, 0.25, 0.25, 0.15))
        if state.obstacle_d < 25 and state.ego_v > 2 and choice == 0:
            choice = 1
        return Decision(EgoAction(int(choice)))


class Recorder:
    """A passive 'driver' that records the observation at every decision instant."""

    vid = ""

    def __init__(self, grid: GridConfig, per_decision: int) -> None:
        self.grid = grid
        self.per_decision = per_decision
        self.records: list[tuple[Observation, GridState]] = []
        self._k = 0

    def setup(self, conn: Any) -> None:
        pass

    def on_decision(self, state: GridState, rng: np.random.Generator) -> None:
        pass

    def on_step(self, conn: Any, obs: Observation) -> None:
        if self._k % self.per_decision == 0:
            self.records.append((obs, to_grid(obs, self.grid)))
        self._k += 1


@dataclass(frozen=True)
class DataConfig:
    """Episode limit and run-on after a merge (s)."""

    max_time: float = 40.0
    run_on: float = 8.0


def episode_rows(
    scenario: Scenario, seed: int, episode: int, cfg: DataConfig = DataConfig()
) -> list[dict[str, Any]]:
    """Run one data episode (behaviour drawn from ``seed``) and return its rows."""
    if seed < TUNING_SEED_MIN:
        raise ValueError(f"seed: data seeds must be >= {TUNING_SEED_MIN} (got {seed})")
    grid = grid_config_for(scenario)
    rng = np.random.default_rng([seed, 12])
    behaviour = BEHAVIOURS[int(rng.integers(len(BEHAVIOURS)))]
    ego = MixedEgo(behaviour, rng, grid)
    ecfg = EpisodeConfig(max_time=cfg.max_time, run_on=cfg.run_on)
    per_decision = max(1, int(round(grid.dt / STEP_LENGTH)))
    recorder = Recorder(grid, per_decision)

    def drivers(sc: Scenario, d: Draw) -> list[Driver]:
        return [*default_drivers(sc, d), recorder]

    result = run(scenario, ego, "data", seed, ecfg, make_drivers=drivers).episode
    rows: list[dict[str, Any]] = []
    t_start = recorder.records[0][0].time if recorder.records else 0.0
    for step, (obs, state) in enumerate(recorder.records):
        base = {
            "episode": episode,
            "scenario": scenario.name,
            "seed": seed,
            "yielding": result.yielding,
            "behaviour": behaviour,
            "outcome": result.outcome,
            "step": step,
            "time": round(obs.time - t_start, 3),
        }
        e = obs.ego
        rows.append(
            {
                **base,
                "vehicle": "ego",
                "x": round(e.s, 3),
                "speed": round(e.speed, 3),
                "lat": round(e.lat, 3),
                "lane": e.lane,
                "grid_x": 0,
                "grid_v": state.ego_v,
                "grid_lat": state.ego_lat,
            }
        )
        for h in obs.humans:
            gh = state.human(h.vid)
            rows.append(
                {
                    **base,
                    "vehicle": h.vid,
                    "x": round(h.s, 3),
                    "speed": round(h.speed, 3),
                    "lat": round(h.lat, 3),
                    "lane": h.lane,
                    "grid_x": "" if gh is None else gh.x,
                    "grid_v": "" if gh is None else gh.v,
                    "grid_lat": "",
                }
            )
    return rows


def generate(
    out: str | Path,
    seeds: Sequence[int],
    scenarios: Sequence[str | Path] | None = None,
    cfg: DataConfig = DataConfig(),
) -> int:
    """Write the data of one episode per (seed, scenario) to ``out``; returns the row count.

    Scenario i of the sorted list runs on seeds[j] for every j with j % n == i, so the
    scenarios share the seeds evenly (n = number of scenarios).
    """
    paths = [Path(p) for p in (scenarios or default_scenarios())]
    loaded = [load_scenario(p) for p in paths]
    bad = [s for s in seeds if s < TUNING_SEED_MIN]
    if bad:
        raise ValueError(f"--seeds: data seeds must be >= {TUNING_SEED_MIN} (got {bad[0]})")
    n = 0
    with open(out, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        writer.writeheader()
        for j, seed in enumerate(seeds):
            rows = episode_rows(loaded[j % len(loaded)], seed, j, cfg)
            writer.writerows(rows)
            n += len(rows)
    return n


@dataclass(frozen=True, eq=False)
class Samples:
    """Prediction windows: history (N, HISTORY, N_HISTORY), plan (N, HORIZON, 3) and future
    (N, HORIZON) displacements (m) with mask (N, HORIZON, 1 = observed); per sample the
    episode, yielding flag and ego manoeuvre ("crosses", "signals", "neither")."""

    history: np.ndarray
    plan: np.ndarray
    future: np.ndarray
    mask: np.ndarray
    episode: np.ndarray
    yielding: np.ndarray
    manoeuvre: np.ndarray

    def __len__(self) -> int:
        return len(self.history)

    def subset(self, keep: np.ndarray) -> Samples:
        return Samples(*(getattr(self, f)[keep] for f in _SAMPLE_FIELDS))


_SAMPLE_FIELDS = ("history", "plan", "future", "mask", "episode", "yielding", "manoeuvre")


def _grid_states(rows: list[dict[str, str]]) -> dict[int, GridState]:
    by_step: dict[int, list[dict[str, str]]] = {}
    for r in rows:
        by_step.setdefault(int(r["step"]), []).append(r)
    states = {}
    for step, rs in by_step.items():
        ego = next(r for r in rs if r["vehicle"] == "ego")
        humans = tuple(
            Human(r["vehicle"], int(r["grid_x"]), int(r["grid_v"]), int(r["lane"]))
            for r in rs
            if r["vehicle"] != "ego" and r["grid_x"] != ""
        )
        states[step] = GridState(int(ego["grid_v"]), int(ego["grid_lat"]), 0, humans)
    return states


def _manoeuvre(ego_lat: np.ndarray, cfg: GridConfig) -> str:
    """ "crosses" if the ego's body enters the target lane, "signals" if it nudges."""
    if np.max(ego_lat) > cfg.y_enter_target:
        return "crosses"
    return "signals" if np.max(ego_lat) >= cfg.nudge - 0.01 else "neither"


def samples(path: str | Path, grid: GridConfig | None = None) -> Samples:
    """Every (target-lane human in the window, decision instant) of the file as a window.

    The plan is the ego's actual future, as the planner's rollouts give it (displacement
    rounded to cells, speed to m/s, offset to lateral units); the future is the human's
    observed displacement, masked after the episode ends.
    """
    cfg = grid or GridConfig()
    episodes: dict[int, list[dict[str, str]]] = {}
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        missing = [c for c in COLUMNS if c not in (reader.fieldnames or ())]
        if missing:
            raise ValueError(f"{path}: missing column(s) {', '.join(missing)}")
        for r in reader:
            episodes.setdefault(int(r["episode"]), []).append(r)
    out: dict[str, list[Any]] = {f: [] for f in _SAMPLE_FIELDS}
    for ep, rows in sorted(episodes.items()):
        states = _grid_states(rows)
        n_steps = max(states) + 1
        ego = {int(r["step"]): r for r in rows if r["vehicle"] == "ego"}
        ex = np.array([float(ego[s]["x"]) for s in range(n_steps)])
        ev = np.array([float(ego[s]["speed"]) for s in range(n_steps)])
        el = np.array([float(ego[s]["lat"]) for s in range(n_steps)])
        hx: dict[str, dict[int, float]] = {}
        for r in rows:
            if r["vehicle"] != "ego":
                hx.setdefault(r["vehicle"], {})[int(r["step"])] = float(r["x"])
        yielding = rows[0]["yielding"] == "True"
        for t0 in range(n_steps - 1):
            seq = [states[s] for s in range(max(0, t0 - HISTORY + 1), t0 + 1)]
            for h in states[t0].humans:
                if h.lane != 1:
                    continue
                hist = human_history(seq, h.vid, cfg)
                fut = np.zeros(HORIZON)
                mask = np.zeros(HORIZON)
                plan = np.zeros((HORIZON, 3))
                for k in range(1, HORIZON + 1):
                    s = min(t0 + k, n_steps - 1)
                    plan[k - 1] = (
                        round((ex[s] - ex[t0]) / cfg.cell) * cfg.cell,
                        round(ev[s]),
                        round(el[s] / cfg.lat_unit) * cfg.lat_unit,
                    )
                    if t0 + k < n_steps and t0 + k in hx[h.vid]:
                        fut[k - 1] = hx[h.vid][t0 + k] - hx[h.vid][t0]
                        mask[k - 1] = 1.0
                if mask[0] == 0:
                    continue
                window = el[max(0, t0 - HISTORY + 1) : t0 + HORIZON + 1]
                out["history"].append(hist)
                out["plan"].append(plan)
                out["future"].append(fut)
                out["mask"].append(mask)
                out["episode"].append(ep)
                out["yielding"].append(yielding)
                out["manoeuvre"].append(_manoeuvre(window, cfg))
    if not out["history"]:
        raise ValueError(f"{path}: no target-lane human in any window")
    return Samples(*(np.array(out[f]) for f in _SAMPLE_FIELDS))


def parse_seeds(text: str) -> list[int]:
    """'1000-1099' or '1000,1003,1010' (ranges inclusive) -> seeds."""
    seeds: list[int] = []
    for part in text.split(","):
        part = part.strip()
        if "-" in part:
            lo, hi = part.split("-", 1)
            seeds.extend(range(int(lo), int(hi) + 1))
        elif part:
            seeds.append(int(part))
    return seeds
