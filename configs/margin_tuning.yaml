# Choosing the default grid collision margin (issue 9), on tuning seeds 1000..1019
# (disjoint from every reported protocol). safety_parts measured the 1 m margin as most of
# the safety's cost where interaction decides (1.11-1.43 x qlk-nosafety), and margin 0 as
# cheaper (1.03-1.12 x) but timing out on the two seeds where qlk-nosafety collides.
# The candidate here is 0.5 m. The rule, fixed before this sweep ran: a candidate replaces
# the 1 m default only if, over all 120 of its runs below, it has 0 collisions and no more
# timeouts than qlk (the 1 m default), and its worst paired cost against qlk-nosafety over
# the six scenarios is below qlk's. The interaction and paper scenarios, yielding humans
# on even seeds: 6 scenarios x 3 planners x 20 seeds = 360 runs (results/tuning/margin/;
# the qlk and qlk-nosafety rows of the interaction scenarios are the same run ids as in
# results/tuning/safety_parts/, so copying that runs.csv in first skips them).
name: margin_tuning
out: results/tuning/margin
runs_file: runs.csv
scenarios:
  - sumo_scenarios/platoon_beside.sumocfg
  - sumo_scenarios/dense_stream.sumocfg
  - sumo_scenarios/narrow_bend.sumocfg
  - sumo_scenarios/two_vehicles.sumocfg
  - sumo_scenarios/six_vehicles.sumocfg
  - sumo_scenarios/one_vehicle.sumocfg
planners:
  - qlk
  - {name: qlk, label: qlk-margin0.5, kwargs: {collision_margin: 0.5}}
  - {name: qlk, label: qlk-nosafety, kwargs: {safety: false}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk, qlk-margin0.5, qlk-nosafety]
seeds: {first: 1000, count: 20}
yielding: even-seeds
max_time: 60.0
