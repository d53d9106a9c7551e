# Tuning (seeds 1018+): the search root moved where the safety layer refuses a gap the
# rounded state calls safe (PlannerConfig.layer_rounding): the two streams with aggressive
# humans only.
name: layer_rounding_tuning
out: results/tuning/rounding/layer
runs_file: runs.csv
scenarios:
  - sumo_scenarios/onramp_100.sumocfg
  - sumo_scenarios/dense_stream.sumocfg
planners:
  - {name: qlk, label: qlk-layer-round, kwargs: {layer_rounding: true}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk-layer-round]
seeds: {first: 1018, count: 40}
yielding: "no"
max_time: 60.0
run_on: 5.0
