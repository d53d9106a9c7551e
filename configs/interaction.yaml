# Interaction protocol (make interaction): the planners and budgets of table2.yaml on the
# scenarios where interaction decides (sumo_scenarios/README.md, "Interaction
# scenarios"): 3 scenarios x 7 planner columns x 50 seeds = 1050 runs. Seeds 0..49; yielding
# humans exactly when the seed is even, as in table2.yaml. Its own folder, so its runs
# and tables never mix with Table II's.
name: interaction
out: results/interaction
runs_file: runs.csv
scenarios:
  - sumo_scenarios/platoon_beside.sumocfg
  - sumo_scenarios/dense_stream.sumocfg
  - sumo_scenarios/narrow_bend.sumocfg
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
