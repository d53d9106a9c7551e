# Table I protocol in full (make belief-full): ql-k driven humans (planner.policy.human_policy
# on the planner's own Q tables), every k combination in 1..k_max, lambda drawn per run and
# human from {1, 3, 5}; one opponent (one_vehicle: k = 1, 2) and two opponents, k in
# (1,1), (1,2), (2,1), (2,2): two_opponents (one human ahead of the ego's merge point and one
# behind it, both the planner's opponents: the paper's case) and two_vehicles (both humans
# behind the ego; the second is rarely an opponent: kept for comparison); 100 runs per
# combination; with (qlk) and without (qlk-noig) information gain. Budgets are rollouts per
# decision: 43,000 / 86,000 / 172,000, what the Python search engine ran in T = 0.5 / 1 / 2 s
# on the measuring machine (equivalent_seconds labels that T; the compiled engine takes
# about 0.035 / 0.07 / 0.14 s for them, results/rate/README.md).
# 1000 runs x 3 budgets x 2 planners = 6000 runs. belief.yaml's tenth has the same run ids
# in its own runs file (results/table1/tenth/runs_belief.csv; its rows appended here are skipped).
name: table1-full
out: results/table1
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
runs_per_combination: 100
first_seed: 0
max_time: 60.0
