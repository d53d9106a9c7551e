# ruff: noqa: E501
"""Mutation check for the suite: apply each known bug, run pytest -x, expect a failure, revert.

Run from the repo root: ``.venv/bin/python tests/mutants.py [N ...]`` (N = mutation
numbers; default all). Each mutation is a one-line bug that once survived the suite
(issue 11); a pattern that no longer matches the code fails loudly, so update it when
the code moves. Not collected by pytest (no ``test_`` prefix).
"""

import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
M = [
    (
        "1 qlk-noig keeps phi",
        "qlk_cosim/sim/planners.py",
        '"qlk-noig": _qlk(0.0)',
        '"qlk-noig": _qlk(None)',
    ),
    (
        "2 info gain first opponent only",
        "planner/mcts.py",
        "gain = sum(node.entropies) - sum(ents)",
        "gain = sum(node.entropies[:1]) - sum(ents[:1])",
    ),
    (
        "3 QlkDriver DECEL as +1",
        "qlk_cosim/sim/drivers.py",
        "HumanAction.DECEL: -1.0",
        "HumanAction.DECEL: 1.0",
    ),
    (
        "4 yielder never drops back alongside",
        "qlk_cosim/sim/drivers.py",
        "return -2.0 <= dx < ego_length and ego.speed >= min_ego_speed",
        "return False",
    ),
    (
        "5 root reuse zeroes values",
        "planner/mcts.py",
        "        self._root = node\n        return True",
        "        node.action_values = [0.0] * _N_EGO\n        self._root = node\n        return True",
    ),
    (
        "6 min_gap always 0",
        "qlk_cosim/sim/metrics.py",
        "best = min(best, max(gap, 0.0))",
        "best = 0.0",
    ),
    (
        "7 report collision/timeout swapped",
        "qlk_cosim/experiments/report/lane_change.py",
        '"collision_rate": self.collision,\n            "timeout_rate": self.timeout,',
        '"collision_rate": self.timeout,\n            "timeout_rate": self.collision,',
    ),
    (
        "8 belief row reads other level",
        "qlk_cosim/experiments/runs.py",
        "probe.final_belief(v).get(k, 0.0)",
        "probe.final_belief(v).get(3 - k, 0.0)",
    ),
    (
        "9 resume reruns errors",
        "qlk_cosim/experiments/sweep.py",
        "runs.finished_ids(include_errors=not retry_errors)",
        "runs.finished_ids(include_errors=False)",
    ),
    (
        "10 risk tie to the worse value",
        "planner/mcts.py",
        "return min(tried, key=lambda a: (risks[a], -q[a]))",
        "return min(tried, key=lambda a: (risks[a], q[a]))",
    ),
    (
        "11 room estimate 1000x too large",
        "planner/mcts_compiled.py",
        "return count * per_node / 0.5e9",
        "return count * per_node / 0.5e6",
    ),
    (
        "12 output identity by lstat",
        "qlk_cosim/experiments/outputs.py",
        "st = p.stat()",
        "st = p.lstat()",
    ),
    (
        "13 aborts counted per step",
        "qlk_cosim/sim/episode.py",
        'if "abort" in guard.events and not guard.aborted:',
        'if "abort" in guard.events:',
    ),
    (
        "14 just past the nudge is crossing",
        "qlk_cosim/sim/metrics.py",
        "if lat > nudge + NUDGE_BAND:",
        "if lat > nudge:",
    ),
    (
        "15 unsafe-gap flag with the hysteresis",
        "qlk_cosim/sim/safety.py",
        "return lane_change_conflict(obs, lane_width, cfg) is not None",
        "return lane_change_conflict(obs, lane_width, cfg, cfg.hysteresis) is not None",
    ),
    (
        "16 sweep pictures over a user's file",
        "qlk_cosim/experiments/sweep_pictures.py",
        "            if (p.exists() or p.is_symlink()) and (p.is_symlink() or not ours):",
        "            if False:",
    ),
    (
        "17 cut trace drawn whole",
        "qlk_cosim/plots/episode.py",
        "            and self.end_time < ttm - CUT_TOLERANCE",
        "            and False",
    ),
    (
        "18 target speed above maxSpeed accepted",
        "qlk_cosim/sim/scenario_checks.py",
        "    if target_max <= max_speed + 1e-9:",
        "    if True:",
    ),
]
only = sys.argv[1:]
ok = True
for name, f, old, new in M:
    if only and name.split()[0] not in only:
        continue
    p = ROOT / f
    text = p.read_text()
    assert text.count(old) == 1, (name, "pattern not found once")
    p.write_text(text.replace(old, new))
    try:
        r = subprocess.run(
            [str(ROOT / ".venv/bin/python"), "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider"],
            cwd=ROOT,
            capture_output=True,
            text=True,
        )
    finally:
        p.write_text(text)
    failed = [l for l in r.stdout.splitlines() if l.startswith("FAILED")]
    print(f"{name}: exit {r.returncode}; {failed[:1]}", flush=True)
    ok &= r.returncode == 1
print("ALL CAUGHT" if ok else "SOME SURVIVED")
