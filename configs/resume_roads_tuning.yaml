# Tuning (seeds 1018+): a held lane change that starts within the step once its gap opens
# (MctsConfig.rss_resume, planner option rss_resume). The grid held a lane change that the
# safety layer would abort for the whole 1 s decision period; in SUMO the layer resumes it
# as soon as the gap opens, so a gap opening just after a decision waited for the next one
# (lane drop, qlk-noig with the follower's own gap and controller_kp 10: 0.79 s at the
# nudge against sumo-lc's 0.20). qlk and qlk-noig with rss_resume at the default gain and
# gap, and with controller_kp 10 + the follower's own gap (results/tuning/controller/),
# x the on-ramps and the lane drop; the rows without it are results/tuning/controller/
# roads/'s and results/tuning/follower_gap/roads/'s (the same model; qlk and
# qlk-noig-kp10-fg are run again here to pair by seed).
# results/tuning/resume/roads/.
name: resume_roads_tuning
out: results/tuning/resume/roads
runs_file: runs.csv
scenarios:
  - sumo_scenarios/lane_drop.sumocfg
  - sumo_scenarios/onramp_100.sumocfg
  - sumo_scenarios/onramp_50.sumocfg
planners:
  - qlk
  - {name: qlk-noig, label: qlk-noig-kp10-fg, kwargs: {controller_kp: 10.0, rss_follower_gap: 2.5, rss_follower_headway: 0.5}}
  - {name: qlk, label: qlk-resume, kwargs: {rss_resume: true}}
  - {name: qlk-noig, label: qlk-noig-resume, kwargs: {rss_resume: true}}
  - {name: qlk, label: qlk-kp10-fg-resume, kwargs: {rss_resume: true, controller_kp: 10.0, rss_follower_gap: 2.5, rss_follower_headway: 0.5}}
  - {name: qlk-noig, label: qlk-noig-kp10-fg-resume, kwargs: {rss_resume: true, controller_kp: 10.0, rss_follower_gap: 2.5, rss_follower_headway: 0.5}}
  - sumo-lc
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk, qlk-noig-kp10-fg, qlk-resume, qlk-noig-resume, qlk-kp10-fg-resume, qlk-noig-kp10-fg-resume]
seeds: {first: 1018, count: 40}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
