# Tuning (seeds 1018+): how far layer_rounding may move a human toward the ego
# (PlannerConfig.layer_rounding_cells, default 2) and the gap filter taking the best other
# action instead of a signal (gap_filter: best), on onramp_100 (issue 33: 2 of 40
# timeouts on these seeds, both aggressive). Tuning seed 1051 (aggressive, a timeout):
# the ego at 12-14 m/s beside a 20 m/s stream chose a lane change the layer refused at
# 9.3, 12.3 and 16.3 s, signalled at its speed instead of speeding up, and fell back to
# let the next human pass each time. The qlk rows are rss_brake_low_tuning's (f64199c,
# the same model). Yielding humans on even seeds.
name: layer_cells_tuning
out: results/tuning/layer_cells
runs_file: runs.csv
scenarios:
  - sumo_scenarios/onramp_100.sumocfg
planners:
  - qlk
  - {name: qlk, label: qlk-cells4, kwargs: {layer_rounding_cells: 4}}
  - {name: qlk, label: qlk-cells6, kwargs: {layer_rounding_cells: 6}}
  - {name: qlk, label: qlk-gapbest, kwargs: {gap_filter: best}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk, qlk-cells4, qlk-cells6, qlk-gapbest]
seeds: {first: 1018, count: 40}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
