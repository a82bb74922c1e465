"""The LLaMA-Factory sharegpt export of a simulated run: schema rules, images, coordinates, rewrites,
byte-identical re-export, and an output folder that is replaced whole or not at all."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import pytest

from openmobile_core.errors import BlobNotFoundError, ExportError
from openmobile_core.export.coords import from_resized, smart_resize
from openmobile_core.export.options import ExportOptions
from openmobile_core.export.run import export_run
from openmobile_core.store.db import Store
from openmobile_core.store.rollout import TrajectoryRepo
from openmobile_core.ui.actions import grid_to_pixel, parse_tool_call
from tests.unit.export_helpers import build_run


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    store = Store(tmp_path_factory.mktemp("data"))
    played = build_run(store)
    yield store, played
    store.close()


def _export(store: Store, out: Path, **kw) -> tuple[list[dict], dict]:
    summary = export_run(store, "r1", ExportOptions(out=out, **kw))
    info = json.loads((out / "dataset_info.json").read_text())
    samples = []
    for entry in info.values():
        text = (out / entry["file_name"]).read_text()
        if entry["file_name"].endswith(".jsonl"):
            samples += [json.loads(line) for line in text.splitlines()]
        else:
            samples += json.loads(text)
    return samples, summary.as_dict()


def _step_of(sample: dict) -> tuple[str, int]:
    tid, _, index = sample["id"].rpartition("-")
    return tid, int(index)


def _tree(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


@pytest.mark.parametrize("history_images", [0, 2])
def test_image_tags_equal_images_and_every_image_exists(run, tmp_path, history_images):
    store, _ = run
    samples, summary = _export(store, tmp_path / "out", history_images=history_images)
    assert summary["samples"] == len(samples) > 0
    for s in samples:
        tags = sum(m["content"].count("<image>") for m in s["messages"])
        assert tags == len(s["images"]) >= 1
        for image in s["images"]:
            assert not os.path.isabs(image)
            assert (tmp_path / "out" / image).is_file()
    if history_images:
        # a later step shows up to 2 earlier screens besides its own, oldest first, its own last
        assert max(len(s["images"]) for s in samples) == 3
        for s in samples:
            tid, index = _step_of(s)
            steps = TrajectoryRepo(store).steps(tid)
            shas = [st.screenshot_sha for st in steps[max(0, index - 2) : index + 1]]
            assert [Path(p).stem for p in s["images"]] == shas


def test_samples_follow_llamafactory_sharegpt_rules(run, tmp_path):
    """The rules LLaMA-Factory's sharegpt converter and mm plugin enforce (it is not installed here)."""
    store, _ = run
    out = tmp_path / "out"
    samples, _ = _export(store, out)
    info = json.loads((out / "dataset_info.json").read_text())
    assert set(info) == {"openmobile_train", "openmobile_validation"}
    for entry in info.values():
        assert entry["formatting"] == "sharegpt"
        assert entry["columns"] == {"messages": "messages", "images": "images"}
        assert entry["tags"] == {
            "role_tag": "role",
            "content_tag": "content",
            "user_tag": "user",
            "assistant_tag": "assistant",
            "system_tag": "system",
        }
        assert (out / entry["file_name"]).is_file()
    for s in samples:
        roles = [m["role"] for m in s["messages"]]
        # an optional system turn first, then user/assistant alternating, ending on the assistant
        assert roles == ["system", "user", "assistant"]
        system, user, assistant = (m["content"] for m in s["messages"])
        assert "The screen's resolution is 999x999" in system and "<tools>" in system
        assert user.startswith("The user query: ") and user.endswith("<image>")
        assert re.fullmatch(r'Thought: .+\nAction: ".+"\n<tool_call>\n.+\n</tool_call>', assistant, re.S)
        assert "<image>" not in system + assistant


def test_grid_coordinates_map_back_within_one_pixel_of_the_executed_action(run, tmp_path):
    store, played = run
    samples, _ = _export(store, tmp_path / "out", sample_policies=("expert", "learner"))
    checked = 0
    for s in samples:
        tid, index = _step_of(s)
        action = parse_tool_call(s["messages"][2]["content"])
        executed = played.executed.get((tid, index))
        if action.coordinate is None:
            continue
        size = TrajectoryRepo(store).steps(tid)[index].screen_size
        assert executed is not None and executed[0] in ("tap", "long_press", "swipe")
        xs = [grid_to_pixel(action.coordinate[0], size[0]), grid_to_pixel(action.coordinate[1], size[1])]
        if action.coordinate2 is not None:
            xs += [
                grid_to_pixel(action.coordinate2[0], size[0]),
                grid_to_pixel(action.coordinate2[1], size[1]),
            ]
        assert all(abs(a - b) <= 1 for a, b in zip(xs, executed[1:], strict=True)), (s["id"], xs, executed)
        checked += 1
    assert checked >= 5


def test_qwen25vl_coordinates_are_pixels_of_the_smart_resized_image(run, tmp_path):
    store, played = run
    samples, _ = _export(store, tmp_path / "out", model_format="qwen25vl")
    checked = 0
    for s in samples:
        tid, index = _step_of(s)
        size = TrajectoryRepo(store).steps(tid)[index].screen_size
        h, w = smart_resize(size[1], size[0])
        assert (w, h) == (1092, 2408)  # 1080x2400 → multiples of 28
        assert f"The screen's resolution is {w}x{h}" in s["messages"][0]["content"]
        body = json.loads(re.search(r"<tool_call>\n(.*)\n</tool_call>", s["messages"][2]["content"]).group(1))
        args = body["arguments"]
        executed = played.executed.get((tid, index))
        for key, offset in (("coordinate", 1), ("coordinate2", 3)):
            if key not in args:
                continue
            x, y = args[key]
            assert 0 <= x < w and 0 <= y < h
            px, py = from_resized((x, y), size, (w, h))
            assert abs(px - executed[offset]) <= 1 and abs(py - executed[offset + 1]) <= 1
            checked += 1
    assert checked >= 3


