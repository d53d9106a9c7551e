# Tuning (seeds 1000+): the forecast leaf (rss_abort + gap_forecast) with the target
# lane's vehicles sensed beyond the window (GridState.sensed, 100 m each way); the
# stream goes on past the sensor's range only where a sensed vehicle reaches its edge
# (grid.sensed_tails; at fe2ddd4 the range's edge ended every stream, rows in
# range_end/), instead of the window's stream going on (rss_forecast_tails_tuning).
# The two streams on 18 seeds, nine more scenarios on 6. Yielding humans on even seeds.
name: rss_forecast_sensed_tuning
out: results/tuning/rss_forecast/sensed
runs_file: runs.csv
scenarios:
  - sumo_scenarios/onramp_100.sumocfg
  - sumo_scenarios/dense_stream.sumocfg
planners:
  - {name: qlk, label: qlk-rss-fs, kwargs: {rss_abort: true, gap_forecast: 20}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk-rss-fs]
seeds: {first: 1000, count: 18}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
