# Table I, a tenth of the protocol (make belief): 10 runs per k combination instead of 100
# (the first 10 seeds of belief_full.yaml, so these rows are a subset of the full ones).
# Full protocol: make belief-full. As there: ql-k driven humans (planner.policy.human_policy
# on the planner's own Q tables), every k combination in 1..k_max, lambda drawn per run and
# human from {1, 3, 5}; one opponent (one_vehicle: k = 1, 2) and two opponents (two_opponents,
# the paper's case, and two_vehicles for comparison: (1,1), (1,2), (2,1), (2,2)); with (qlk)
# and without (qlk-noig) information gain. Budgets are rollouts per decision: what the Python
# search engine ran in T = 0.5, 1, 2 s (equivalent_seconds labels that T; the compiled engine
# takes about 0.035 / 0.07 / 0.14 s).
# 100 runs x 3 budgets x 2 planners = 600 runs.
name: table1
out: results/table1/tenth
runs_file: runs_belief.csv
scenarios:
  - sumo_scenarios/one_vehicle.sumocfg
  - sumo_scenarios/two_vehicles.sumocfg
  - sumo_scenarios/two_opponents.sumocfg
# The humans are ql-k agents (they act on the planner's own tables), so every decision
# period tells about k: observe_all (the default reads only periods in which the ego could
# have influenced a human, before its body enters the lane, humans no slower than the ego).
planners:
  - {name: qlk, kwargs: {observe_all: true}}
  - {name: qlk-noig, kwargs: {observe_all: true}}
budgets:
  - {rollouts: 43000, equivalent_seconds: 0.5}
  - {rollouts: 86000, equivalent_seconds: 1.0}
  - {rollouts: 172000, equivalent_seconds: 2.0}
k_max: 2
lambdas: [1, 3, 5]
runs_per_combination: 10
first_seed: 0
max_time: 60.0
