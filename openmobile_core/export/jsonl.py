"""The trajectory JSONL export (``--format jsonl``), the lossless form: one line per trajectory with
every field of the trajectory and its steps (explicit indices, the action on the grid and in pixels,
actor, monitor verdicts, outcome signals, error recoveries), the task's goal checks and each step's
image path."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from openmobile_core.errors import ExportError
from openmobile_core.export.images import ImageSink
from openmobile_core.export.records_json import step_to_json, trajectory_from_json, trajectory_to_json
from openmobile_core.export.select import Selected
from openmobile_core.store.records.rollout import StepRecord, TrajectoryRecord

FILE = "trajectories.jsonl"


def jsonl_line(sel: Selected, sink: ImageSink, split: str, goal: dict[str, Any] | None) -> str:
    """``goal``: the task's goal (checks, expected answer) from the tasks table, when it is there."""
    samples = set(sel.samples)
    steps = []
    for s in sel.steps:
        d = step_to_json(s, sink.add(s.screenshot_sha))
        d["sample"] = s.index in samples
        steps.append(d)
    final = sink.add(sel.trajectory.final_screenshot_sha) if sel.trajectory.final_screenshot_sha else None
    row = trajectory_to_json(sel.trajectory, steps, split=split, final_image=final, goal=goal)
    return json.dumps(row, ensure_ascii=False, sort_keys=True) + "\n"


def read_jsonl(path: Path) -> list[tuple[TrajectoryRecord, list[StepRecord]]]:
    """Every trajectory of a JSONL export, as records equal to the ones exported."""
    out = []
    with open(path, encoding="utf-8") as fh:
        for n, line in enumerate(fh, 1):
            if not line.strip():
                continue
            try:
                row: dict[str, Any] = json.loads(line)
                out.append(trajectory_from_json(row))
            except (ValueError, KeyError, TypeError) as exc:
                raise ExportError(f"{path}:{n}: not a trajectory line: {exc}") from None
    return out
