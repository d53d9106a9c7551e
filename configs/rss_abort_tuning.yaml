# Tuning (seeds 1000+): MctsConfig.rss_abort, the grid's lane change aborted toward the
# nudge where a target-lane human is closer than its RSS gap, as the safety layer aborts
# it in SUMO (issue 33: onramp_100, where the ego held at the nudge at 9 m/s while a
# 22 m/s stream passed; results/tuning/rss_abort/). Yielding humans on even seeds.
name: rss_abort_tuning
out: results/tuning/rss_abort
runs_file: runs.csv
scenarios:
  - sumo_scenarios/onramp_100.sumocfg
  - sumo_scenarios/lane_drop.sumocfg
  - sumo_scenarios/onramp_50.sumocfg
  - sumo_scenarios/six_vehicles.sumocfg
  - sumo_scenarios/dense_stream.sumocfg
  - sumo_scenarios/two_vehicles.sumocfg
  - sumo_scenarios/one_vehicle.sumocfg
  - sumo_scenarios/narrow_bend.sumocfg
  - sumo_scenarios/platoon_beside.sumocfg
  - sumo_scenarios/three_lane_left.sumocfg
  - sumo_scenarios/junction_route.sumocfg
planners:
  - qlk
  - {name: qlk, label: qlk-rss, kwargs: {rss_abort: true}}
  - {name: qlk, label: qlk-rss-pairleaf, kwargs: {rss_abort: true, pair_leaf: true}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk, qlk-rss, qlk-rss-pairleaf]
# The last five scenarios were added after the first six had run (their rows: qlk and
# qlk-rss only, --planners qlk,qlk-rss).
seeds: {first: 1000, count: 6}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
