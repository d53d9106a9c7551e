# Tuning (seeds 1000+): the follower's own gap (configs/follower_gap_roads_tuning.yaml) on
# Table II's and the interaction protocol's roads, where the ego merges past a stopped
# car; results/tuning/follower_gap/.
name: follower_gap_tuning
out: results/tuning/follower_gap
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
  - {name: qlk, label: qlk-fg25h05, kwargs: {rss_follower_gap: 2.5, rss_follower_headway: 0.5}}
  - qlk-noig
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk, qlk-fg25h05, qlk-noig]
seeds: {first: 1000, count: 20}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
