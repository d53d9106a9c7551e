# Tuning (seeds 1000+): the braking the safety layer counts on from the human behind the
# ego's lane change (rss_human_brake, m/s^2; the layer's default 4) set lower, at 3.5 and
# 3 (the humans' own decel 3): does a layer that asks less of the follower cut the
# hardest braking the ego causes (issue 33: qlk 4.19 m/s^2 on onramp_100 against
# sumo-lc's 0.50), and at what cost in time and timeouts? On the current model
# (layer_rounding on, f64199c). Yielding humans on even seeds.
name: rss_brake_low_tuning
out: results/tuning/rss_brake/low
runs_file: runs.csv
scenarios:
  - sumo_scenarios/onramp_100.sumocfg
  - sumo_scenarios/lane_drop.sumocfg
  - sumo_scenarios/onramp_50.sumocfg
planners:
  - qlk
  - {name: qlk, label: qlk-hb3.5, kwargs: {rss_human_brake: 3.5}}
  - {name: qlk, label: qlk-hb3, kwargs: {rss_human_brake: 3.0}}
  - sumo-lc
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk, qlk-hb3.5, qlk-hb3]
seeds: {first: 1018, count: 40}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
