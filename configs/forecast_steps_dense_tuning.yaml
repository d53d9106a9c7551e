# Tuning (seeds 1000+): how far the forecast leaf looks for a gap (MctsConfig.gap_forecast,
# default 20 periods) on dense_stream (issue 33). On onramp_100 tuning seed 1051 (aggressive, a
# timeout) the ego stayed 6 m/s below the stream while the leaf, which holds the ego at
# its speed, kept finding a gap behind the passing human; with gap_forecast 0 it sped up
# and merged at 5.2 s (gap_forecast 10: a timeout; 5: 12.2 s; 2: 5.2 s). The leaf was
# chosen for dense_stream, where rss_abort without it
# timed out. The qlk rows are probe_wait_tuning's (2938926), the same model. Yielding humans on even seeds.
name: forecast_steps_dense_tuning
out: results/tuning/forecast_steps/dense
runs_file: runs.csv
scenarios:
  - sumo_scenarios/dense_stream.sumocfg
planners:
  - qlk
  - {name: qlk, label: qlk-fc5, kwargs: {gap_forecast: 5}}
  - {name: qlk, label: qlk-fc2, kwargs: {gap_forecast: 2}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk, qlk-fc5, qlk-fc2]
seeds: {first: 1000, count: 20}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
