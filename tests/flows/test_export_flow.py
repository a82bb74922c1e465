"""The export and import-official flows and their CLI commands on a real temporary Prefect server."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from openmobile_cli.main import app
from openmobile_core.config import Settings
from openmobile_core.store.rollout import TrajectoryRepo
from tasks.runtime import close_all, store_for
from tests.unit.export_helpers import build_run

pytestmark = [pytest.mark.prefect, pytest.mark.slow]


@pytest.fixture(scope="module")
def settings(tmp_path_factory, prefect_server):
    data_dir = tmp_path_factory.mktemp("export") / "data"
    settings = Settings.model_validate(
        {"data_dir": str(data_dir), "orchestration": {"retries": 0, "retry_delay": 0}}
    )
    build_run(store_for(data_dir))
    yield settings
    close_all()


def test_export_flow_writes_the_dataset_and_returns_its_summary(settings, tmp_path):
    from flows.export import export_flow

    out = tmp_path / "lf"
    summary = export_flow(
        run="r1", format="llamafactory", out=str(out), config=settings.model_dump(mode="json")
    )
    assert summary["samples"] == 11 and summary["trajectories"] == 4
    info = json.loads((out / "dataset_info.json").read_text())
    assert sum(len(json.loads((out / e["file_name"]).read_text())) for e in info.values()) == 11
    only = export_flow(
        run="r1",
        format="jsonl",
        out=str(tmp_path / "ei"),
        config=settings.model_dump(mode="json"),
        strategies=["error_intervention"],
        min_success="verified",
    )
    assert only["trajectories"] == 1  # the judged markor episode has no verified success


def test_cli_export_refuses_an_occupied_out_and_import_official_round_trips(settings, tmp_path):
    runner = CliRunner()
    base = ["--data-dir", str(settings.data_dir)]
    out = tmp_path / "official"
    result = runner.invoke(app, ["export", *base, "--run", "r1", "--format", "official", "--out", str(out)])
    assert result.exit_code == 0, result.output
    flat = " ".join(result.output.split())  # rich wraps lines at the console width
    assert "11 samples" in flat and "dropped: step:empty_rewritten_thought 1" in flat
    again = runner.invoke(app, ["export", *base, "--run", "r1", "--format", "official", "--out", str(out)])
    assert again.exit_code == 2 and "--overwrite" in " ".join(again.output.split())
    redo = runner.invoke(
        app,
        ["export", *base, "--run", "r1", "--format", "official", "--out", str(out), "--overwrite", "--json"],
    )
    assert redo.exit_code == 0, redo.output
    assert json.loads(redo.output.strip().splitlines()[-1])["samples"] == 11
    imported = runner.invoke(app, ["import", "official", str(out), *base, "--run", "back"])
    assert imported.exit_code == 0, imported.output
    assert "imported 4 trajectories (16 steps" in " ".join(imported.output.split())
    assert len(TrajectoryRepo(store_for(settings.data_dir)).trajectories("back")) == 4
    bad = runner.invoke(
        app, ["export", *base, "--run", "r1", "--out", str(tmp_path / "x"), "--strategy", "nope"]
    )
    assert bad.exit_code == 2 and "unknown strategy" in " ".join(bad.output.split())
