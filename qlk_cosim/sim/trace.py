"""An episode's per-step trace: one typed row per 0.1 s step, written as a tidy CSV row
(see the README's "The trace" for the columns), and the run's constants beside it."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from planner.decision import DecisionInfo
from planner.grid import EgoAction
from qlk_cosim.sim.mapping import Observation, obstacle_distance
from qlk_cosim.sim.metrics import MetricsConfig
from qlk_cosim.sim.scenario import Scenario


@dataclass(frozen=True)
class TraceRow:
    """The state after one SUMO step (SUMO s, m, m/s) and what was decided in it.

    ``action`` is the ego action in force (None: SUMO drives the ego); ``info`` is set on
    the steps that began with a decision; ``intervention``: what the safety layer did in
    the step (``abort``, ``brake``, joined by ``+``, or empty).
    """

    obs: Observation
    action: EgoAction | None
    info: DecisionInfo | None
    intervention: str = ""

    def as_dict(self) -> dict[str, Any]:
        """The CSV row: fixed columns, then ``belief_<human>_k<k>``, then per human
        ``<human>_x`` and ``<human>_speed`` (rounded to mm and mm/s)."""
        obs, info = self.obs, self.info
        d = obstacle_distance(obs)
        row: dict[str, Any] = {
            "time": round(obs.time, 3),
            "ego_x": round(obs.ego.s, 3),
            "ego_speed": round(obs.ego.speed, 3),
            "ego_lat": round(obs.ego.lat, 3),
            "action": "" if self.action is None else self.action.name,
            "rollouts": "",
            "planner_time": "",
            "obstacle_rear_x": "" if d is None else round(obs.ego.s + d, 3),
            "intervention": self.intervention,
        }
        if info is not None:
            row["rollouts"] = "" if info.rollouts is None else info.rollouts
            row["planner_time"] = "" if info.planner_time is None else info.planner_time
            for vid, belief in info.beliefs.items():
                for k, p in belief.items():
                    row[f"belief_{vid}_k{k}"] = p
        for h in obs.humans:
            row[f"{h.vid}_x"] = round(h.s, 3)
            row[f"{h.vid}_speed"] = round(h.speed, 3)
        return row


def trace_context(
    scenario: Scenario, metrics: MetricsConfig, start_time: float
) -> tuple[tuple[str, Any], ...]:
    """The run's constants a trace carries besides its per-step columns (s, m).

    ``start_time``: SUMO time (s) at which the episode clock (time to merge) starts;
    ``target_lat`` and ``merge_tol``: the merge test the run used (the ego's offset
    from the ego-lane centre within ``merge_tol`` of ``target_lat``);
    ``timeout_distance``: the timeout line before the obstacle; ``lane_width``: the
    scenario's lane width (the centre distance of its ego and target lane);
    ``target_side``: ``left`` or ``right``, the side of the target lane (offsets count
    toward it).
    """
    m = metrics
    return (
        ("start_time", round(start_time, 3)),
        ("target_lat", scenario.lane_width),
        ("merge_tol", m.merge_tol),
        ("timeout_distance", m.timeout_distance),
        ("lane_width", scenario.lane_width),
        ("target_side", "left" if scenario.road.side > 0 else "right"),
    )


def decision_lines(trace: Sequence[dict]) -> list[str]:
    """One line per decision of a trace: t, ego speed/offset, action, rollouts, P(k=1)."""
    lines = []
    for row in trace:
        if row.get("rollouts", "") == "":
            continue
        beliefs = " ".join(
            f"{key[len('belief_') : -len('_k1')]}:{row[key]:.2f}"
            for key in sorted(row)
            if key.startswith("belief_") and key.endswith("_k1")
        )
        lines.append(
            f"t={row['time']:5.1f}s v={row['ego_speed']:4.1f} m/s lat={row['ego_lat']:4.2f} m "
            f"{row['action'] or '-':<11} rollouts={row['rollouts']!s:>7}"
            + (f"  P(k=1) {beliefs}" if beliefs else "")
        )
    return lines
