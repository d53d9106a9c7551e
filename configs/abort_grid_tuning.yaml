# The abortable crossing (issue 34 item 2): qlk on the Table II scenarios at the Table II
# budget, on tuning seeds 1000..1029 (disjoint from every reported protocol). Run once
# with the grid where a lane change is committed past the nudge (out: .../committed) and
# once where INDICATE aborts it while the body is still in its own lane (out:
# .../abortable): 3 scenarios x 30 seeds = 90 runs each.
name: abort_grid_tuning
out: results/tuning/abort/abortable
runs_file: runs.csv
scenarios:
  - sumo_scenarios/one_vehicle.sumocfg
  - sumo_scenarios/two_vehicles.sumocfg
  - sumo_scenarios/six_vehicles.sumocfg
planners:
  - qlk
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk]
seeds: {first: 1000, count: 30}
yielding: even-seeds
max_time: 60.0
