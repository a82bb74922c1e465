"""The import layering of DESIGN §2, checked by walking every module's AST.

Every import counts, wherever it is written: at module level, inside a function, under
``TYPE_CHECKING``, relative or absolute. Three kinds of breach are reported: a package importing
a layer above it (or a library only one module may import), a core area importing an area later in
the in-core order, and any import cycle between modules of the project.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("openmobile_core", "tasks", "flows", "openmobile_cli")
# The in-core order, lowest first: an area may import its own rank and the ranks below.
CORE_ORDER: tuple[tuple[str, ...], ...] = (
    ("errors", "config", "ui"),
    ("sim",),
    ("device",),
    ("store",),
    ("llm",),
    ("explore",),
    ("memory",),
    ("synthesis", "rollout", "export", "analysis"),
    ("report",),
)
RANK = {area: i for i, group in enumerate(CORE_ORDER) for area in group}


def _modules(root: Path) -> dict[str, Path]:
    """Dotted module name → file, for every module of the project's packages under ``root``."""
    found: dict[str, Path] = {}
    for package in PACKAGES:
        for path in sorted((root / package).rglob("*.py")):
            parts = list(path.relative_to(root).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            found[".".join(parts)] = path
    return found


def _imported_names(module: str, path: Path, *, members: bool = False) -> set[str]:
    """The module named by every import statement anywhere in the file (relative ones resolved);
    with ``members`` also ``pkg.name`` for ``from pkg import name`` (``name`` may be a submodule)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")
                anchor = anchor[: len(anchor) - (node.level - 1)] if node.level > 1 else anchor
                base = ".".join(anchor) + (f".{node.module}" if node.module else "")
            names.add(base)
            if members:
                names.update(f"{base}.{alias.name}" for alias in node.names)
    return names


def _resolve(name: str, modules: dict[str, Path]) -> str | None:
    """The project module a dotted name lives in (``pkg.mod.Class`` → ``pkg.mod``), if any."""
    while name and name not in modules:
        name = name.rpartition(".")[0]
    return name or None


def import_graph(root: Path) -> dict[str, set[str]]:
    """Module → the project modules it imports."""
    modules = _modules(root)
    graph: dict[str, set[str]] = {}
    for module, path in modules.items():
        targets = {_resolve(n, modules) for n in _imported_names(module, path, members=True)}
        graph[module] = {t for t in targets if t is not None and t != module}
    return graph


def strongly_connected(graph: dict[str, set[str]]) -> list[list[str]]:
    """Tarjan's algorithm, iterative: the components with more than one module (the cycles)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    cycles: list[list[str]] = []
    for start in sorted(graph):
        if start in index:
            continue
        work = [(start, iter(sorted(graph[start])))]
        index[start] = low[start] = len(index)
        stack.append(start)
        on_stack.add(start)
        while work:
            node, successors = work[-1]
            for succ in successors:
                if succ not in index:
                    index[succ] = low[succ] = len(index)
                    stack.append(succ)
                    on_stack.add(succ)
                    work.append((succ, iter(sorted(graph.get(succ, ())))))
                    break
                if succ in on_stack:
                    low[node] = min(low[node], index[succ])
            else:
                work.pop()
                if work:
                    parent = work[-1][0]
                    low[parent] = min(low[parent], low[node])
                if low[node] == index[node]:
                    component = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        component.append(member)
                        if member == node:
                            break
                    if len(component) > 1:
                        cycles.append(sorted(component))
    return cycles


def _area(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if parts[0] == "openmobile_core" and len(parts) > 1 else None


def _rel(root: Path, module: str, modules: dict[str, Path]) -> str:
    return modules[module].relative_to(root).as_posix()


def violations(root: Path) -> list[str]:
    """Every breach of the layering rules among the project's packages under ``root``."""
    found: list[str] = []
    modules = _modules(root)
    for module, path in modules.items():
        rel = path.relative_to(root).as_posix()
        package = module.split(".")[0]
        for name in sorted(_imported_names(module, path)):
            top = name.split(".")[0]
            if package == "openmobile_core" and top in ("prefect", "flows", "tasks", "openmobile_cli"):
                found.append(f"{rel} imports {name} (the core must not import {top})")
            if package == "tasks" and top in ("flows", "openmobile_cli"):
                found.append(f"{rel} imports {name} (tasks sit below flows)")
            if package == "flows" and top == "openmobile_cli":
                found.append(f"{rel} imports {name} (nothing imports the CLI)")
            if package in ("tasks", "flows") and (name + ".").startswith("openmobile_core.sim."):
                found.append(f"{rel} imports {name} (apps and labels come from the pool, not the simulator)")
            if top in ("uiautomator2", "adbutils") and rel != "openmobile_core/device/u2.py":
                found.append(f"{rel} imports {name} (only openmobile_core/device/u2.py may)")
            if top == "litellm" and not rel.startswith("openmobile_core/llm/"):
                found.append(f"{rel} imports {name} (only openmobile_core/llm/ may)")
            if top == "duckdb" and not rel.startswith("openmobile_core/store/"):
                found.append(f"{rel} imports {name} (SQL lives in openmobile_core/store/)")
    graph = import_graph(root)
    for module, targets in sorted(graph.items()):
        area = _area(module)
        if area is None:
            continue
        if area not in RANK:
            found.append(f"{_rel(root, module, modules)}: core area {area!r} has no place in CORE_ORDER")
            continue
        for target in sorted(targets):
            other = _area(target)
            if other in RANK and RANK[other] > RANK[area]:
                found.append(
                    f"{_rel(root, module, modules)} imports {target} (core order: {area} sits below {other})"
                )
    for cycle in strongly_connected(graph):
        members = set(cycle)
        edges = sorted(f"{a} -> {b}" for a in cycle for b in sorted(graph[a]) if b in members)
        files = ", ".join(_rel(root, m, modules) for m in cycle)
        found.append(f"import cycle between {files}: {'; '.join(edges)}")
    return found


def test_project_respects_layering():
    assert violations(ROOT) == []


def _scratch(root: Path) -> None:
    for package in PACKAGES:
        (root / package).mkdir()
    (root / "openmobile_core/device").mkdir()
    (root / "openmobile_core/device/u2.py").write_text("import uiautomator2\nimport adbutils\n")


@pytest.mark.parametrize(
    "path, source",
    [
        ("openmobile_core/explore/bad.py", "import prefect\n"),
        ("openmobile_core/memory/bad.py", "from prefect import task\n"),
        ("openmobile_core/ui/bad.py", "import uiautomator2 as u2\n"),
        ("tasks/bad.py", "from adbutils import adb\n"),
        ("openmobile_core/memory/bad.py", "import litellm\n"),
        ("openmobile_core/memory/bad.py", "from flows.explore import explore_flow\n"),
        ("openmobile_core/memory/bad.py", "import duckdb\n"),
        ("tasks/bad.py", "def f():\n    from openmobile_core.sim.apps import all_apps\n"),
        ("flows/bad.py", "import openmobile_core.sim\n"),
    ],
)
def test_layering_check_catches_breaches(tmp_path: Path, path: str, source: str):
    _scratch(tmp_path)
    target = tmp_path / path
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(source)
    found = violations(tmp_path)
    assert len(found) == 1 and path in found[0], found


@pytest.mark.parametrize(
    "importer, source",
    [
        ("openmobile_core/store/records.py", "from openmobile_core.memory.build import ALL_APPS\n"),
        ("openmobile_core/ui/actuation.py", "def f():\n    from openmobile_core.device.base import Device\n"),
        (
            "openmobile_core/store/records.py",
            "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from ..memory import build\n",
        ),
    ],
)
def test_layering_check_catches_an_upward_import_in_the_core(tmp_path: Path, importer: str, source: str):
    _scratch(tmp_path)
    for path in ("openmobile_core/memory/build.py", "openmobile_core/device/base.py"):
        (tmp_path / path).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / path).write_text("X = 1\n")
    (tmp_path / importer).parent.mkdir(parents=True, exist_ok=True)
    (tmp_path / importer).write_text(source)
    found = violations(tmp_path)
    assert len(found) == 1 and importer in found[0] and "core order" in found[0], found


def test_layering_check_catches_a_cycle_through_hidden_imports(tmp_path: Path):
    _scratch(tmp_path)
    sim = tmp_path / "openmobile_core/sim"
    sim.mkdir()
    (sim / "__init__.py").write_text("")
    (sim / "phone.py").write_text("from openmobile_core.sim.render import paint\n")
    # The way back is hidden: relative, inside a function, and under TYPE_CHECKING.
    (sim / "render.py").write_text(
        "from typing import TYPE_CHECKING\n"
        "if TYPE_CHECKING:\n    from .xmldump import dump\n"
        "def paint():\n    pass\n"
    )
    (sim / "xmldump.py").write_text("def dump():\n    from . import phone\n")
    (tmp_path / "openmobile_cli/a.py").write_text("import openmobile_cli.b\n")
    (tmp_path / "openmobile_cli/b.py").write_text("def f():\n    from openmobile_cli import a\n")
    found = violations(tmp_path)
    assert len(found) == 2 and all(f.startswith("import cycle") for f in found), found
    sim_cycle = next(f for f in found if "sim" in f)
    for module in ("phone.py", "render.py", "xmldump.py"):
        assert f"openmobile_core/sim/{module}" in sim_cycle
    assert "openmobile_core.sim.xmldump -> openmobile_core.sim.phone" in sim_cycle


def test_layering_check_passes_an_acyclic_downward_tree(tmp_path: Path):
    _scratch(tmp_path)
    (tmp_path / "openmobile_core/memory").mkdir()
    (tmp_path / "openmobile_core/memory/stage.py").write_text(
        "from openmobile_core.store import db\nfrom openmobile_core.errors import ConfigError\n"
    )
    (tmp_path / "openmobile_core/store").mkdir()
    (tmp_path / "openmobile_core/store/db.py").write_text("import duckdb\nfrom ..sim import phone\n")
    (tmp_path / "openmobile_core/sim").mkdir()
    (tmp_path / "openmobile_core/sim/phone.py").write_text("from openmobile_core import errors\n")
    (tmp_path / "openmobile_core/errors.py").write_text("")
    (tmp_path / "flows/explore.py").write_text("from tasks.explore import t\n")
    (tmp_path / "tasks/explore.py").write_text("from openmobile_core.memory.stage import x\n")
    assert violations(tmp_path) == []
