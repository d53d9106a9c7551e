# Tuning (seeds 1000+): courtesy in the search's reward (MctsConfig.courtesy; see
# courtesy_roads_tuning.yaml) on Table II's and the interaction roads, where a gap may
# have to be made. qlk-o05 / qlk-o1: the forced braking with the IDM's gap term
# (courtesy_headway 0.5 / 1 s), charged only for steps that end with the ego's body over
# the target lane's line (MctsConfig.courtesy_overlap). Yielding humans on even seeds.
name: courtesy_tuning
out: results/tuning/courtesy
runs_file: runs.csv
scenarios:
  - sumo_scenarios/two_vehicles.sumocfg
  - sumo_scenarios/six_vehicles.sumocfg
  - sumo_scenarios/one_vehicle.sumocfg
  - sumo_scenarios/platoon_beside.sumocfg
  - sumo_scenarios/narrow_bend.sumocfg
  - sumo_scenarios/dense_stream.sumocfg
planners:
  - qlk
  - qlk-noig
  - {name: qlk, label: qlk-c03, kwargs: {courtesy: 0.3}}
  - {name: qlk, label: qlk-c1, kwargs: {courtesy: 1.0}}
  - {name: qlk, label: qlk-o05, kwargs: {courtesy: 1.0, courtesy_headway: 0.5, courtesy_overlap: true}}
  - {name: qlk, label: qlk-o1, kwargs: {courtesy: 1.0, courtesy_headway: 1.0, courtesy_overlap: true}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk, qlk-noig, qlk-c03, qlk-c1, qlk-o05, qlk-o1]
seeds: {first: 1000, count: 20}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
