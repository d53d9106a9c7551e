# Tuning (seeds 1000+): Table I with the humans' model at ego_margin_weight 40 (default
# 10; see margin_weight_tuning.yaml): the ql-k humans act on the planner's own tables, so
# both the humans and the planner's model of them change. Does a level model whose levels
# differ in more merge states raise the belief accuracy, one and two opponents (issue 34:
# >= 90 % and >= 85 %)? 25 runs per k combination at 86,000 rollouts per decision.
name: margin-weight-belief-tuning
out: results/tuning/margin_weight/belief
runs_file: runs_belief.csv
scenarios:
  - sumo_scenarios/one_vehicle.sumocfg
  - sumo_scenarios/two_opponents.sumocfg
planners:
  - {name: qlk, kwargs: {observe_all: true}}
  - {name: qlk-noig, kwargs: {observe_all: true}}
  - {name: qlk, label: qlk-w40, kwargs: {observe_all: true, ego_margin_weight: 40}}
  - {name: qlk-noig, label: qlk-noig-w40, kwargs: {observe_all: true, ego_margin_weight: 40}}
budgets:
  - {rollouts: 86000, equivalent_seconds: 1.0}
k_max: 2
lambdas: [1, 3, 5]
runs_per_combination: 25
first_seed: 1000
max_time: 60.0
