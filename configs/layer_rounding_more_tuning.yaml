# Tuning (seeds 1000+): PlannerConfig.layer_rounding (the search root moved where the
# safety layer refuses a gap the rounded state calls safe) on the runs of
# rss_forecast_sensed_more_tuning.yaml (the default's model, f4f0327), to compare run for run.
name: layer_rounding_more_tuning
out: results/tuning/rounding/layer/more
runs_file: runs.csv
scenarios:
  - sumo_scenarios/lane_drop.sumocfg
  - sumo_scenarios/two_vehicles.sumocfg
  - sumo_scenarios/narrow_bend.sumocfg
  - sumo_scenarios/platoon_beside.sumocfg
  - sumo_scenarios/one_vehicle.sumocfg
  - sumo_scenarios/onramp_50.sumocfg
  - sumo_scenarios/three_lane_left.sumocfg
  - sumo_scenarios/junction_route.sumocfg
  - sumo_scenarios/six_vehicles.sumocfg
planners:
  - {name: qlk, label: qlk-layer-round, kwargs: {layer_rounding: true}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk-layer-round]
seeds: {first: 1000, count: 6}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
