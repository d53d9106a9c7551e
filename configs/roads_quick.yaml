# The roads protocol on its first 10 seeds (make roads-quick; 300 runs, the same run ids
# as roads.yaml's seeds 0..9, so a runs file of either resumes the other).
# Roads protocol (make roads, issue 33): the planners on roads of other forms than the
# paper's (sumo_scenarios/README.md): three lanes with the ego in the middle merging left
# or right, a lane drop (roadworks), a route over four edges with a bend and a junction,
# and on-ramps whose acceleration lane ends beside 50 and 100 km/h traffic.
# 6 scenarios x 5 planners x 50 seeds = 1500 runs (here 10 seeds, 300 runs). Seeds 0..49;
# yielding humans exactly when the seed is even, as in table2.yaml; Table II's budget. Each episode runs on 5 s
# after the merge (run_on), so the braking a merge forces on the human behind is measured
# (human_brake_max), as well as the ego's speed when it crosses into the target lane
# (merge_speed).
name: roads_quick
out: results/roads/quick
runs_file: runs.csv
scenarios:
  - sumo_scenarios/three_lane_left.sumocfg
  - sumo_scenarios/three_lane_right.sumocfg
  - sumo_scenarios/lane_drop.sumocfg
  - sumo_scenarios/junction_route.sumocfg
  - sumo_scenarios/onramp_50.sumocfg
  - sumo_scenarios/onramp_100.sumocfg
planners:
  - qlk
  - qlk-noig
  - sumo-lc
  - cv-mpc
  - nnmpc
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk, qlk-noig]
seeds: {first: 0, count: 10}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
