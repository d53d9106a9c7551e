# Quick Table II (make sweep-quick): the table2.yaml protocol on 4 seeds, in results/table2/quick/
# (not committed).
# Same budget and yielding rule (even seed = yielding), so its rows equal the full ones.
name: table2-quick
out: results/table2/quick
runs_file: runs.csv
scenarios:
  - sumo_scenarios/one_vehicle.sumocfg
  - sumo_scenarios/two_vehicles.sumocfg
  - sumo_scenarios/six_vehicles.sumocfg
planners: [qlk, qlk-noig, cv-mpc, sumo-lc]
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk, qlk-noig]
seeds: {first: 0, count: 4}
yielding: even-seeds
max_time: 60.0
