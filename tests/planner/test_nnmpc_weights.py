"""NNMPC weights are checked when the planner is built: a missing, truncated, misshapen
or non-finite file exits 2 naming it, before any episode (run and sweep)."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from cosim_helpers import SCENARIOS

from planner.nnmpc.gru import DEFAULT_WEIGHTS, load_weights
from qlk_cosim.cli import main
from qlk_cosim.sim.planners import make_planner

ONE = str(SCENARIOS / "one_vehicle.sumocfg")


def _bad_weights(tmp: Path, kind: str) -> Path:
    path = tmp / f"{kind}.npz"
    if kind == "missing":
        return path
    if kind == "truncated":
        path.write_bytes(DEFAULT_WEIGHTS.read_bytes()[:300])
        return path
    w = load_weights()
    arrays = {k: getattr(w, k) for k in ("w_ih", "w_hh", "b_ih", "b_hh", "w_out", "b_out")}
    if kind == "nan":
        arrays = {k: np.full_like(v, np.nan) for k, v in arrays.items()}
    else:  # wrong shape
        arrays["w_out"] = arrays["w_out"][:-1]
    np.savez(path, **arrays)
    return path


KINDS = {
    "missing": "weights file not found",
    "truncated": "cannot read weights",
    "nan": "array(s) w_ih, w_hh, b_ih, b_hh, w_out, b_out hold nan or inf values",
    "shape": "GruWeights: bad shape of w_out",
}


@pytest.mark.parametrize("kind", list(KINDS))
def test_bad_nnmpc_weights_exit_2_naming_the_file_before_the_episode(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], kind
) -> None:
    path = _bad_weights(tmp_path, kind)
    csv = tmp_path / "r.csv"
    args = ["run", "--scenario", ONE, "--planner", "nnmpc", "--set", f"weights={path}"]
    assert main([*args, "--csv", str(csv)]) == 2
    err = capsys.readouterr().err
    assert f"--set weights: {path}: {KINDS[kind]}" in err
    assert not csv.exists()


@pytest.mark.parametrize("kind", ["nan", "truncated"])
def test_make_planner_refuses_bad_weights(tmp_path: Path, kind) -> None:
    from planner.grid import GridConfig

    with pytest.raises(ValueError, match=re.escape(KINDS[kind])):
        make_planner("nnmpc", 0, grid=GridConfig(), weights=str(_bad_weights(tmp_path, kind)))


def test_sweep_with_bad_nnmpc_weights_exits_2_before_any_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = _bad_weights(tmp_path, "nan")
    cfg = tmp_path / "cfg.yaml"
    cfg.write_text(
        f"out: {tmp_path / 'out'}\nscenarios: [{ONE}]\nseeds: [0]\n"
        f"planners: [{{name: nnmpc, kwargs: {{weights: {path}}}}}]\n"
    )
    assert main(["sweep", str(cfg), "--no-progress"]) == 2
    assert "kwargs.weights" in capsys.readouterr().err
    assert not (tmp_path / "out" / "runs.csv").exists()
