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


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imported_modules(path: Path, module: str, known: set[str]) -> set[str]:
    """The modules of ``known`` that ``path`` (module ``module``) imports anywhere: at
    module level, inside functions or under TYPE_CHECKING; ``from M import x`` counts as
    importing ``M.x`` when that is a module, else ``M``."""
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name in known)
        elif isinstance(node, ast.ImportFrom):
            src = node.module or ""
            if node.level:  # relative: from the package, one level up per extra dot
                up = package.split(".")[: len(package.split(".")) - node.level + 1]
                src = ".".join([*up, *([node.module] if node.module else [])])
            for a in node.names:
                target = f"{src}.{a.name}" if f"{src}.{a.name}" in known else src
                if target in known:
                    out.add(target)
    out.discard(module)
    return out


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return sorted(out)


def _import_graph() -> dict[str, set[str]]:
    paths = sorted(p for pkg in ("planner", "qlk_cosim") for p in (ROOT / pkg).rglob("*.py"))
    known = {_module_name(p) for p in paths}
    return {_module_name(p): _imported_modules(p, _module_name(p), known) for p in paths}


def test_modules_import_one_another_without_a_circle():
    cycles = _cycles(_import_graph())
    assert not cycles, "import circles: " + "; ".join(" <-> ".join(c) for c in cycles)


def test_the_circle_finder_sees_a_circle_through_three_modules():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert _cycles(graph) == [["a", "b", "c"]]
