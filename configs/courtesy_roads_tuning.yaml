# Tuning (seeds 1018+): courtesy in the search's reward (MctsConfig.courtesy, MOBIL's
# politeness: each step the ego ends signalling or crossing costs it this many decision
# periods per m/s^2 by which the braking it forces on the target-lane human behind it
# exceeds courtesy_free = 1 m/s^2) on the roads whose follower braking issue 33 compares
# with sumo-lc's. qlk-h05 / qlk-h1: the forced braking also counts the IDM's gap term
# (MctsConfig.courtesy_headway 0.5 / 1.0 s, courtesy_accel 2 m/s^2). Yielding humans on
# even seeds. qlk-o05 / qlk-o1: the same, charged only for steps that end with the ego's
# body over the target lane's line (MctsConfig.courtesy_overlap).
name: courtesy_roads_tuning
out: results/tuning/courtesy/roads
runs_file: runs.csv
scenarios:
  - sumo_scenarios/onramp_100.sumocfg
  - sumo_scenarios/lane_drop.sumocfg
  - sumo_scenarios/onramp_50.sumocfg
planners:
  - qlk
  - {name: qlk, label: qlk-c03, kwargs: {courtesy: 0.3}}
  - {name: qlk, label: qlk-c1, kwargs: {courtesy: 1.0}}
  - {name: qlk, label: qlk-h05, kwargs: {courtesy: 1.0, courtesy_headway: 0.5}}
  - {name: qlk, label: qlk-h1, kwargs: {courtesy: 1.0, courtesy_headway: 1.0}}
  - {name: qlk, label: qlk-o05, kwargs: {courtesy: 1.0, courtesy_headway: 0.5, courtesy_overlap: true}}
  - {name: qlk, label: qlk-o1, kwargs: {courtesy: 1.0, courtesy_headway: 1.0, courtesy_overlap: true}}
  - sumo-lc
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk, qlk-c03, qlk-c1, qlk-h05, qlk-h1, qlk-o05, qlk-o1]
seeds: {first: 1018, count: 40}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
