# Aborted lane changes (issue 9): qlk and qlk-noig with the safety layer on tuning seeds
# 1000..1019 (disjoint from every reported protocol), on the paper's 2- and 6-vehicle
# scenarios and the interaction scenarios platoon_beside and narrow_bend, at 8,600
# rollouts (T = 0.1 s). Run once with the code where an aborted lane change holds the
# ego's offset below the nudge, and once where it goes on to the nudge
# (qlk_cosim.sim.safety.retreat_target): 4 scenarios x 2 planners x 20 seeds = 160 runs each.
name: abort_tuning
out: results/tuning/abort
runs_file: runs.csv
scenarios:
  - sumo_scenarios/two_vehicles.sumocfg
  - sumo_scenarios/six_vehicles.sumocfg
  - sumo_scenarios/platoon_beside.sumocfg
  - sumo_scenarios/narrow_bend.sumocfg
planners:
  - qlk
  - qlk-noig
budget: {rollouts: 8600, equivalent_seconds: 0.1}
budgeted_planners: [qlk, qlk-noig]
seeds: {first: 1000, count: 20}
yielding: even-seeds
max_time: 60.0
