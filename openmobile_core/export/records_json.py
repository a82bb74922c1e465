"""Trajectory and step records as plain JSON objects and back, losslessly (the JSONL export's codec).

Derived views ride along for readers (the action in pixels, the image path, the split) and are
ignored on the way back; everything a record holds is read back into an equal record.
"""

from __future__ import annotations

from dataclasses import asdict, fields
from typing import Any

from openmobile_core.export.coords import pixel_arguments
from openmobile_core.store.records.producer import Producer
from openmobile_core.store.records.rollout import MonitorRecord, StepRecord, TrajectoryRecord
from openmobile_core.ui.actions import Action

_STEP_FIELDS = tuple(f.name for f in fields(StepRecord))
_TRAJ_FIELDS = tuple(f.name for f in fields(TrajectoryRecord))


def _producer(d: dict[str, Any] | None) -> Producer | None:
    return Producer(**d) if d is not None else None


def step_to_json(step: StepRecord, image: str) -> dict[str, Any]:
    out = asdict(step)
    out["action"] = step.action.arguments()
    out["action_pixels"] = pixel_arguments(step.action, step.screen_size)
    out["other_action"] = step.other_action.arguments() if step.other_action is not None else None
    out["image"] = image
    return out


def step_from_json(d: dict[str, Any]) -> StepRecord:
    values = {k: d[k] for k in _STEP_FIELDS if k in d}
    values["action"] = Action.from_arguments(d["action"])
    if d.get("other_action") is not None:
        values["other_action"] = Action.from_arguments(d["other_action"])
    values["screen_size"] = tuple(d["screen_size"])
    values["call_ids"] = tuple(d.get("call_ids") or ())
    for key in ("producer", "other_producer", "rewrite_producer"):
        values[key] = _producer(d.get(key))
    monitor = d.get("monitor")
    if monitor is not None:
        values["monitor"] = MonitorRecord(
            monitor["deviated"],
            monitor["reason"],
            monitor.get("summary", ""),
            _producer(monitor.get("producer")),
        )
    return StepRecord(**values)


def trajectory_to_json(t: TrajectoryRecord, steps: list[dict[str, Any]], **extra: Any) -> dict[str, Any]:
    """``{"trajectory": {…}, "steps": [{…}, …], **extra}`` (``extra``: the split, the final image)."""
    return {"trajectory": asdict(t), "steps": steps, **extra}


def trajectory_from_json(d: dict[str, Any]) -> tuple[TrajectoryRecord, list[StepRecord]]:
    t = d["trajectory"]
    values = {k: t[k] for k in _TRAJ_FIELDS if k in t}
    values["judge_producer"] = _producer(t.get("judge_producer"))
    steps = [step_from_json(s) for s in d.get("steps", [])]
    return TrajectoryRecord(**values), steps
