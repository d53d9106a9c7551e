"""``make bench``: the planner benchmark, then the co-simulation benchmark."""

from __future__ import annotations

import sys

from bench import bench_cosim, bench_planner


def main() -> int:
    print("== planner ==", flush=True)
    bench_planner.main([])
    # The protocols' count: T = 1 s on the Python engine; real_time_factor > 1 is faster
    # than real time (simulated s per s of wall clock).
    print("\n== co-simulation: qlk at the protocols' 86,000 rollouts ==", flush=True)
    bench_cosim.main(["--planner", "qlk", "--rollouts", "86000"])
    print("\n== SUMO backends: step rate with getters and with subscriptions ==", flush=True)
    bench_cosim.main(["--backends"])
    return 0


if __name__ == "__main__":
    sys.exit(main())
