"""Dataset statistics of a small simulated run with planted trajectories, and the stats CLI."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from openmobile_core.analysis.stats import PAPER, dataset_stats
from openmobile_core.store import Store
from tests.unit.analysis_helpers import analysis_run
from tests.unit.synthesis_helpers import CONTACTS, RUN


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    return analysis_run(tmp_path_factory.mktemp("base"), tmp_path_factory.mktemp("stats") / "d")


def test_stats_of_the_planted_run(run_dir) -> None:
    with Store(run_dir) as store:
        s = dataset_stats(store, RUN)
    assert (s.instructions, s.instructions_generated, s.trajectories, s.steps) == (6, 7, 6, 18)
    assert s.kept_trajectories == 3 and s.samples == 6  # two expert steps in each successful one
    assert s.steps_per_trajectory == 3.0
    assert s.reasoning_words_per_step == 14.0
    assert s.error_recoveries_per_trajectory == {"error_intervention": 1.0}
    assert s.success_by_strategy == {"error_intervention": 0.5}
    assert s.success_by_source["checks"] == {"known": 6, "success_rate": 0.5}
    assert s.success_by_source["claimed"]["success_rate"] == 1.0
    assert s.success_by_source["judge"] == {"known": 0, "success_rate": None}
    assert s.app_names == (CONTACTS,) and s.functionalities > 0
    assert s.functionalities_touched is not None and 0 < s.functionalities_touched <= s.functionalities
    assert s.instructions_by_strategy == {"coupled": 2, "memory": 3, "reverse": 1}
    assert s.paper == PAPER


def test_stats_cli_json(run_dir, tmp_path) -> None:
    from openmobile_cli.main import app

    res = CliRunner().invoke(app, ["--data-dir", str(run_dir), "analyze", "stats", "--run", RUN, "--out",
                                   str(tmp_path), "--json"])  # fmt: skip
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert data["steps"] == 18 and data["samples"] == 6
    assert json.loads((tmp_path / "stats.json").read_text())["instructions"] == 6
    assert (tmp_path / "stats_error_recovery.png").is_file()
