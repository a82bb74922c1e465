"""Trajectory JSONL (lossless round trip), Parquet loaded with 🤗 datasets, and the dataset card."""

from __future__ import annotations

import io
import json

import pytest
from PIL import Image

from openmobile_core.export.jsonl import read_jsonl
from openmobile_core.export.options import ExportOptions
from openmobile_core.export.run import export_run
from openmobile_core.store.db import Store
from openmobile_core.store.rollout import TrajectoryRepo
from tests.unit.export_helpers import build_run


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    store = Store(tmp_path_factory.mktemp("data"))
    played = build_run(store)
    yield store, played
    store.close()


def test_jsonl_round_trips_into_the_same_records(run, tmp_path):
    store, played = run
    summary = export_run(store, "r1", ExportOptions(out=tmp_path / "out", format="jsonl", min_success="any"))
    back = read_jsonl(tmp_path / "out" / "trajectories.jsonl")
    repo = TrajectoryRepo(store)
    # min_success=any keeps the failure too; the learner-only switching one has no expert step
    assert len(back) == summary.trajectories == 5
    for trajectory, steps in back:
        assert trajectory == repo.trajectory(trajectory.id)
        assert steps == repo.steps(trajectory.id)
        assert [s.index for s in steps] == list(range(len(steps)))
    lines = [json.loads(line) for line in (tmp_path / "out" / "trajectories.jsonl").read_text().splitlines()]
    first = lines[0]["steps"][0]
    assert {"action", "action_pixels", "actor", "monitor", "image", "sample", "index"} <= set(first)
    for line in lines:
        for step in line["steps"]:
            assert (tmp_path / "out" / step["image"]).is_file()
            if "coordinate" in step["action"]:
                executed = played.executed[(line["trajectory"]["id"], step["index"])]
                assert step["action_pixels"]["coordinate"] == list(executed[1:3])
    assert {line["split"] for line in lines} == {"train", "validation"}
    goals = {line["trajectory"]["task_id"]: line["goal"] for line in lines}
    assert goals["t-settings"]["checks"] == [
        {"app": "com.android.settings", "name": "wifi_is", "args": [True]}
    ]
    assert goals["t-clock"] is None  # no task row: nothing invented


@pytest.mark.parametrize("embed", [False, True])
def test_parquet_loads_with_datasets_and_its_images_open(run, tmp_path, embed):
    datasets = pytest.importorskip("datasets")
    store, _ = run
    out = tmp_path / "out"
    summary = export_run(store, "r1", ExportOptions(out=out, format="parquet", embed_images=embed))
    # the two files have different columns: one load each, as docs/export.md shows
    steps, trajs = (
        datasets.load_dataset(
            "parquet", data_files=str(out / name), split="train", cache_dir=str(tmp_path / "hf-cache")
        )
        for name in ("steps.parquet", "trajectories.parquet")
    )
    assert len(trajs) == summary.trajectories == 4
    assert len(steps) == summary.steps == 16
    assert sum(steps["sample"]) == summary.samples == 11
    assert sum(trajs["samples"]) == summary.samples
    repo = TrajectoryRepo(store)
    for row in steps:
        record = repo.steps(row["trajectory_id"])[row["step_index"]]
        with Image.open(out / row["image"]) as im:
            assert im.size == (row["width"], row["height"]) == record.screen_size
        assert (out / row["image"]).read_bytes() == store.blobs.get(record.screenshot_sha)
        assert json.loads(row["action"]) == record.action.arguments()
        if embed:
            assert Image.open(io.BytesIO(row["image_bytes"])).size == record.screen_size
    assert ("image_bytes" in steps.column_names) == embed


def test_dataset_card_counts_what_was_exported(run, tmp_path):
    store, _ = run
    export_run(store, "r1", ExportOptions(out=tmp_path / "out", split_by="app"))
    card = (tmp_path / "out" / "README.md").read_text()
    assert card.startswith("---\n")
    assert "4 trajectories, 16 steps, 11 samples" in card
    assert "| com.google.android.deskclock | expert | 1 | 5 |" in card
    assert "| trajectory:no_expert_step | 1 |" in card
    assert "error recoveries: 2 in 2 trajectories" in card
    assert '"split_by": "app"' in card and "offline:planner (offline)" in card
    manifest = json.loads((tmp_path / "out" / "export.json").read_text())
    assert manifest["samples"] == 11 and manifest["options"]["split_by"] == "app"
