# In-tree belief gate (issue 8): the search's belief updates follow the real observer's
# gate (PlannerConfig.gate_in_tree, planner.gates) or update at every simulated step
# (gate_in_tree: false, the planner before it), at phi = 0 (qlk-noig), 1 (the default)
# and 5, on tuning seeds 1000..1019, disjoint from every reported protocol (seeds 0..49
# / 0..99). The scenarios and budget of phi_tuning.yaml (8,600 rollouts = T = 0.1 s);
# yielding humans on even seeds: 4 scenarios x 6 planners x 20 seeds = 480 runs.
name: gate_tuning
out: results/tuning/gate
runs_file: runs.csv
scenarios:
  - sumo_scenarios/two_vehicles.sumocfg
  - sumo_scenarios/six_vehicles.sumocfg
  - sumo_scenarios/platoon_beside.sumocfg
  - sumo_scenarios/dense_stream.sumocfg
planners:
  - {name: qlk-noig, label: qlk-noig-ungated, kwargs: {gate_in_tree: false}}
  - qlk-noig
  - {name: qlk, label: qlk-phi1-ungated, kwargs: {phi: 1.0, gate_in_tree: false}}
  - {name: qlk, label: qlk-phi1, kwargs: {phi: 1.0}}
  - {name: qlk, label: qlk-phi5-ungated, kwargs: {phi: 5.0, gate_in_tree: false}}
  - {name: qlk, label: qlk-phi5, kwargs: {phi: 5.0}}
budget: {rollouts: 8600, equivalent_seconds: 0.1}
budgeted_planners: [qlk-noig-ungated, qlk-noig, qlk-phi1-ungated, qlk-phi1, qlk-phi5-ungated, qlk-phi5]
seeds: {first: 1000, count: 20}
yielding: even-seeds
max_time: 60.0
