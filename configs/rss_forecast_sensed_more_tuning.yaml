# Tuning (seeds 1000+): the forecast leaf (rss_abort + gap_forecast) with the target
# lane's vehicles sensed beyond the window (GridState.sensed, 100 m each way); the
# stream goes on past the sensor's range only where a sensed vehicle reaches its edge
# (grid.sensed_tails; at fe2ddd4 the range's edge ended every stream, rows in
# range_end/), instead of the window's stream going on (rss_forecast_tails_tuning).
# Nine more scenarios on 6 seeds. Yielding humans on even seeds.
name: rss_forecast_sensed_more_tuning
out: results/tuning/rss_forecast/sensed/more
runs_file: runs.csv
scenarios:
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
  - {name: qlk, label: qlk-rss-fs, kwargs: {rss_abort: true, gap_forecast: 20}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk-rss-fs]
seeds: {first: 1000, count: 6}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
