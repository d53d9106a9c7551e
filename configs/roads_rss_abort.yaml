# The roads protocol (roads.yaml) for qlk with MctsConfig.rss_abort, an option off by
# default (designed and measured on tuning seeds: results/tuning/rss_abort/), on the
# protocol's seeds: what the option does where the issue's targets are counted. Never
# tuned on these seeds. Its own folder; the qlk and sumo-lc rows it is compared with are
# results/roads/runs.csv's.
name: roads_rss_abort
out: results/roads/rss_abort
runs_file: runs.csv
scenarios:
  - sumo_scenarios/three_lane_left.sumocfg
  - sumo_scenarios/three_lane_right.sumocfg
  - sumo_scenarios/lane_drop.sumocfg
  - sumo_scenarios/junction_route.sumocfg
  - sumo_scenarios/onramp_50.sumocfg
  - sumo_scenarios/onramp_100.sumocfg
planners:
  - {name: qlk, label: qlk-rss, kwargs: {rss_abort: true}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk-rss]
seeds: {first: 0, count: 50}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
