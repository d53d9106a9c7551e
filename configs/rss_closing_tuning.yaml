# Tuning (seeds 1000+): MctsConfig.rss_abort gated by rss_min_closing, the grid's lane
# change aborted only where a target-lane human inside its RSS gap closes in on the ego
# at least that fast (m/s). rss_abort alone (results/tuning/rss_abort/) paid on the fast
# on-ramp and timed out against aggressive slow dense streams; the gate asks whether the
# fast-stream gain survives with the slow streams left to the contact test. The qlk and
# qlk-rss columns are results/tuning/rss_abort/'s (the same model). Yielding humans on
# even seeds.
name: rss_closing_tuning
out: results/tuning/rss_closing
runs_file: runs.csv
scenarios:
  - sumo_scenarios/onramp_100.sumocfg
  - sumo_scenarios/dense_stream.sumocfg
  - sumo_scenarios/lane_drop.sumocfg
  - sumo_scenarios/two_vehicles.sumocfg
  - sumo_scenarios/narrow_bend.sumocfg
  - sumo_scenarios/platoon_beside.sumocfg
  - sumo_scenarios/one_vehicle.sumocfg
  - sumo_scenarios/onramp_50.sumocfg
  - sumo_scenarios/three_lane_left.sumocfg
  - sumo_scenarios/junction_route.sumocfg
  - sumo_scenarios/six_vehicles.sumocfg
planners:
  - {name: qlk, label: qlk-rss-c4, kwargs: {rss_abort: true, rss_min_closing: 4.0}}
  - {name: qlk, label: qlk-rss-c7, kwargs: {rss_abort: true, rss_min_closing: 7.0}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk-rss-c4, qlk-rss-c7]
seeds: {first: 1000, count: 6}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
