# Fault-injection protocol (make faults; issue 9): humans that brake hard in front of the
# crossing ego (faults_brake: the platoon_beside layout, every human brakes at 6 m/s^2
# for 2 s once it is ahead of the ego while the ego crosses) or accelerate suddenly
# behind it (faults_accel: the two_vehicles layout, +3 m/s for 2 s, no yielding meanwhile);
# sumo_scenarios/README.md. 2 scenarios x 25 seeds = 50 runs per planner, judged by SUMO's
# collision detection. Seeds 0..24, yielding humans exactly when the seed is even.
name: faults
out: results/faults
runs_file: runs.csv
scenarios:
  - sumo_scenarios/faults_brake.sumocfg
  - sumo_scenarios/faults_accel.sumocfg
planners:
  - qlk
  - qlk-noig
  - {name: qlk, label: qlk-nosafety, kwargs: {safety: false}}
  - cv-mpc
  - {name: cv-mpc, label: cv-mpc-nosafety, kwargs: {safety: false}}
  - sumo-lc
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk, qlk-noig, qlk-nosafety]
seeds: {first: 0, count: 25}
yielding: even-seeds
max_time: 60.0
