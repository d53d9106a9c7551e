# Tuning (seeds 1006+): rss_forecast_tails_tuning.yaml on the two streams, twelve more
# tuning seeds. Yielding humans on even seeds.
name: rss_forecast_tails_streams_tuning
out: results/tuning/rss_forecast/tails/streams
runs_file: runs.csv
scenarios:
  - sumo_scenarios/onramp_100.sumocfg
  - sumo_scenarios/dense_stream.sumocfg
planners:
  - {name: qlk, label: qlk-rss-fc, kwargs: {rss_abort: true, gap_forecast: 20}}
  - {name: qlk, label: qlk-rss-hb5-fc, kwargs: {rss_abort: true, rss_human_brake: 5.0, gap_forecast: 20}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk-rss-fc, qlk-rss-hb5-fc]
seeds: {first: 1006, count: 12}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
