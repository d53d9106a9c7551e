# delta trade-off (issue 9): the chance constraint's bound on tuning seeds 1000..1019,
# disjoint from every reported protocol (seeds 0..49 / 0..99). qlk (the default phi = 10
# with the in-tree belief gate) with the controller's safety layer and the grid's 1 m
# collision margin on, and the root chance constraint off (delta: null), at delta = 0.05,
# 0.01 (the default) and 0.002; and qlk-nosafety (layer, margin and constraint all off:
# the planner before issue 9). The Table II budget (T = 1 s = 86,000 rollouts), the
# paper's three scenarios and platoon_beside; yielding humans on even seeds:
# 4 scenarios x 5 planners x 20 seeds = 400 runs.
name: delta_tuning
out: results/tuning/delta
runs_file: runs.csv
# Runs go scenario by scenario in this order (run ids do not depend on it; the report
# orders by humans): the interaction scenario and the 2-vehicle cell, where the layer's
# cost is largest, first, so that a sweep stopped early has measured those.
scenarios:
  - sumo_scenarios/platoon_beside.sumocfg
  - sumo_scenarios/two_vehicles.sumocfg
  - sumo_scenarios/six_vehicles.sumocfg
  - sumo_scenarios/one_vehicle.sumocfg
planners:
  - {name: qlk, label: qlk-nodelta, kwargs: {delta: null}}
  - {name: qlk, label: qlk-delta0.05, kwargs: {delta: 0.05}}
  - {name: qlk, label: qlk-delta0.01, kwargs: {delta: 0.01}}
  - {name: qlk, label: qlk-delta0.002, kwargs: {delta: 0.002}}
  - {name: qlk, label: qlk-nosafety, kwargs: {safety: false}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk-nodelta, qlk-delta0.05, qlk-delta0.01, qlk-delta0.002, qlk-nosafety]
seeds: {first: 1000, count: 20}
yielding: even-seeds
max_time: 60.0
