# Tuning (seeds 1006+): MctsConfig.rss_abort on the two streams where it timed out on
# seeds 1000-1005 (rss_abort_tuning.yaml), on twelve more tuning seeds: how often the
# aggressive dense streams defeat it (results/tuning/rss_abort/streams/). Yielding humans
# on even seeds.
name: rss_abort_streams_tuning
out: results/tuning/rss_abort/streams
runs_file: runs.csv
scenarios:
  - sumo_scenarios/onramp_100.sumocfg
  - sumo_scenarios/dense_stream.sumocfg
planners:
  - qlk
  - {name: qlk, label: qlk-rss, kwargs: {rss_abort: true}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk, qlk-rss]
seeds: {first: 1006, count: 12}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
