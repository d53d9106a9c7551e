# phi tuning (issue 8): the information-gain weight on tuning seeds 1000..1019, disjoint
# from every reported protocol (seeds 0..49 / 0..99). qlk-noig (phi = 0) and qlk at
# phi = 1 (the default it chose), 2, 5, 10 (PHI_MAX, half the collision penalty) on the paper's
# 2- and 6-vehicle scenarios and the interaction scenarios; yielding humans on even
# seeds. Budget 8,600 rollouts (T = 0.1 s, make run's; the anytime curve is flat from
# 8,000 to 160,000): 4 scenarios x 5 planners x 20 seeds = 400 runs.
name: phi_tuning
out: results/tuning/phi
runs_file: runs.csv
scenarios:
  - sumo_scenarios/two_vehicles.sumocfg
  - sumo_scenarios/six_vehicles.sumocfg
  - sumo_scenarios/platoon_beside.sumocfg
  - sumo_scenarios/dense_stream.sumocfg
planners:
  - qlk-noig
  - {name: qlk, label: qlk-phi1, kwargs: {phi: 1.0}}
  - {name: qlk, label: qlk-phi2, kwargs: {phi: 2.0}}
  - {name: qlk, label: qlk-phi5, kwargs: {phi: 5.0}}
  - {name: qlk, label: qlk-phi10, kwargs: {phi: 10.0}}
budget: {rollouts: 8600, equivalent_seconds: 0.1}
budgeted_planners: [qlk-noig, qlk-phi1, qlk-phi2, qlk-phi5, qlk-phi10]
seeds: {first: 1000, count: 20}
yielding: even-seeds
max_time: 60.0
