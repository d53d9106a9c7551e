# Tuning (seeds 1000+): PlannerConfig.probe_blocked_pause (issue 34 item 1). Today a
# blocked approach (the gap unsafe, the ego slower than 2 m/s short of the nudge, 2+
# target-lane humans) pays the information bonus in full for the rest of the episode; on
# Table II's starts at rest beside a stream the ego, once moving, stops accelerating to
# signal at the nudge (six_vehicles tuning seed 1003: INDICATE at 2.6 m/s, 5.2 s against
# qlk-noig's 4.4 s). With probe_blocked_pause the full bonus pauses while the ego drives
# its approach at 2 m/s or faster and holds again when it is slow or at the nudge. The
# qlk and qlk-noig rows are probe_wait_tuning's (the same seeds and model). Yielding
# humans on even seeds.
name: probe_pause_tuning
out: results/tuning/probe_pause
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
  - {name: qlk, label: qlk-pause, kwargs: {probe_blocked_pause: true}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk, qlk-noig, qlk-pause]
seeds: {first: 1000, count: 20}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