def test_samples_are_expert_steps_with_rewritten_reasoning_and_the_full_history(run, tmp_path):
    store, played = run
    samples, summary = _export(store, tmp_path / "out")
    by_id = {s["id"]: s for s in samples}
    settings = next(t for t in played.trajectories if t.app == "com.android.settings")
    steps = TrajectoryRepo(store).steps(settings.id)
    # steps 0-1 are the learner's (history only), step 3's rewrite is empty (dropped)
    assert sorted(i for tid, i in map(_step_of, samples) if tid == settings.id) == [2, 4]
    last = by_id[f"{settings.id}-4"]["messages"]
    assert last[2]["content"].startswith(f"Thought: {steps[4].rewritten_thought}\n")
    assert f'Action: "{steps[4].rewritten_conclusion}"' in last[2]["content"]
    # the learner's erroneous steps stay in the history, by their summaries; rewritten ones by theirs
    assert (
        "Step 1: Click (step 1); Step 2: Back (step 2); Step 3: Rewritten click (step 3); Step 4: Click (step 4); "
        in last[1]["content"]
    )
    assert summary["dropped"]["step:empty_rewritten_thought"] == 1
    assert summary["dropped"]["trajectory:no_expert_step"] == 1
    originals, _ = _export(store, tmp_path / "plain", rewrite_reasoning=False)
    plain = {s["id"]: s for s in originals}[f"{settings.id}-4"]["messages"][2]["content"]
    assert plain.startswith(f"Thought: {steps[4].thought}\n")


def test_a_literal_image_tag_in_an_instruction_drops_the_sample_not_the_export(run, tmp_path):
    from dataclasses import replace

    store, played = run
    t = next(t for t in played.trajectories if t.app == "com.google.android.deskclock")
    repo = TrajectoryRepo(store)
    steps = repo.steps(t.id)
    try:
        repo.replace(replace(t, instruction="Describe the <image> on screen"), steps)
        samples, summary = _export(store, tmp_path / "out")
        assert summary["dropped"]["step:image_tag_in_text"] == 5
        assert not any(_step_of(s)[0] == t.id for s in samples)
        # and none of its screenshots was placed: every image file is some sample's
        used = {p for s in samples for p in s["images"]}
        placed = {str(p.relative_to(tmp_path / "out")) for p in (tmp_path / "out" / "images").rglob("*.png")}
        assert placed == used and summary["images"] == len(used)
    finally:
        repo.replace(t, steps)


@pytest.mark.parametrize("fmt", ["llamafactory", "jsonl", "parquet", "official"])
def test_reexport_with_the_same_options_is_byte_identical(run, tmp_path, fmt):
    store, _ = run
    a = export_run(store, "r1", ExportOptions(out=tmp_path / "a", format=fmt, model_format="qwen25vl"))
    b = export_run(store, "r1", ExportOptions(out=tmp_path / "b", format=fmt, model_format="qwen25vl"))
    assert a.samples == b.samples > 0
    first, second = _tree(tmp_path / "a"), _tree(tmp_path / "b")
    assert first.keys() == second.keys() and len(first) > 3
    assert first == second


def test_images_are_hard_linked_and_deduplicated(run, tmp_path):
    store, _ = run
    summary = export_run(store, "r1", ExportOptions(out=tmp_path / "out"))
    files = list((tmp_path / "out" / "images").rglob("*.png"))
    assert len(files) == summary.images == summary.linked_images
    for f in files:
        assert os.path.samefile(f, store.blobs.path(f.stem))
    # the images are not counted as written: the rest is a few JSON files
    assert summary.bytes_written < summary.image_bytes / 5


def test_existing_output_is_refused_unless_overwrite_and_then_replaced_whole(run, tmp_path):
    store, _ = run
    out = tmp_path / "out"
    export_run(store, "r1", ExportOptions(out=out))
    (out / "stale.txt").write_text("from before")
    with pytest.raises(ExportError, match="--overwrite"):
        export_run(store, "r1", ExportOptions(out=out))
    assert (out / "stale.txt").is_file()
    export_run(store, "r1", ExportOptions(out=out, overwrite=True, format="jsonl"))
    assert not (out / "stale.txt").exists() and (out / "trajectories.jsonl").is_file()
    assert not (out / "dataset_info.json").exists()
    foreign = tmp_path / "home"
    foreign.mkdir()
    (foreign / "thesis.tex").write_text("precious")
    with pytest.raises(ExportError, match="not an earlier export"):
        export_run(store, "r1", ExportOptions(out=foreign, overwrite=True))
    assert (foreign / "thesis.tex").read_text() == "precious"
    empty = tmp_path / "empty"
    empty.mkdir()
    export_run(store, "r1", ExportOptions(out=empty))
    assert (empty / "export.json").is_file()


def test_a_failed_export_leaves_no_half_dataset(tmp_path):
    with Store(tmp_path / "data") as store:
        played = build_run(store)
        victim = TrajectoryRepo(store).steps(played.trajectories[-1].id)[-1].screenshot_sha
        store.blobs.path(victim).unlink()
        out = tmp_path / "exports" / "out"
        with pytest.raises(BlobNotFoundError, match=victim):
            export_run(store, "r1", ExportOptions(out=out))
        assert not out.exists()
        assert list((tmp_path / "exports").iterdir()) == []  # the temp folder is gone too
        with pytest.raises(ExportError, match="no run 'nope'"):
            export_run(store, "nope", ExportOptions(out=out))
