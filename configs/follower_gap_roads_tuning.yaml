# Tuning (seeds 1018+): the gap a human behind keeps itself (issue 33's braking target).
# RSS lets the ego cut in a 0.3 m margin ahead of a slower human, but SUMO's IDM humans
# keep their vType's minGap (2.5 m) plus about tau * v (tau 0.5 s) and brake hard inside
# it: on the lane drop qlk made the follower brake 2.4 m/s^2 (mean) where sumo-lc's ego,
# which takes 10 m gaps, made it brake 1.0. rss_follower_gap / rss_follower_headway: the
# floor follower_gap + follower_headway * v on the gap the safety layer (and the grid's
# prediction of it) needs behind the ego. qlk, qlk-noig and sumo-lc x the on-ramps and the
# lane drop; results/tuning/follower_gap/roads/.
name: follower_gap_roads_tuning
out: results/tuning/follower_gap/roads
runs_file: runs.csv
scenarios:
  - sumo_scenarios/lane_drop.sumocfg
  - sumo_scenarios/onramp_100.sumocfg
  - sumo_scenarios/onramp_50.sumocfg
planners:
  - qlk
  - {name: qlk, label: qlk-fg25, kwargs: {rss_follower_gap: 2.5}}
  - {name: qlk, label: qlk-fg25h025, kwargs: {rss_follower_gap: 2.5, rss_follower_headway: 0.25}}
  - {name: qlk, label: qlk-fg25h05, kwargs: {rss_follower_gap: 2.5, rss_follower_headway: 0.5}}
  - qlk-noig
  - {name: qlk-noig, label: qlk-noig-fg25h05, kwargs: {rss_follower_gap: 2.5, rss_follower_headway: 0.5}}
  - sumo-lc
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk, qlk-fg25, qlk-fg25h025, qlk-fg25h05, qlk-noig, qlk-noig-fg25h05]
seeds: {first: 1018, count: 40}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
