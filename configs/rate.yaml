# Measures the ql-k planners' search speed (rollouts per second) with a wall-clock
# budget T = 1 s on this machine (make rate). Its table2.md ends with the pooled
# rollouts/s, which sets the rollout-count equivalents of T in the other configs.
name: rate
out: results/rate
scenarios:
  - sumo_scenarios/one_vehicle.sumocfg
  - sumo_scenarios/two_vehicles.sumocfg
  - sumo_scenarios/six_vehicles.sumocfg
planners: [qlk, qlk-noig]
budget: {seconds: 1.0}
seeds: {first: 0, count: 10}
yielding: even-seeds
max_time: 60.0
