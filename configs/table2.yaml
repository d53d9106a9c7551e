# Table II protocol (make sweep): 3 scenarios x 7 planner columns x 50 seeds = 1050 runs.
# Seeds 0..49; yielding humans exactly when the seed is even (25 yielding, 25 aggressive
# per scenario and planner). The paper's T = 1 s is replaced by its rollout-count
# equivalent on the measuring machine (results/rate/README.md), so a seed always gives the
# same row; use `budget: {seconds: 1.0}` for the wall-clock version.
name: table2
out: results/table2
runs_file: runs.csv
scenarios:
  - sumo_scenarios/one_vehicle.sumocfg
  - sumo_scenarios/two_vehicles.sumocfg
  - sumo_scenarios/six_vehicles.sumocfg
planners:
  - qlk
  - qlk-noig
  # issue 9's ablation: the ql-k planners without the safety layer, the grid's collision
  # margin and the chance constraint (configs/README.md, "Safety switch")
  - {name: qlk, label: qlk-nosafety, kwargs: {safety: false}}
  - {name: qlk-noig, label: qlk-noig-nosafety, kwargs: {safety: false}}
  - cv-mpc
  - nnmpc
  - sumo-lc
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk, qlk-noig, qlk-nosafety, qlk-noig-nosafety]
seeds: {first: 0, count: 50}
yielding: even-seeds
max_time: 60.0
