# Tuning (seeds 1000+): PlannerConfig.layer_rounding (the search root moved where the
# safety layer refuses a gap the rounded state calls safe) on the runs of
# rss_forecast_sensed_tuning.yaml (the default's model, f4f0327), to compare run for run.
name: layer_rounding_streams_tuning
out: results/tuning/rounding/layer/streams
runs_file: runs.csv
scenarios:
  - sumo_scenarios/onramp_100.sumocfg
  - sumo_scenarios/dense_stream.sumocfg
planners:
  - {name: qlk, label: qlk-layer-round, kwargs: {layer_rounding: true}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk-layer-round]
seeds: {first: 1000, count: 18}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
