# Issue 24 item 6: what a longer search horizon changes, now that the compiled engine
# can afford it. qlk at H = 4 (the default), 6 and 8 at the Table II budget, on the
# paper and interaction scenarios x tuning seeds 1000..1019 (never the protocol seeds).
# 6 scenarios x 3 planners x 20 seeds = 360 runs, in results/tuning/horizon/.
name: horizon_tuning
out: results/tuning/horizon
runs_file: runs.csv
scenarios:
  - sumo_scenarios/one_vehicle.sumocfg
  - sumo_scenarios/two_vehicles.sumocfg
  - sumo_scenarios/six_vehicles.sumocfg
  - sumo_scenarios/platoon_beside.sumocfg
  - sumo_scenarios/dense_stream.sumocfg
  - sumo_scenarios/narrow_bend.sumocfg
planners:
  - qlk
  - {name: qlk, label: qlk-h6, kwargs: {horizon: 6}}
  - {name: qlk, label: qlk-h8, kwargs: {horizon: 8}}
budget: {rollouts: 86000}  # the Table II count (T = 1 s on the Python engine)
budgeted_planners: [qlk, qlk-h6, qlk-h8]
seeds: {first: 1000, count: 20}
yielding: even-seeds
max_time: 60.0
