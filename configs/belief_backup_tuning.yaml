# Issue 25: Table I on tuning seeds (1000 and up, 40 runs per k combination, 86,000 rollouts per
# decision: the Python engine's T = 1 s) with
# the search's backup: "mean" everywhere (the default before) against "max1" while the ego
# approaches the nudge and "mean" from the nudge on (PlannerConfig.nudge_backup), each with
# and without information gain; the gap filter and probing patience 0 in all.
name: belief-backup-tuning
out: results/tuning/belief_backup
runs_file: runs.csv
scenarios:
  - sumo_scenarios/one_vehicle.sumocfg
  - sumo_scenarios/two_vehicles.sumocfg
planners:
  - {name: qlk, label: qlk-mean, kwargs: {observe_all: true, backup: mean, nudge_backup: mean}}
  - {name: qlk, label: qlk-max1-nm, kwargs: {observe_all: true, backup: max1, nudge_backup: mean}}
  - {name: qlk-noig, label: qlk-noig-mean, kwargs: {observe_all: true, backup: mean, nudge_backup: mean}}
  - {name: qlk-noig, label: qlk-noig-max1-nm, kwargs: {observe_all: true, backup: max1, nudge_backup: mean}}
budgets:
  - {rollouts: 86000, equivalent_seconds: 1.0}
k_max: 2
lambdas: [1, 3, 5]
runs_per_combination: 40
first_seed: 1000
max_time: 60.0
