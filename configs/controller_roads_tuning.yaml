# Tuning (seeds 1018+): the speed controller's gain (planner option controller_kp). At the
# default 2 (m/s^2 per m/s) the ego reaches about 2.5 m/s of the grid's 3 m/s ACCEL step
# within a 1 s period; at 10 the whole step where its vType's accel allows. qlk, qlk-noig
# and cv-mpc at 10, alone and with the follower's own gap (rss_follower_gap 2.5 m +
# rss_follower_headway 0.5 s, results/tuning/follower_gap/), x the on-ramps and the lane
# drop; the rows at the default gain are results/tuning/follower_gap/roads/'s (the same
# model). results/tuning/controller/roads/.
name: controller_roads_tuning
out: results/tuning/controller/roads
runs_file: runs.csv
scenarios:
  - sumo_scenarios/lane_drop.sumocfg
  - sumo_scenarios/onramp_100.sumocfg
  - sumo_scenarios/onramp_50.sumocfg
planners:
  - {name: qlk, label: qlk-kp10, kwargs: {controller_kp: 10.0}}
  - {name: qlk-noig, label: qlk-noig-kp10, kwargs: {controller_kp: 10.0}}
  - {name: qlk, label: qlk-kp10-fg, kwargs: {controller_kp: 10.0, rss_follower_gap: 2.5, rss_follower_headway: 0.5}}
  - {name: qlk-noig, label: qlk-noig-kp10-fg, kwargs: {controller_kp: 10.0, rss_follower_gap: 2.5, rss_follower_headway: 0.5}}
  - cv-mpc
  - {name: cv-mpc, label: cv-mpc-kp10, kwargs: {controller_kp: 10.0}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk-kp10, qlk-noig-kp10, qlk-kp10-fg, qlk-noig-kp10-fg]
seeds: {first: 1018, count: 40}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
