# Tuning (seeds 1000+): the forecast leaf's ego speeding up to the target-lane stream
# (MctsConfig.forecast_match) instead of keeping its speed, on Table II's and the
# interaction roads (issue 33: on onramp_100 tuning seed 1051 the constant-speed forecast
# held the ego 6 m/s below a 20 m/s stream, finding gaps the layer then refused). The
# qlk and qlk-noig rows are probe_pause_tuning's (2938926, the same model). Yielding
# humans on even seeds. qlk-either: the better of the matching and the constant-speed
# forecasts (MctsConfig.forecast_either), after qlk-match timed out in dense_stream.
# qlk-slow (the default since 72c09fb, forecast_match + forecast_either, with
# MctsConfig.forecast_slow: the matching forecast also slows an ego faster than the stream).
name: forecast_match_tuning
out: results/tuning/forecast_match
runs_file: runs.csv
scenarios:
  - sumo_scenarios/two_vehicles.sumocfg
  - sumo_scenarios/six_vehicles.sumocfg
  - sumo_scenarios/one_vehicle.sumocfg
  - sumo_scenarios/platoon_beside.sumocfg
  - sumo_scenarios/narrow_bend.sumocfg
  - sumo_scenarios/dense_stream.sumocfg
planners:
  - qlk
  - qlk-noig
  - {name: qlk, label: qlk-match, kwargs: {forecast_match: true}}
  - {name: qlk-noig, label: qlk-noig-match, kwargs: {forecast_match: true}}
  - {name: qlk, label: qlk-either, kwargs: {forecast_match: true, forecast_either: true}}
  - {name: qlk, label: qlk-slow, kwargs: {forecast_slow: true}}
  - {name: qlk-noig, label: qlk-noig-either, kwargs: {forecast_match: true, forecast_either: true}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk, qlk-noig, qlk-match, qlk-noig-match, qlk-either, qlk-noig-either, qlk-slow]
seeds: {first: 1000, count: 20}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
