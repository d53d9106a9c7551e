"""The RSS safe gaps of the co-simulation's safety layer, shared with the search.

``SafetyConfig`` and ``rss_gap`` are the safety layer's (``qlk_cosim.sim.safety``, which
documents the rules); they live here so that the search can predict the layer: with
``MctsConfig.rss_abort`` a grid lane change that starts while a target-lane human is
closer than its RSS gap is aborted to the nudge, as the layer aborts it in SUMO
(``planner.grid.crossing_conflict``, used by ``planner.grid.step_raw`` and the compiled
engine). Without it the grid lets the ego cut in just ahead of a human 13 m/s faster, where the
layer holds it at the nudge, so the search never sees a reason to match the stream's
speed (issue 33, onramp_100).
"""

from __future__ import annotations

from dataclasses import dataclass

from planner.fields import check_fields


@dataclass(frozen=True)
class SafetyConfig:
    """RSS parameters (s, m/s^2, m), from the scenarios' vTypes: the ego reacts within
    ``ego_reaction`` (the guard acts every 0.1 s step on the state after the last one and
    checks the gap after the coming step) and brakes at its decel, 5 m/s^2 (the
    controller never brakes harder); a vehicle ahead brakes at most at a human's
    emergencyDecel, 6 m/s^2 (what the fault-injected hard brake uses); a human behind is
    counted on to brake at 4 m/s^2 (between its decel 3 and emergencyDecel 6) after 0.3 s
    (SUMO's humans react within their 0.1 s action step; two more steps of margin).
    ``margin`` is added to every safe gap; a lane change aborted in a decision period
    resumes only with ``hysteresis`` more. Tuned on seeds 1000-1019 (results/history/README.md):
    0.5 s / 0.2 s / 0.5 m aborted so many lane changes that merges took 30 % longer.

    ``follower_gap`` (m) and ``follower_headway`` (s): a floor on the gap a human behind
    needs, ``follower_gap + follower_headway * v_human``, whatever RSS gives. RSS lets the
    ego cut in a margin ahead of a slower human, but SUMO's car-following humans keep
    their vType's minGap (2.5 m in the scenarios) plus about tau * v, and brake hard
    inside it even while the ego pulls away (issue 33). 0 and 0: RSS alone."""

    ego_reaction: float = 0.1
    ego_brake: float = 5.0
    lead_brake_max: float = 6.0
    human_reaction: float = 0.3
    human_accel: float = 0.0
    human_brake: float = 4.0
    margin: float = 0.3
    hysteresis: float = 0.5
    follower_gap: float = 0.0
    follower_headway: float = 0.0
    # The grid's allowance for its own rounding (planner.grid.human_conflict; set from
    # MctsConfig.rss_rounding; the co-simulation's layer measures real gaps and ignores
    # it): this fraction of half a cell comes off every gap, and of half a speed step goes
    # on every closing speed (the rear car faster, the front one slower). 0: the grid's
    # rounded state as it is.
    rounding: float = 0.0

    def __post_init__(self) -> None:
        check_fields(
            "SafetyConfig",
            {
                "ego_reaction": self.ego_reaction >= 0,
                "ego_brake": self.ego_brake > 0,
                "lead_brake_max": self.lead_brake_max > 0,
                "human_reaction": self.human_reaction >= 0,
                "human_accel": self.human_accel >= 0,
                "human_brake": self.human_brake > 0,
                "margin": self.margin >= 0,
                "hysteresis": self.hysteresis >= 0,
                "rounding": self.rounding >= 0,
                "follower_gap": self.follower_gap >= 0,
                "follower_headway": self.follower_headway >= 0,
            },
        )


def rss_gap(
    v_rear: float, v_front: float, rho: float, accel: float, b_rear: float, b_front: float
) -> float:
    """RSS minimal longitudinal gap (m, >= 0) between a rear car at ``v_rear`` and a front
    car at ``v_front`` (m/s); see the module docstring."""
    v = v_rear + accel * rho
    stop_rear = v * v / (2 * b_rear)
    d = v_rear * rho + 0.5 * accel * rho * rho + stop_rear - v_front * v_front / (2 * b_front)
    return max(d, 0.0)


def rear_need(cfg: SafetyConfig, v_human: float, v_ego: float) -> float:
    """Gap (m, before ``cfg.margin``) a target-lane human at ``v_human`` behind an ego at
    ``v_ego`` (m/s) needs: its RSS gap, at least ``cfg.follower_gap + cfg.follower_headway
    * v_human``."""
    rss = rss_gap(
        v_human, v_ego, cfg.human_reaction, cfg.human_accel, cfg.human_brake, cfg.ego_brake
    )
    return max(rss, cfg.follower_gap + cfg.follower_headway * v_human)
