# Tuning (seeds 1000+): the ego's speed over its lane-change step (GridConfig
# lane_change_speed: "keep", the default, or "match": up toward the stream's) on Table II's
# and the interaction protocol's roads, where the stream is slower than the ego
# (lane_change_speed_roads_tuning: the roads where it is faster). Yielding humans on
# even seeds.
name: lane_change_speed_tuning
out: results/tuning/lane_change_speed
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
  - {name: qlk, label: qlk-lcmatch, kwargs: {lane_change_speed: match}}
  - {name: qlk, label: qlk-lcsearch, kwargs: {lane_change_speed: match-search}}
  - qlk-noig
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk, qlk-lcmatch, qlk-lcsearch, qlk-noig]
seeds: {first: 1000, count: 20}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
