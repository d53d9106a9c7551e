# Tuning (seeds 1000+): rss_resume (configs/resume_roads_tuning.yaml) on Table II's and the
# interaction protocol's roads; the rows without it are results/tuning/controller/'s and
# results/tuning/follower_gap/'s (the same model; qlk and
# qlk-noig are run again here to pair by seed). results/tuning/resume/.
name: resume_tuning
out: results/tuning/resume
runs_file: runs.csv
scenarios:
  - sumo_scenarios/one_vehicle.sumocfg
  - sumo_scenarios/two_vehicles.sumocfg
  - sumo_scenarios/six_vehicles.sumocfg
  - sumo_scenarios/platoon_beside.sumocfg
  - sumo_scenarios/narrow_bend.sumocfg
  - sumo_scenarios/dense_stream.sumocfg
planners:
  - qlk
  - qlk-noig
  - {name: qlk, label: qlk-resume, kwargs: {rss_resume: true}}
  - {name: qlk-noig, label: qlk-noig-resume, kwargs: {rss_resume: true}}
  - {name: qlk, label: qlk-kp10-resume, kwargs: {rss_resume: true, controller_kp: 10.0}}
  - {name: qlk-noig, label: qlk-noig-kp10-resume, kwargs: {rss_resume: true, controller_kp: 10.0}}
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk, qlk-noig, qlk-resume, qlk-noig-resume, qlk-kp10-resume, qlk-noig-kp10-resume]
seeds: {first: 1000, count: 20}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
