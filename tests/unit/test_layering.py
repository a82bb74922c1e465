"""The import layering of DESIGN §2, checked by walking every module's AST."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
    return names


def _top(name: str) -> str:
    return name.split(".")[0]


def violations(root: Path) -> list[str]:
    """Every breach of the layering rules among the project's packages under ``root``."""
    found: list[str] = []
    for package in ("openmobile_core", "tasks", "flows", "openmobile_cli"):
        for path in sorted((root / package).rglob("*.py")):
            rel = path.relative_to(root).as_posix()
            for name in _imports(path):
                top = _top(name)
                if package == "openmobile_core" and top in ("prefect", "flows", "tasks", "openmobile_cli"):
                    found.append(f"{rel} imports {name} (the core must not import {top})")
                if package == "tasks" and top in ("flows", "openmobile_cli"):
                    found.append(f"{rel} imports {name} (tasks sit below flows)")
                if package == "flows" and top == "openmobile_cli":
                    found.append(f"{rel} imports {name} (nothing imports the CLI)")
                if top in ("uiautomator2", "adbutils") and rel != "openmobile_core/device/u2.py":
                    found.append(f"{rel} imports {name} (only openmobile_core/device/u2.py may)")
                if top == "litellm" and not rel.startswith("openmobile_core/llm/"):
                    found.append(f"{rel} imports {name} (only openmobile_core/llm/ may)")
                if top == "duckdb" and not rel.startswith("openmobile_core/store/"):
                    found.append(f"{rel} imports {name} (SQL lives in openmobile_core/store/)")
    return found


def test_project_respects_layering():
    assert violations(ROOT) == []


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
    ],
)
def test_layering_check_catches_breaches(tmp_path: Path, path: str, source: str):
    for package in ("openmobile_core", "tasks", "flows", "openmobile_cli"):
        (tmp_path / package).mkdir()
    (tmp_path / "openmobile_core/device").mkdir()
    (tmp_path / "openmobile_core/device/u2.py").write_text("import uiautomator2\nimport adbutils\n")
    target = tmp_path / path
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(source)
    found = violations(tmp_path)
    assert len(found) == 1 and path in found[0]
