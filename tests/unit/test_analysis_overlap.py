"""Overlap with a benchmark: the numbers against a plain reference loop, the file readers, and the same
numbers from Python and from the CLI's JSON."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from openmobile_core.analysis.instructions import Instruction, default_benchmark_path, read_instructions
from openmobile_core.analysis.overlap import overlap, write_overlap
from openmobile_core.errors import ConfigError
from openmobile_core.memory.embed import make_embedder

SYNTHETIC = [
    "Turn wifi off.",  # verbatim in AndroidWorld: similarity 1
    "Delete the newest note in Markor.",  # verbatim too
    "In Contacts, create a contact named Ann Lee with phone number 5550101",
    "Set an alarm for 7:30 am every weekday",
    "Play some jazz music on the speaker",
]


@pytest.fixture(scope="module")
def embedder():
    return make_embedder()


@pytest.fixture(scope="module")
def benchmark():
    return read_instructions(default_benchmark_path())


def _items(texts):
    return [Instruction(str(i), t) for i, t in enumerate(texts)]


def test_packaged_benchmark_is_androidworld_test(benchmark) -> None:
    assert len(benchmark) == 116
    assert benchmark[0].text == "Record an audio clip using Audio Recorder app and save it."


def test_overlap_matches_a_plain_reference(embedder, benchmark) -> None:
    result = overlap(_items(SYNTHETIC), benchmark, embedder, threshold=0.7, bins=10)
    vs = embedder.embed(SYNTHETIC)
    vb = embedder.embed([b.text for b in benchmark])
    best = []
    for i, v in enumerate(vs):
        sims = [float(np.dot(v, w) / (np.linalg.norm(v) * np.linalg.norm(w))) for w in vb]
        j = max(range(len(sims)), key=sims.__getitem__)
        best.append(sims[j])
        assert result.synthetic_nearest[i].nearest == benchmark[j].text
        assert math.isclose(result.synthetic_nearest[i].similarity, sims[j], abs_tol=1e-4)
    assert result.synthetic_nearest[0].similarity > 0.999
    assert math.isclose(result.share_above, sum(b > 0.7 for b in best) / len(best))
    assert 2 / 5 <= result.share_above < 1
    assert math.isclose(result.mean, sum(best) / len(best), abs_tol=1e-5)
    assert sum(result.histogram_counts) == len(SYNTHETIC)
    assert result.quantiles["q50"] == pytest.approx(float(np.quantile(best, 0.5)), abs=1e-5)
    # one nearest synthetic instruction per benchmark instruction, the verbatim one for its twin
    assert len(result.benchmark_nearest) == len(benchmark)
    wifi = [p for p in result.benchmark_nearest if p.query == "Turn wifi off."]
    assert wifi and all(p.nearest == "Turn wifi off." for p in wifi)


def test_files_written_with_the_same_numbers(embedder, benchmark, tmp_path) -> None:
    result = overlap(_items(SYNTHETIC), benchmark, embedder)
    paths = write_overlap(result, tmp_path)
    data = json.loads(paths["json"].read_text())
    assert data["share_above"] == result.share_above
    rows = list(csv.DictReader(paths["benchmark_csv"].open()))
    assert len(rows) == len(benchmark)
    assert float(rows[0]["similarity"]) == pytest.approx(max(p.similarity for p in result.benchmark_nearest))
    assert paths["plot"].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_reader_errors_name_the_file(tmp_path) -> None:
    bad = tmp_path / "bad.tsv"
    bad.write_text("text\nhello\n")
    with pytest.raises(ConfigError, match="instruction' column"):
        read_instructions(bad)
    jl = tmp_path / "x.jsonl"
    jl.write_text('{"instruction": "a"}\nnot json\n')
    with pytest.raises(ConfigError, match=r"x\.jsonl:2"):
        read_instructions(jl)
    jl.write_text('{"instruction": "Turn wifi on", "app": "com.android.settings"}\n\n')
    assert read_instructions(jl) == [Instruction("1", "Turn wifi on", "com.android.settings", "")]
    with pytest.raises(ConfigError, match="not found"):
        read_instructions(tmp_path / "missing.tsv")


def test_cli_json_has_the_python_numbers(embedder, benchmark, tmp_path) -> None:
    from openmobile_cli.main import app

    file = tmp_path / "mine.jsonl"
    file.write_text("".join(json.dumps({"instruction": t}) + "\n" for t in SYNTHETIC))
    out = tmp_path / "out"
    res = CliRunner().invoke(
        app, ["--data-dir", str(tmp_path / "d"), "analyze", "overlap", "--instructions", str(file),
              "--out", str(out), "--json"],
    )  # fmt: skip
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    expected = overlap(read_instructions(file), benchmark, embedder)
    assert data["share_above"] == expected.share_above
    assert data["mean"] == expected.mean
    assert [p["similarity"] for p in data["benchmark_nearest"]] == [
        p.similarity for p in expected.benchmark_nearest
    ]
    assert (out / "overlap.png").is_file() and data["files"]["plot"] == str(out / "overlap.png")
    missing = CliRunner().invoke(app, ["--data-dir", str(tmp_path / "d"), "analyze", "overlap",
                                       "--instructions", str(tmp_path / "nope.tsv")])  # fmt: skip
    assert missing.exit_code == 2 and "not found" in missing.output
