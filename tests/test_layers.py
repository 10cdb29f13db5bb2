"""The house's import rules: the companion imports only its own dependencies, and ``sitl`` is
layered so that it imports only downwards (world <- harness <- studies), with no cycle
between its packages. Every import counts, at the top of a module or inside a function."""

from __future__ import annotations

import ast
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

from conftest import ROOT

#: What ``pip install es-soaring`` installs for the companion (pyproject's base dependencies).
COMPANION_DEPENDENCIES = {"pymavlink", "numpy", "yaml", "casadi"}

#: sitl's packages (a subpackage, or a module at sitl's top) by layer, lowest first.
LAYERS = {
    "world": {"wind", "gusts", "turbulence", "marine_turbulence", "air", "autopilot", "aircraft", "plants", "bridge"},
    "harness": {"shipped", "figures", "run"},
    "studies": {"paper", "optimal", "soar", "campaign", "demo"},
    "command line": {"__main__", "__init__"},
}
RANK = {package: rank for rank, packages in enumerate(LAYERS.values()) for package in packages}


def _imports(path: Path) -> list[str]:
    """Every module ``path`` imports (absolute names; relative imports resolved)."""
    tree = ast.parse(path.read_text())
    parts = path.relative_to(ROOT).with_suffix("").parts
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = list(parts[:-node.level])
                out.append(".".join(base + ([node.module] if node.module else [])))
            else:
                out.append(node.module or "")
    return out


def _package(module: str) -> str | None:
    """``sitl.run.report`` -> ``run``; None outside sitl."""
    parts = module.split(".")
    return parts[1] if parts[0] == "sitl" and len(parts) > 1 else None


def test_the_companion_imports_nothing_outside_its_dependencies():
    stdlib = set(sys.stdlib_module_names)
    for path in sorted((ROOT / "companion").glob("*.py")):
        for module in _imports(path):
            top = module.split(".")[0]
            assert top in stdlib | COMPANION_DEPENDENCIES | {"companion"}, f"{path.name} imports {module}"


def test_the_companion_runs_with_none_of_the_labs_packages_loaded():
    """In a process: the whole companion imported, no sitl, JSBSim, SciPy, Matplotlib, Dask, PyArrow; nor
    CasADi, which only the planner imports when it plans (a companion flying the paper's ESCs never loads it)."""
    code = ("import sys, companion.__main__, companion.app, companion.config, companion.loop; "
            "companion.__main__.build_parser(); "
            "lab = ('sitl', 'jsbsim', 'scipy', 'matplotlib', 'dask', 'distributed', 'pyarrow', 'casadi'); "
            "print(sorted({m.split('.')[0] for m in sys.modules if m.split('.')[0] in lab}))")
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"


def test_sitl_imports_only_downwards_and_its_packages_have_no_cycle():
    edges: dict[str, set[str]] = defaultdict(set)
    upward = []
    for path in sorted((ROOT / "sitl").rglob("*.py")):
        here = path.relative_to(ROOT / "sitl").parts[0].removesuffix(".py")
        assert here in RANK, f"sitl/{here} is in no layer of tests/test_layers.py"
        for module in _imports(path):
            there = _package(module)
            if there is None or there == here:
                continue
            assert there in RANK, f"{path} imports {module}: sitl/{there} is in no layer"
            edges[here].add(there)
            if RANK[there] > RANK[here]:
                upward.append(f"{path.relative_to(ROOT)} imports {module}")
    assert not upward, "\n".join(upward)
    # no cycle between packages (within a layer too): a depth-first search over the edges
    state: dict[str, int] = {}

    def visit(node: str, trail: list[str]) -> None:
        state[node] = 1
        for nxt in sorted(edges[node]):
            assert state.get(nxt) != 1, f"import cycle: {' -> '.join(trail + [node, nxt])}"
            if nxt not in state:
                visit(nxt, trail + [node])
        state[node] = 2

    for node in sorted(edges):
        if node not in state:
            visit(node, [])


def test_the_companion_never_imports_sitl_and_its_modules_have_no_cycle():
    edges = {p.stem: {m.split(".")[1] for m in _imports(p) if m.startswith("companion.")}
             for p in (ROOT / "companion").glob("*.py")}
    assert not any(m.startswith("sitl") for p in (ROOT / "companion").glob("*.py") for m in _imports(p))
    done: set[str] = set()

    def visit(node: str, trail: tuple[str, ...]) -> None:
        assert node not in trail, f"import cycle: {' -> '.join(trail + (node,))}"
        if node in done:
            return
        for nxt in sorted(edges.get(node, ())):
            visit(nxt, trail + (node,))
        done.add(node)

    for node in sorted(edges):
        visit(node, ())
