# Tuning (seeds 1018+): the forecast leaf's ego speeding up to the target-lane stream
# (MctsConfig.forecast_match) on the roads where the stream is faster than the ego
# (issue 33: onramp_100's last timeouts; tuning seed 1051 held 6 m/s below a 20 m/s
# stream by the constant-speed forecast). The qlk and sumo-lc rows are
# rss_brake_low_tuning's (f64199c, the same model). Yielding humans on even seeds.
# qlk-slow (the default since 72c09fb, forecast_match + forecast_either, with
# MctsConfig.forecast_slow: the matching forecast also slows an ego faster than the stream).
name: forecast_match_roads_tuning
out: results/tuning/forecast_match/roads
runs_file: runs.csv
scenarios:
  - sumo_scenarios/onramp_100.sumocfg
  - sumo_scenarios/lane_drop.sumocfg
  - sumo_scenarios/onramp_50.sumocfg
planners:
  - qlk
  - {name: qlk, label: qlk-match, kwargs: {forecast_match: true}}
  - {name: qlk, label: qlk-either, kwargs: {forecast_match: true, forecast_either: true}}
  - {name: qlk, label: qlk-slow, kwargs: {forecast_slow: true}}
  - sumo-lc
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk, qlk-match, qlk-either, qlk-slow]
seeds: {first: 1018, count: 40}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
