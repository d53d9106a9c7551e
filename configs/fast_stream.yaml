# Fast-stream check (make fast-stream, issue 33): a stream faster than the paper's 8 m/s
# beside the ego, where the old grid (capped at 8 m/s) could not keep up. fast_stream: the
# paper road (13.89 m/s limit) with five humans at 9-12 m/s around the ego; onramp_50: the
# acceleration lane beside 11-13 m/s traffic. 2 scenarios x 2 planners x 20 seeds = 80 runs;
# seeds 0..19, yielding humans exactly when the seed is even; Table II's budget; 5 s of
# run-on after the merge, as in roads.yaml.
name: fast_stream
out: results/roads/fast_stream
runs_file: runs.csv
scenarios:
  - sumo_scenarios/fast_stream.sumocfg
  - sumo_scenarios/onramp_50.sumocfg
planners:
  - qlk
  - cv-mpc
budget: {rollouts: 86000, equivalent_seconds: 1.0}
budgeted_planners: [qlk]
seeds: {first: 0, count: 20}
yielding: even-seeds
max_time: 60.0
run_on: 5.0
