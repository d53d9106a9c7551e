# Tuning (seeds 1018+): the grid's RSS checks with an allowance for the state's rounding
# (MctsConfig.rss_rounding) where the default stands at the nudge past the 15 s rule or
# keeps pace beside a gap the layer refuses: the two streams with aggressive humans only.
name: rss_rounding_tuning
out: results/tuning/rounding/rss_rounding
runs_file: runs.csv
scenarios:
  - sumo_scenarios/onramp_100.sumocfg
  - sumo_scenarios/dense_stream.sumocfg
planners:
  - {name: qlk, label: qlk-round-0.5, kwargs: {rss_rounding: 0.5}}
  - {name: qlk, label: qlk-round-1, kwargs: {rss_rounding: 1.0}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk-round-0.5, qlk-round-1]
seeds: {first: 1018, count: 40}
yielding: "no"
max_time: 60.0
run_on: 5.0
