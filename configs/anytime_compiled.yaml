# Anytime curve on the compiled engine (issue 24 item 5): qlk's metrics against the
# rollout count per decision, from 1,000 up, on the paper and the interaction scenarios
# x seeds 0..9 (half yielding). configs/anytime_large.yaml adds the largest budgets on the
# paper scenarios to the same runs file. What a count stands for in wall-clock T on the
# measuring machine: results/rate/README.md (make rate).
name: anytime_compiled
out: results/anytime
runs_file: runs.csv
scenarios:
  - sumo_scenarios/one_vehicle.sumocfg
  - sumo_scenarios/two_vehicles.sumocfg
  - sumo_scenarios/six_vehicles.sumocfg
  - sumo_scenarios/platoon_beside.sumocfg
  - sumo_scenarios/dense_stream.sumocfg
  - sumo_scenarios/narrow_bend.sumocfg
planners: [qlk]
budgets:
  - {rollouts: 1000}
  - {rollouts: 4300}
  - {rollouts: 8600}
  - {rollouts: 21500}
  - {rollouts: 43000}
  - {rollouts: 86000}
  - {rollouts: 172000}
seeds: {first: 0, count: 10}
yielding: even-seeds
max_time: 60.0
