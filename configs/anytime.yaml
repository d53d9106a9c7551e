# Anytime curve (make anytime): qlk's Table II metrics against the planner budget.
# Budgets are the rollout-count equivalents of T = 0.05, 0.1, 0.25, 0.5, 1 s on the
# measuring machine (results/rate/README.md); 3 scenarios x 5 budgets x 10 seeds = 150 runs
# (seeds 0..9, half yielding; raise seeds.count for tighter intervals).
name: anytime
out: results/anytime/python_engine
runs_file: runs_anytime.csv
scenarios:
  - sumo_scenarios/one_vehicle.sumocfg
  - sumo_scenarios/two_vehicles.sumocfg
  - sumo_scenarios/six_vehicles.sumocfg
planners: [qlk]
budgets:
  - {rollouts: 4300, equivalent_seconds: 0.05}
  - {rollouts: 8600, equivalent_seconds: 0.1}
  - {rollouts: 21500, equivalent_seconds: 0.25}
  - {rollouts: 43000, equivalent_seconds: 0.5}
  - {rollouts: 86000, equivalent_seconds: 1.0}
seeds: {first: 0, count: 10}
yielding: even-seeds
max_time: 60.0
