# phi with the in-tree gate, on main b10f792 + the gate (branch gate-nudge): the scenarios and
# tuning seeds of configs/abort_tuning.yaml, against its gated qlk (phi 1) and qlk-noig rows
# in results/tuning/abort/nudge_gate/.
name: gate_phi_tuning
out: results/tuning/gate_phi
runs_file: runs.csv
scenarios:
  - sumo_scenarios/two_vehicles.sumocfg
  - sumo_scenarios/six_vehicles.sumocfg
  - sumo_scenarios/platoon_beside.sumocfg
  - sumo_scenarios/narrow_bend.sumocfg
planners:
  - {name: qlk, label: qlk-phi5, kwargs: {phi: 5.0}}
  - {name: qlk, label: qlk-phi10, kwargs: {phi: 10.0}}
budget: {rollouts: 8600, equivalent_seconds: 0.1}
budgeted_planners: [qlk-phi5, qlk-phi10]
seeds: {first: 1000, count: 20}
yielding: even-seeds
max_time: 60.0
