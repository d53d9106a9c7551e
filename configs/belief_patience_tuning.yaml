# Issue 25: Table I on tuning seeds (1000 and up, 40 runs per k combination, 86,000 rollouts per
# decision: the Python engine's T = 1 s)
# with the probing patience at 3 (the default then) and 0, beside qlk-noig; made at
# 3940894, before the gap filter (PlannerConfig.gap_filter, default "signal" since).
name: belief-patience-tuning
out: results/tuning/belief_patience
runs_file: runs.csv
scenarios:
  - sumo_scenarios/one_vehicle.sumocfg
  - sumo_scenarios/two_vehicles.sumocfg
planners:
  - {name: qlk, label: qlk-p3, kwargs: {observe_all: true, probe_patience: 3}}
  - {name: qlk, label: qlk-p0, kwargs: {observe_all: true, probe_patience: 0}}
  - {name: qlk-noig, kwargs: {observe_all: true}}
budgets:
  - {rollouts: 86000, equivalent_seconds: 1.0}
k_max: 2
lambdas: [1, 3, 5]
runs_per_combination: 40
first_seed: 1000
max_time: 60.0
