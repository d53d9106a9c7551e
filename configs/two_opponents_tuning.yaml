# Issue 34: does two_opponents do what it says? Table I's two-opponent case on tuning seeds
# (1000 and up, 25 runs per k combination), at 86,000 rollouts per decision (the Python
# engine's T = 1 s), with (qlk) and without (qlk-noig) information gain, beside two_vehicles
# (today's two-human scenario, both humans behind the ego). The check: both humans of
# two_opponents were the planner's opponents at 2 or more decisions in >= 90 % of runs
# (results/tuning/two_opponents/README.md).
name: two-opponents-tuning
out: results/tuning/two_opponents
runs_file: runs.csv
scenarios:
  - sumo_scenarios/two_vehicles.sumocfg
  - sumo_scenarios/two_opponents.sumocfg
planners:
  - {name: qlk, kwargs: {observe_all: true}}
  - {name: qlk-noig, kwargs: {observe_all: true}}
budgets:
  - {rollouts: 86000, equivalent_seconds: 1.0}
k_max: 2
lambdas: [1, 3, 5]
runs_per_combination: 25
first_seed: 1000
max_time: 60.0
