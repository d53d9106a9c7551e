# Tuning (seeds 1000+): the humans' model with a larger ego_margin_weight (the level-k
# models' cost of an ego cutting in short of a human's safe gap; GridConfig default 10),
# which makes the level-1 and level-2 policies differ in more merge states (the level
# map: 0.21 of merge-band states at TV > 0.2 with 10, 0.33 with 40). Here: does it move
# Table II's and the interaction roads' times (issue 34)? Yielding humans on even seeds.
# The qlk and qlk-noig rows are those of courtesy_tuning (the same runs).
name: margin_weight_tuning
out: results/tuning/margin_weight
runs_file: runs.csv
scenarios:
  - sumo_scenarios/one_vehicle.sumocfg
  - sumo_scenarios/two_vehicles.sumocfg
  - sumo_scenarios/six_vehicles.sumocfg
  - sumo_scenarios/platoon_beside.sumocfg
  - sumo_scenarios/narrow_bend.sumocfg
  - sumo_scenarios/dense_stream.sumocfg
planners:
  - qlk
  - qlk-noig
  - {name: qlk, label: qlk-w40, kwargs: {ego_margin_weight: 40}}
  - {name: qlk-noig, label: qlk-noig-w40, kwargs: {ego_margin_weight: 40}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk, qlk-noig, qlk-w40, qlk-noig-w40]
seeds: {first: 1000, count: 20}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
