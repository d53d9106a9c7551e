"""The packages import one way: planner <- sim <- experiments / nnmpc <- cli; plots
beside sim. Checked on every import statement (module level or inside a function)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

#: Package -> the top-level packages of ours it may import (itself always allowed).
ALLOWED = {
    "planner": set(),
    "qlk_cosim.sim": {"planner"},
    "qlk_cosim.plots": {"planner"},
    "qlk_cosim.experiments": {"planner", "qlk_cosim.sim", "qlk_cosim.plots"},
    "qlk_cosim.nnmpc": {"planner", "qlk_cosim.sim", "qlk_cosim.experiments"},
}
OURS = ("planner", "qlk_cosim.sim", "qlk_cosim.plots", "qlk_cosim.experiments", "qlk_cosim.nnmpc")


def _imports(path: Path) -> set[str]:
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.add(node.module)
            out.update(f"{node.module}.{a.name}" for a in node.names)
    return out


def _layer(module: str) -> str | None:
    return next((p for p in OURS if module == p or module.startswith(p + ".")), None)


@pytest.mark.parametrize("package", list(ALLOWED))
def test_package_imports_only_the_layers_below_it(package):
    folder = ROOT.joinpath(*package.split("."))
    bad = []
    for path in sorted(folder.rglob("*.py")):
        for mod in _imports(path):
            layer = _layer(mod)
            if mod.startswith(("planner", "qlk_cosim")) and layer is None and mod != "qlk_cosim":
                bad.append(f"{path.relative_to(ROOT)}: {mod} (outside every layer)")
            elif layer and layer != package and layer not in ALLOWED[package]:
                bad.append(f"{path.relative_to(ROOT)}: {mod}")
    assert not bad, "\n".join(bad)


def test_planner_never_imports_sumo():
    sumo = ("libsumo", "traci", "sumolib")
    bad = [
        f"{p.relative_to(ROOT)}: {m}"
        for p in sorted((ROOT / "planner").rglob("*.py"))
        for m in _imports(p)
        if m.split(".")[0] in sumo
    ]
    assert not bad, "\n".join(bad)


def test_paths_the_packages_derive_from_their_own_place_exist():
    # A module moved into a subpackage must still find the repository's files.
    from qlk_cosim.experiments.provenance import CODE_ROOT
    from qlk_cosim.nnmpc.data import SCENARIO_DIR

    assert (CODE_ROOT / "pyproject.toml").is_file()
    assert any(SCENARIO_DIR.glob("*.sumocfg"))
