# Tuning (seeds 1000+): the speed controller's gain (configs/controller_roads_tuning.yaml)
# on Table II's and the interaction protocol's roads; the rows at the default gain are
# results/tuning/follower_gap/'s (the same model). results/tuning/controller/.
name: controller_tuning
out: results/tuning/controller
runs_file: runs.csv
scenarios:
  - sumo_scenarios/one_vehicle.sumocfg
  - sumo_scenarios/two_vehicles.sumocfg
  - sumo_scenarios/six_vehicles.sumocfg
  - sumo_scenarios/platoon_beside.sumocfg
  - sumo_scenarios/narrow_bend.sumocfg
  - sumo_scenarios/dense_stream.sumocfg
planners:
  - {name: qlk, label: qlk-kp10, kwargs: {controller_kp: 10.0}}
  - {name: qlk-noig, label: qlk-noig-kp10, kwargs: {controller_kp: 10.0}}
  - cv-mpc
  - {name: cv-mpc, label: cv-mpc-kp10, kwargs: {controller_kp: 10.0}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk-kp10, qlk-noig-kp10]
seeds: {first: 1000, count: 20}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
