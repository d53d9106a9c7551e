# Tuning (seeds 1018+): does more search help where a gap must be made? qlk at ten times
# the protocols' budget (860,000 rollouts per decision, the Python engine's T = 10 s;
# about 0.1 s of the compiled engine since 43d7a22) on the on-ramps and the lane drop.
# Issue 33: the ego crossed at 68 % of the stream's speed on onramp_50 and the human
# behind it braked 2.5-3.5 m/s^2 where sumo-lc's braked 0.1-1.1. The rows at 86,000
# rollouts and sumo-lc's are those of results/tuning/lane_change_speed/roads/runs.csv
# (the same model; a rollout budget gives the same tree on the engine of 43d7a22).
name: budget_roads_tuning
out: results/tuning/budget/roads
runs_file: runs.csv
scenarios:
  - sumo_scenarios/onramp_100.sumocfg
  - sumo_scenarios/lane_drop.sumocfg
  - sumo_scenarios/onramp_50.sumocfg
planners:
  - {name: qlk, label: qlk-860k}
budget: {rollouts: 860000, equivalent_seconds: 10.0}
budgeted_planners: [qlk-860k]
seeds: {first: 1018, count: 40}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
