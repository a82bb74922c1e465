"""Instruction sets the analyses compare: a run's accepted tasks, any TSV/JSONL file, the packaged benchmark."""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from openmobile_core.errors import ConfigError
from openmobile_core.store import Store
from openmobile_core.store.tasks import TaskRepo

BENCHMARK_FILE = "androidworld_test_instructions.tsv"
BENCHMARK_NAME = "AndroidWorld test"


@dataclass(frozen=True, slots=True)
class Instruction:
    """One instruction and what is known of it: ``id`` is the task id or the file's row, ``app`` the
    package (empty for a file without one), ``strategy`` the synthesis strategy (empty for files)."""

    id: str
    text: str
    app: str = ""
    strategy: str = ""


def default_benchmark_path() -> Path:
    """The AndroidWorld test instructions shipped as package data."""
    return Path(str(resources.files("openmobile_core.analysis") / "data" / BENCHMARK_FILE))


def read_instructions(path: Path | str) -> list[Instruction]:
    """A TSV/CSV with an ``instruction`` column, or JSONL with an ``instruction`` key per line
    (optional ``id``, ``app``, ``strategy``). Raises ``ConfigError`` naming the file and line."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(f"{path}: instruction file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: cannot read instruction file: {exc}") from None
    rows = _jsonl(path, text) if path.suffix.lower() in (".jsonl", ".json") else _table(path, text)
    out: list[Instruction] = []
    for n, row in rows:
        value = row.get("instruction")
        if not isinstance(value, str) or not value.strip():
            raise ConfigError(f"{path}:{n}: no 'instruction' text")
        out.append(
            Instruction(
                str(row.get("id") or row.get("row") or n),
                " ".join(value.split()),
                str(row.get("app") or ""),
                str(row.get("strategy") or ""),
            )
        )
    if not out:
        raise ConfigError(f"{path}: no instructions")
    return out


def _jsonl(path: Path, text: str) -> list[tuple[int, dict]]:
    rows = []
    for n, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        try:
            row = json.loads(line)
        except json.JSONDecodeError as exc:
            raise ConfigError(f"{path}:{n}: not JSON: {exc.msg}") from None
        if not isinstance(row, dict):
            raise ConfigError(f"{path}:{n}: expected a JSON object with an 'instruction' key")
        rows.append((n, row))
    return rows


def _table(path: Path, text: str) -> list[tuple[int, dict]]:
    lines = text.splitlines()
    delimiter = "\t" if lines and "\t" in lines[0] else ","
    reader = csv.DictReader(text.splitlines(), delimiter=delimiter)
    if reader.fieldnames is None or "instruction" not in reader.fieldnames:
        raise ConfigError(f"{path}: expected a header row with an 'instruction' column")
    return [(n, row) for n, row in enumerate(reader, 2)]


def run_instructions(store: Store, run_id: str) -> list[Instruction]:
    """A run's accepted tasks (every synthesis strategy), in the store's stable order."""
    tasks = TaskRepo(store).tasks(run_id, status="accepted")
    if not tasks:
        raise ConfigError(f"run {run_id!r} has no accepted tasks: synthesize first")
    return [Instruction(t.id, " ".join(t.instruction.split()), t.app, t.strategy) for t in tasks]
