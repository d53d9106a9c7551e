"""``make bench``: the planner benchmark, then the co-simulation benchmark."""

from __future__ import annotations

import sys

from bench import bench_cosim, bench_planner


def main() -> int:
    print("== planner ==", flush=True)
    bench_planner.main([])
    print("\n== co-simulation ==", flush=True)
    bench_cosim.main(["--planner", "qlk", "--rollouts", "2000"])
    print("\n== SUMO backends: step rate with getters and with subscriptions ==", flush=True)
    bench_cosim.main(["--backends"])
    return 0


if __name__ == "__main__":
    sys.exit(main())
