# PlannerConfig.layer_rounding (an option at d48a4d5, on by default since f64199c, so on
# the current model this column is the qlk column; kept for the record: the search's root moved where
# the safety layer refuses a gap the rounded state calls safe; tuned on seeds 1000+,
# results/tuning/rounding/) as a column on the roads protocol's seeds and settings, on
# the two roads whose targets it is for: the 100 km/h on-ramp and the lane drop. The qlk
# and sumo-lc rows are copied in from results/roads/runs.csv to pair with.
name: roads_layer_rounding
out: results/roads/layer_rounding
runs_file: runs.csv
scenarios:
  - sumo_scenarios/onramp_100.sumocfg
  - sumo_scenarios/lane_drop.sumocfg
planners:
  - {name: qlk, label: qlk-layer-round, kwargs: {layer_rounding: true}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk-layer-round]
seeds: {first: 0, count: 50}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
