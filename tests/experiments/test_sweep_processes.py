"""Sweep worker processes: they do not outlive a killed parent."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from cosim_helpers import SCENARIOS

TESTS = Path(__file__).resolve().parent.parent


def _children(pid: int) -> set[int]:
    out = set()
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                out.add(int(d.name))
    return out


def _alive(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


def _wait_for(cond, seconds: float) -> bool:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(0.2)
    return cond()


def test_workers_and_resource_tracker_exit_when_the_sweep_parent_is_killed(tmp_path) -> None:
    cfg = tmp_path / "cfg.yaml"
    one = SCENARIOS / "one_vehicle.sumocfg"
    cfg.write_text(f"out: {tmp_path}\nscenarios: [{one}]\nplanners: [scripted]\nseeds: [0, 1]\n")
    pids = tmp_path / "pids"
    pids.mkdir()
    script = (
        f"import sys; sys.path.insert(0, {str(TESTS)!r})\n"
        "from sweep_helpers import sleep_forever\n"
        "from qlk_cosim.experiments.sweep import run_specs\n"
        "from qlk_cosim.experiments.sweep_config import load_sweep\n"
        f"run_specs(load_sweep({str(cfg)!r}).specs(), {str(tmp_path / 'runs.csv')!r}, 2,"
        " progress=False, runner=sleep_forever)\n"
    )
    env = dict(os.environ, QLK_TEST_PIDS=str(pids))
    parent = subprocess.Popen([sys.executable, "-c", script], env=env)
    children: set[int] = set()
    try:
        assert _wait_for(lambda: len(list(pids.iterdir())) == 2, 60), "workers did not start"
        children = _children(parent.pid)
        workers = {int(p.name) for p in pids.iterdir()}
        assert workers < children  # and the resource tracker
        os.kill(parent.pid, signal.SIGKILL)
        parent.wait()
        assert _wait_for(lambda: not any(_alive(p) for p in children), 30), [
            p for p in children if _alive(p)
        ]
    finally:
        for p in children | {parent.pid}:
            if _alive(p):
                os.kill(p, signal.SIGKILL)


def _specs(tmp: Path):
    from qlk_cosim.experiments.sweep_config import load_sweep

    cfg = tmp / "cfg.yaml"
    one = SCENARIOS / "one_vehicle.sumocfg"
    cfg.write_text(f"out: {tmp}\nscenarios: [{one}]\nplanners: [scripted]\nseeds: [0, 1, 2]\n")
    return load_sweep(cfg).specs()


def _by_seed(path: Path) -> dict[int, dict[str, str]]:
    from qlk_cosim.experiments.runsfile import read_rows

    return {int(r["seed"]): r for r in read_rows(path)}


def test_a_run_over_its_time_limit_becomes_an_error_row_and_the_sweep_goes_on(tmp_path) -> None:
    from sweep_helpers import hang_on_seed_one

    from qlk_cosim.experiments.sweep import run_specs, timeout_message

    runs = tmp_path / "runs.csv"
    out = run_specs(
        _specs(tmp_path), runs, 2, progress=False, runner=hang_on_seed_one, run_timeout=2
    )
    rows = _by_seed(runs)
    assert (out.done, out.errors) == (3, 1)
    assert rows[1]["status"] == "error" and rows[1]["error"] == timeout_message(2)
    assert rows[0]["status"] == rows[2]["status"] == "ok"


def test_a_worker_deaf_to_the_time_limit_is_killed_and_its_run_recorded(tmp_path) -> None:
    from sweep_helpers import hang_deaf_on_seed_one

    from qlk_cosim.experiments.sweep import run_specs

    runs = tmp_path / "runs.csv"
    out = run_specs(
        _specs(tmp_path),
        runs,
        2,
        progress=False,
        runner=hang_deaf_on_seed_one,
        # The hard limit (run_timeout + kill_grace) counts from submission, so a fresh
        # worker's start-up counts too: 1 + 1 s made the quick runs time out on a loaded
        # machine (3 errors instead of 1 while two sweeps shared its 2 cores), and so did
        # 2 + 4 s at a load average of 10 on the 2 cores (several test suites at once).
        run_timeout=2,
        kill_grace=15,
    )
    rows = _by_seed(runs)
    assert (out.done, out.errors) == (3, 1)
    assert rows[1]["status"] == "error" and "its worker was killed" in rows[1]["error"]
    assert rows[0]["status"] == rows[2]["status"] == "ok"


def test_worker_processes_that_cannot_start_give_one_line_naming_the_cause(tmp_path) -> None:
    # Every spawned worker interpreter exits as it starts (as one under a too small
    # `ulimit -v` does): a real pool of real processes that never gets a worker up.
    site = tmp_path / "site"
    site.mkdir()
    (site / "sitecustomize.py").write_text(
        "import os, sys\nif '--multiprocessing-fork' in sys.argv:\n    os._exit(1)\n"
    )
    cfg = tmp_path / "cfg.yaml"
    one = SCENARIOS / "one_vehicle.sumocfg"
    out = tmp_path / "o2"
    cfg.write_text(f"out: {out}\nscenarios: [{one}]\nplanners: [scripted]\nseeds: [0, 1]\n")
    env = dict(os.environ, PYTHONPATH=str(site))
    cmd = [sys.executable, "-m", "qlk_cosim.cli", "sweep", str(cfg), "--no-progress"]
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)
    errors = [line for line in done.stderr.splitlines() if "error:" in line]
    assert done.returncode == 1, done.stderr
    assert len(errors) == 1, done.stderr
    assert "worker processes cannot start" in errors[0], done.stderr
    assert "runs.csv" not in errors[0].split(";")[0], done.stderr
    assert "Traceback" not in done.stderr, done.stderr
    from qlk_cosim.experiments.runsfile import read_rows

    assert read_rows(out / "runs.csv") == []  # no run recorded as a crash
