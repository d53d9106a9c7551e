# Tuning (seeds 1000+): PlannerConfig.probe_blocked, the information bonus paid in full
# once a lane change would have been aborted at N decisions of the approach
# (results/tuning/probe_blocked/). Yielding humans on even seeds.
name: probe_blocked_tuning
out: results/tuning/probe_blocked
runs_file: runs.csv
scenarios:
  - sumo_scenarios/dense_stream.sumocfg
  - sumo_scenarios/platoon_beside.sumocfg
  - sumo_scenarios/narrow_bend.sumocfg
  - sumo_scenarios/one_vehicle.sumocfg
  - sumo_scenarios/two_vehicles.sumocfg
  - sumo_scenarios/six_vehicles.sumocfg
planners:
  - qlk-noig
  - qlk
  - {name: qlk, label: qlk-blocked0, kwargs: {probe_blocked: 0}}
  - {name: qlk, label: qlk-blocked2, kwargs: {probe_blocked: 2}}
  - {name: qlk, label: qlk-blocked0-slow2, kwargs: {probe_blocked: 0, probe_blocked_below: 2.0}}
  - {name: qlk, label: qlk-blocked0-slow4, kwargs: {probe_blocked: 0, probe_blocked_below: 4.0}}
  - {name: qlk, label: qlk-blocked1-slow2, kwargs: {probe_blocked: 1, probe_blocked_below: 2.0}}
  - {name: qlk, label: qlk-blocked0-slowed2, kwargs: {probe_blocked: 0, probe_blocked_below: 2.0, probe_blocked_slowed: true}}
  - {name: qlk, label: qlk-blocked0-stream2, kwargs: {probe_blocked_stream: 2}}
  - {name: qlk, label: qlk-blocked0-stream3, kwargs: {probe_blocked_stream: 3}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk-noig, qlk, qlk-blocked0, qlk-blocked2, qlk-blocked0-slow2, qlk-blocked0-slow4, qlk-blocked1-slow2, qlk-blocked0-slowed2, qlk-blocked0-stream2, qlk-blocked0-stream3]
seeds: {first: 1000, count: 6}
yielding: even-seeds
max_time: 60.0
