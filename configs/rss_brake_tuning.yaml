# Tuning (seeds 1000+): the braking the safety layer counts on from a human behind the
# ego's lane change (rss_human_brake, m/s^2; the layer's default 4), alone and with
# MctsConfig.rss_abort (the grid predicting the layer). At 4 m/s^2 a stream at 22 m/s
# with 1.5 s headways has no gap the layer accepts, where drivers take about 1 s; at 5
# (the ego's own braking) a matched-speed gap needs about 0.9 s. The qlk and qlk-rss
# columns are results/tuning/rss_abort/'s (the same model). Yielding humans on even seeds.
name: rss_brake_tuning
out: results/tuning/rss_brake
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
  - {name: qlk, label: qlk-hb5, kwargs: {rss_human_brake: 5.0}}
  - {name: qlk, label: qlk-rss-hb5, kwargs: {rss_abort: true, rss_human_brake: 5.0}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk-hb5, qlk-rss-hb5]
seeds: {first: 1000, count: 6}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
