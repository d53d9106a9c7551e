# The largest budgets of the anytime curve on the compiled engine (issue 24 item 5), on the
# paper scenarios only (an episode at 1.2 M rollouts per decision takes about 2 s per
# decision), into the runs file of configs/anytime_compiled.yaml.
name: anytime_large
out: results/anytime
runs_file: runs.csv
scenarios:
  - sumo_scenarios/one_vehicle.sumocfg
  - sumo_scenarios/two_vehicles.sumocfg
  - sumo_scenarios/six_vehicles.sumocfg
planners: [qlk]
budgets:
  - {rollouts: 430000}
  - {rollouts: 1200000}
seeds: {first: 0, count: 10}
yielding: even-seeds
max_time: 60.0
