"""Removal subsets: exact sizes, the most benchmark-similar instructions removed, seeded random removals."""

from __future__ import annotations

import json

import pytest

from openmobile_core.analysis.instructions import default_benchmark_path, read_instructions
from openmobile_core.analysis.overlap import similarity_matrix
from openmobile_core.analysis.removal import removal_count, write_subsets
from openmobile_core.errors import ConfigError
from openmobile_core.memory.embed import make_embedder

TEXTS = [
    "Turn wifi off.",
    "Turn bluetooth on.",
    "Delete the newest note in Markor.",
    "In Contacts, create a contact named Ann Lee",
    "Set an alarm for 7:30 am",
    "Rename the folder 'Work' to 'Jobs' in Files",
    "Add an expense of 12 dollars for lunch in Pro Expense",
    "Mark the task 'Pay rent' as done in Tasks",
    "Start the stopwatch in Clock",
    "Show the battery usage in Settings",
]


def _export(root, texts=TEXTS) -> None:
    (root / "images").mkdir(parents=True)
    samples = []
    for n, text in enumerate(texts):
        for step in range(2):
            image = f"images/{n}-{step}.png"
            (root / image).write_bytes(b"\x89PNG fake " + bytes([n, step]))
            user = f"The user query: {text}" + (
                "\nTask progress (You have done ...): Step 1: x; " if step else ""
            )
            samples.append({"id": f"traj{n}-{step}", "images": [image], "messages": [
                {"role": "system", "content": "tools"}, {"role": "user", "content": user + "<image>"},
                {"role": "assistant", "content": "Thought: go"}]})  # fmt: skip
    (root / "train.json").write_text(json.dumps(samples))
    info = {"openmobile_train": {"file_name": "train.json", "formatting": "sharegpt",
                                 "columns": {"messages": "messages", "images": "images"}}}  # fmt: skip
    (root / "dataset_info.json").write_text(json.dumps(info))


@pytest.fixture(scope="module")
def embedder():
    return make_embedder()


def test_removal_count_is_exact() -> None:
    assert [removal_count(10, p) for p in (10, 20, 40)] == [1, 2, 4]
    assert [removal_count(2800, p) for p in (10, 20, 40)] == [280, 560, 1120]
    assert removal_count(5, 10) == 1  # 0.5 rounds half up


def test_subsets(embedder, tmp_path) -> None:
    export, out = tmp_path / "export", tmp_path / "subsets"
    _export(export)
    benchmark = read_instructions(default_benchmark_path())
    subsets = {
        s.name: s for s in write_subsets(export, out, benchmark, embedder, percents=(10, 20, 40), seed=5)
    }
    assert set(subsets) == {"full", *(f"minus_{k}_{p}" for k in ("similar", "random") for p in (10, 20, 40))}
    sims = similarity_matrix(embedder, TEXTS, [b.text for b in benchmark]).max(axis=1)
    ranked = [t for _, t in sorted(zip(-sims, TEXTS, strict=True))]
    for p, k in ((10, 1), (20, 2), (40, 4)):
        similar, rand = subsets[f"minus_similar_{p}"], subsets[f"minus_random_{p}"]
        assert len(similar.removed) == len(rand.removed) == k
        assert set(similar.removed) == set(ranked[:k])  # the most similar ones
        assert similar.samples == rand.samples == 2 * (10 - k)
        rows = json.loads((out / similar.file_name).read_text())
        assert len(rows) == similar.samples
        assert not {
            r["messages"][1]["content"].split("\n")[0][16:].removesuffix("<image>") for r in rows
        } & set(similar.removed)
        assert all((out / img).is_file() for r in rows for img in r["images"])
    # the three instructions verbatim in AndroidWorld go first
    verbatim = {"Turn wifi off.", "Turn bluetooth on.", "Delete the newest note in Markor."}
    assert set(subsets["minus_similar_20"].removed) < verbatim < set(subsets["minus_similar_40"].removed)
    info = json.loads((out / "dataset_info.json").read_text())
    assert len(info) == 7 and all((out / v["file_name"]).is_file() for v in info.values())
    again = {s.name: s for s in write_subsets(export, tmp_path / "again", benchmark, embedder, seed=5)}
    other = {s.name: s for s in write_subsets(export, tmp_path / "other", benchmark, embedder, seed=6)}
    assert all(again[n].removed == subsets[n].removed for n in subsets)  # reproducible by seed
    assert any(
        other[f"minus_random_{p}"].removed != subsets[f"minus_random_{p}"].removed for p in (10, 20, 40)
    )


def test_bad_export_is_refused(embedder, tmp_path) -> None:
    benchmark = read_instructions(default_benchmark_path())
    with pytest.raises(ConfigError, match=r"dataset_info\.json"):
        write_subsets(tmp_path, tmp_path / "o", benchmark, embedder)
    _export(tmp_path / "e")
    with pytest.raises(ConfigError, match="another directory"):
        write_subsets(tmp_path / "e", tmp_path / "e", benchmark, embedder)
