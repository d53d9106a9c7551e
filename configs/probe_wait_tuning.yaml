# Tuning (seeds 1000+): PlannerConfig.probe_blocked_wait (issue 34 item 1). Today a
# blocked approach (the gap unsafe, the ego slower than 2 m/s short of the nudge, 2+
# target-lane humans) pays the information bonus in full for the rest of the episode; on
# Table II's two_vehicles that is the ego's start beside two humans who pass by, and the
# ego then signals at the nudge for them (qlk 1.096 x qlk-noig on that protocol). With
# probe_blocked_wait = 6 the stream must also leave no gap within 6 periods of the
# constant-speed forecast (planner.grid.gap_wait). On the current model (layer_rounding
# on). Yielding humans on even seeds.
name: probe_wait_tuning
out: results/tuning/probe_wait
runs_file: runs.csv
scenarios:
  - sumo_scenarios/two_vehicles.sumocfg
  - sumo_scenarios/six_vehicles.sumocfg
  - sumo_scenarios/one_vehicle.sumocfg
  - sumo_scenarios/platoon_beside.sumocfg
  - sumo_scenarios/narrow_bend.sumocfg
  - sumo_scenarios/dense_stream.sumocfg
planners:
  - qlk
  - qlk-noig
  - {name: qlk, label: qlk-wait6, kwargs: {probe_blocked_wait: 6}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk, qlk-noig, qlk-wait6]
seeds: {first: 1000, count: 20}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
