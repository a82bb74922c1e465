"""``openmobile analyze coverage|overlap|removal`` on the small planted run."""

from __future__ import annotations

import itertools
import json

import pytest
from typer.testing import CliRunner

from openmobile_cli.main import app
from tests.unit.analysis_helpers import INSTRUCTIONS, analysis_run
from tests.unit.synthesis_helpers import RUN
from tests.unit.test_analysis_removal import _export


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    return analysis_run(tmp_path_factory.mktemp("base"), tmp_path_factory.mktemp("cli") / "d")


def _json(args) -> dict:
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout)


def test_coverage_of_a_run(run_dir) -> None:
    data = _json(["--data-dir", str(run_dir), "analyze", "coverage", "--run", RUN, "--json"])
    assert data["decomposer"].startswith("offline:rules")
    assert {"all", "strategy:memory", "strategy:coupled", "strategy:reverse"} <= set(data["curves"])
    for points in data["curves"].values():
        ys = [y for _, y in points]
        assert all(b >= a for a, b in itertools.pairwise(ys))
    assert data["curves"]["all"][-1][0] == sum(len(v) for v in INSTRUCTIONS.values())
    assert (run_dir / "analysis" / RUN / "coverage.png").is_file()


def test_overlap_of_a_run_uses_its_accepted_tasks(run_dir) -> None:
    data = _json(["--data-dir", str(run_dir), "analyze", "overlap", "--run", RUN, "--json"])
    assert data["synthetic_count"] == 6  # the filtered task is not counted
    assert {p["query"] for p in data["synthetic_nearest"]} == {t for v in INSTRUCTIONS.values() for t in v}


def test_removal_from_an_export_and_without_one(run_dir, tmp_path) -> None:
    _export(tmp_path / "export")
    data = _json(["--data-dir", str(run_dir), "analyze", "removal", "--run", RUN, "--export",
                  str(tmp_path / "export"), "--out", str(tmp_path / "sub"), "--json"])  # fmt: skip
    sizes = {s["name"]: len(s["removed"]) for s in data["subsets"]}
    assert sizes == {"full": 0, "minus_similar_10": 1, "minus_random_10": 1, "minus_similar_20": 2,
                     "minus_random_20": 2, "minus_similar_40": 4, "minus_random_40": 4}  # fmt: skip
    res = CliRunner().invoke(app, ["--data-dir", str(run_dir), "analyze", "removal", "--run", RUN])
    assert res.exit_code == 2 and "dataset_info.json" in res.output


def test_removal_from_the_runs_own_export(run_dir) -> None:
    """``openmobile export`` then ``analyze removal`` with defaults: the subsets come from the real
    LLaMA-Factory export of the planted run (its successful trajectories)."""
    res = CliRunner().invoke(
        app, ["--data-dir", str(run_dir), "export", "--run", RUN, "--min-success", "any"]
    )
    assert res.exit_code == 0, res.output
    data = _json(["--data-dir", str(run_dir), "analyze", "removal", "--run", RUN, "--json"])
    subsets = {s["name"]: s for s in data["subsets"]}
    assert subsets["full"]["instructions"] == 6 and not subsets["full"]["removed"]
    assert len(subsets["minus_similar_40"]["removed"]) == 2  # round(6 · 0.4)
    assert set(subsets["minus_similar_40"]["removed"]) <= {t for v in INSTRUCTIONS.values() for t in v}
    out = run_dir / "analysis" / RUN / "removal"
    rows = json.loads((out / subsets["minus_similar_40"]["file"]).read_text())
    assert len(rows) == subsets["minus_similar_40"]["samples"] > 0
    assert all((out / image).is_file() for r in rows for image in r["images"])
