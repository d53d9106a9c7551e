# Tuning (seeds 1018+): the default planner where it stands at the nudge past the 15 s
# standing rule or keeps pace beside a gap the layer refuses (the baseline of
# rss_rounding_tuning.yaml and layer_rounding_tuning.yaml): the two streams with
# aggressive humans only.
name: rounding_default_tuning
out: results/tuning/rounding/default
runs_file: runs.csv
scenarios:
  - sumo_scenarios/onramp_100.sumocfg
  - sumo_scenarios/dense_stream.sumocfg
planners:
  - qlk
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk]
seeds: {first: 1018, count: 40}
yielding: "no"
max_time: 60.0
run_on: 5.0
