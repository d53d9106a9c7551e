# Tuning (seeds 1000+): MctsConfig.pair_leaf, the leaf at depth H valued against the
# opponents by the ego's pair-game Q (issue 33: an on-ramp whose stream is faster than the
# ego; results/tuning/pair_leaf/). Yielding humans on even seeds.
name: pair_leaf_tuning
out: results/tuning/pair_leaf
runs_file: runs.csv
scenarios:
  - sumo_scenarios/onramp_100.sumocfg
  - sumo_scenarios/lane_drop.sumocfg
  - sumo_scenarios/onramp_50.sumocfg
  - sumo_scenarios/six_vehicles.sumocfg
  - sumo_scenarios/dense_stream.sumocfg
  - sumo_scenarios/two_vehicles.sumocfg
planners:
  - qlk
  - {name: qlk, label: qlk-pairleaf, kwargs: {pair_leaf: true}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk, qlk-pairleaf]
seeds: {first: 1000, count: 6}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
