"""The Parquet export (``--format parquet``): ``steps.parquet`` and ``trajectories.parquet`` with
flat, typed columns for analysis, images as paths relative to the export dir (and, asked, their
bytes), loadable with ``datasets.load_dataset("parquet", data_files=…)``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from openmobile_core.export.coords import pixel_arguments
from openmobile_core.export.images import ImageSink
from openmobile_core.export.select import Selected, reasoning
from openmobile_core.store.blobs import BlobStore

STEPS_FILE = "steps.parquet"
TRAJECTORIES_FILE = "trajectories.parquet"

_STEP_SCHEMA = [
    ("trajectory_id", pa.string()),
    ("step_index", pa.int32()),
    ("split", pa.string()),
    ("app", pa.string()),
    ("strategy", pa.string()),
    ("actor", pa.string()),
    ("sample", pa.bool_()),
    ("action_type", pa.string()),
    ("action", pa.string()),  # mobile_use arguments JSON, 0–999 grid
    ("action_pixels", pa.string()),  # the same in screen pixels
    ("width", pa.int32()),
    ("height", pa.int32()),
    ("thought", pa.string()),
    ("summary", pa.string()),
    ("sample_thought", pa.string()),  # what a sample shows (rewritten when present)
    ("sample_conclusion", pa.string()),
    ("intervention", pa.bool_()),
    ("monitor_deviated", pa.bool_()),
    ("monitor_reason", pa.string()),
    ("error_recovery", pa.bool_()),
    ("distance", pa.int32()),
    ("producer_backend", pa.string()),
    ("producer_model", pa.string()),
    ("image", pa.string()),
]
_TRAJ_SCHEMA = [
    ("id", pa.string()),
    ("split", pa.string()),
    ("task_id", pa.string()),
    ("app", pa.string()),
    ("strategy", pa.string()),
    ("round", pa.int32()),
    ("instruction", pa.string()),
    ("steps", pa.int32()),
    ("samples", pa.int32()),
    ("end_reason", pa.string()),
    ("success", pa.bool_()),
    ("success_source", pa.string()),
    ("verified_success", pa.bool_()),
    ("judge_success", pa.bool_()),
    ("agent_claimed_success", pa.bool_()),
    ("error_recoveries", pa.int32()),
    ("interventions", pa.int32()),
    ("expert_steps", pa.int32()),
    ("learner_steps", pa.int32()),
    ("expert_model", pa.string()),
    ("learner_model", pa.string()),
    ("answer", pa.string()),
]


class ParquetWriter:
    """Collects rows per trajectory, then writes both files (one row group each: a re-export of the
    same rows is the same bytes)."""

    def __init__(self, sink: ImageSink, blobs: BlobStore, *, embed_images: bool, use_rewritten: bool) -> None:
        self.sink = sink
        self.blobs = blobs
        self.embed = embed_images
        self.use_rewritten = use_rewritten
        self.steps: list[dict[str, Any]] = []
        self.trajectories: list[dict[str, Any]] = []

    def add(self, sel: Selected, split: str) -> None:
        t = sel.trajectory
        samples = set(sel.samples)
        for s in sel.steps:
            thought, conclusion = reasoning(s, self.use_rewritten)
            row = {
                "trajectory_id": t.id,
                "step_index": s.index,
                "split": split,
                "app": t.app,
                "strategy": t.strategy,
                "actor": s.actor,
                "sample": s.index in samples,
                "action_type": s.action.type,
                "action": s.action.to_json(),
                "action_pixels": json.dumps(pixel_arguments(s.action, s.screen_size), sort_keys=True),
                "width": s.screen_size[0],
                "height": s.screen_size[1],
                "thought": s.thought,
                "summary": s.summary,
                "sample_thought": thought,
                "sample_conclusion": conclusion,
                "intervention": s.intervention,
                "monitor_deviated": s.monitor.deviated if s.monitor is not None else None,
                "monitor_reason": s.monitor.reason if s.monitor is not None else None,
                "error_recovery": s.error_recovery,
                "distance": s.distance,
                "producer_backend": s.producer.backend,
                "producer_model": s.producer.model,
                "image": self.sink.add(s.screenshot_sha),
            }
            if self.embed:
                row["image_bytes"] = self.blobs.get(s.screenshot_sha)
            self.steps.append(row)
        self.trajectories.append(
            {
                **{
                    name: getattr(t, name) for name, _ in _TRAJ_SCHEMA if hasattr(t, name) and name != "steps"
                },
                "split": split,
                "steps": len(sel.steps),
                "samples": len(sel.samples),
            }
        )

    def write(self, root: Path) -> list[str]:
        step_schema = list(_STEP_SCHEMA) + ([("image_bytes", pa.binary())] if self.embed else [])
        for rows, schema, name in (
            (self.steps, step_schema, STEPS_FILE),
            (self.trajectories, _TRAJ_SCHEMA, TRAJECTORIES_FILE),
        ):
            table = pa.Table.from_pylist(rows, schema=pa.schema(schema))
            pq.write_table(table, root / name, compression="zstd", row_group_size=max(1, len(rows)))
        return [STEPS_FILE, TRAJECTORIES_FILE]
