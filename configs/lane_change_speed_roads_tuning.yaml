# Tuning (seeds 1018+): the ego's speed over its lane-change step (GridConfig
# lane_change_speed, a planner option): "keep" (the default: the speed it signalled at)
# or "match" (an ego slower than the target lane's stream speeds up toward it by up to
# the grid's accel step), in the ego's search, the humans' model of it and the episode's
# controller, or "match-search" (the same in the ego's search and controller, the
# humans' model of the ego, its Q tables, as keep).
# Issue 33: on the on-ramps and the lane drop the ego crossed at 68 % of the stream's
# speed (onramp_50) and the human behind it braked 2.5-3.5 m/s^2 where sumo-lc's braked
# 0.1-1.1. Yielding humans on even seeds. The qlk and sumo-lc rows are those of the
# first try's run (e6b8794: the same default model).
name: lane_change_speed_roads_tuning
out: results/tuning/lane_change_speed/roads
runs_file: runs.csv
scenarios:
  - sumo_scenarios/onramp_100.sumocfg
  - sumo_scenarios/lane_drop.sumocfg
  - sumo_scenarios/onramp_50.sumocfg
planners:
  - qlk
  - {name: qlk, label: qlk-lcmatch, kwargs: {lane_change_speed: match}}
  - {name: qlk, label: qlk-lcsearch, kwargs: {lane_change_speed: match-search}}
  - sumo-lc
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk, qlk-lcmatch, qlk-lcsearch]
seeds: {first: 1018, count: 40}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
