# The interaction protocol (interaction.yaml) for qlk with MctsConfig.rss_abort, an option
# off by default (designed and measured on tuning seeds: results/tuning/rss_abort/), on
# the protocol's seeds: what the option costs where aggressive dense streams are. Never
# tuned on these seeds. Its own folder; the qlk rows it is compared with are
# results/interaction/runs.csv's.
name: interaction_rss_abort
out: results/interaction/rss_abort
runs_file: runs.csv
scenarios:
  - sumo_scenarios/platoon_beside.sumocfg
  - sumo_scenarios/dense_stream.sumocfg
  - sumo_scenarios/narrow_bend.sumocfg
planners:
  - {name: qlk, label: qlk-rss, kwargs: {rss_abort: true}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk-rss]
seeds: {first: 0, count: 50}
yielding: even-seeds
max_time: 60.0
