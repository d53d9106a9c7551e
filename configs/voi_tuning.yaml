# Value of information (issue 34 item 1), on tuning seeds from 1000 (disjoint from every
# reported protocol): where the information bonus is paid (PlannerConfig.voi) against
# qlk-noig, on Table II's scenarios and the interaction scenarios, yielding humans on even
# seeds. 6 scenarios x 5 planner columns x 4 seeds = 120 runs (results/tuning/voi/).
name: voi_tuning
out: results/tuning/voi
runs_file: runs.csv
scenarios:
  - sumo_scenarios/one_vehicle.sumocfg
  - sumo_scenarios/two_vehicles.sumocfg
  - sumo_scenarios/six_vehicles.sumocfg
  - sumo_scenarios/platoon_beside.sumocfg
  - sumo_scenarios/dense_stream.sumocfg
  - sumo_scenarios/narrow_bend.sumocfg
planners:
  - qlk-noig
  - {name: qlk, label: qlk-voi-off, kwargs: {voi: "off"}}
  - {name: qlk, label: qlk-voi-choice, kwargs: {voi: choice}}
  - {name: qlk, label: qlk-voi-vpi, kwargs: {voi: vpi}}
  - {name: qlk, label: qlk-voi-vpinode, kwargs: {voi: vpi-node}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk-noig, qlk-voi-off, qlk-voi-choice, qlk-voi-vpi, qlk-voi-vpinode]
seeds: {first: 1000, count: 4}
yielding: even-seeds
max_time: 60.0
