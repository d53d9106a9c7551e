# Tuning (seeds 1006+): rss_brake_tuning.yaml on the two streams, twelve more tuning
# seeds (the qlk and qlk-rss columns: results/tuning/rss_abort/streams/). Yielding humans
# on even seeds.
name: rss_brake_streams_tuning
out: results/tuning/rss_brake/streams
runs_file: runs.csv
scenarios:
  - sumo_scenarios/onramp_100.sumocfg
  - sumo_scenarios/dense_stream.sumocfg
planners:
  - {name: qlk, label: qlk-hb5, kwargs: {rss_human_brake: 5.0}}
  - {name: qlk, label: qlk-rss-hb5, kwargs: {rss_abort: true, rss_human_brake: 5.0}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk-hb5, qlk-rss-hb5]
seeds: {first: 1006, count: 12}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
