# What each part of issue 9's safety costs where interaction decides, on tuning seeds
# 1000..1019 (disjoint from every reported protocol). The interaction protocol measured
# qlk at 1.11-1.26 x qlk-nosafety's time, and 1.4-2.9 s slower even on seeds where the
# controller's layer never intervened (results/history/README.md, "Interaction
# protocol on the current planner"), so the planner side is suspected. Columns: qlk (all three parts on);
# qlk-margin0 (the grid's collision margin 0, the layer and the chance constraint on);
# qlk-nodelta (no chance constraint, the margin and the layer on); qlk-nosafety (all off).
# The Table II budget, the three interaction scenarios, yielding humans on even seeds:
# 3 scenarios x 4 planners x 20 seeds = 240 runs (40 min on 2 cores; results/tuning/safety_parts/).
name: safety_parts
out: results/tuning/safety_parts
runs_file: runs.csv
scenarios:
  - sumo_scenarios/platoon_beside.sumocfg
  - sumo_scenarios/dense_stream.sumocfg
  - sumo_scenarios/narrow_bend.sumocfg
planners:
  - qlk
  - {name: qlk, label: qlk-margin0, kwargs: {collision_margin: 0.0}}
  - {name: qlk, label: qlk-nodelta, kwargs: {delta: null}}
  - {name: qlk, label: qlk-nosafety, kwargs: {safety: false}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk, qlk-margin0, qlk-nodelta, qlk-nosafety]
seeds: {first: 1000, count: 20}
yielding: even-seeds
max_time: 60.0
