# Tuning (seeds 1000+): rss_forecast_tuning.yaml at 9d0a1fa, where the forecast takes a
# stream that fills the window to go on past its edges (grid.stream_tails); at 212ee02
# it ended at the window, so an ego that drove past the mapped humans saw a free lane.
# Yielding humans on even seeds.
name: rss_forecast_tails_tuning
out: results/tuning/rss_forecast/tails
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
  - {name: qlk, label: qlk-rss-fc, kwargs: {rss_abort: true, gap_forecast: 20}}
  - {name: qlk, label: qlk-rss-hb5-fc, kwargs: {rss_abort: true, rss_human_brake: 5.0, gap_forecast: 20}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk-rss-fc, qlk-rss-hb5-fc]
seeds: {first: 1000, count: 6}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
