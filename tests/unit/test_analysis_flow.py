"""``analysis_flow`` and ``report_flow`` on a real temporary Prefect server over the small planted run:
every analysis file written, removal skipped without an export, the report's link artifact published."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from openmobile_core.config import Settings
from tasks.runtime import close_all
from tests.unit.analysis_helpers import analysis_run
from tests.unit.synthesis_helpers import RUN

pytestmark = [pytest.mark.prefect, pytest.mark.slow]


def test_analysis_and_report_flows(tmp_path_factory, prefect_server) -> None:
    from prefect.client.orchestration import get_client
    from prefect.client.schemas.filters import ArtifactFilter, ArtifactFilterKey

    from flows.analysis import analysis_flow, report_flow

    data = analysis_run(tmp_path_factory.mktemp("base"), tmp_path_factory.mktemp("flow") / "d")
    config = Settings.model_validate(
        {"data_dir": str(data), "orchestration": {"retries": 0, "retry_delay": 0}}
    ).model_dump(mode="json")
    try:
        result = analysis_flow(run=RUN, config=config)
        out = Path(result["out"])
        assert out == data / "analysis" / RUN
        for name in ("overlap.json", "overlap.png", "coverage.json", "coverage.png", "stats.json"):
            assert (out / name).is_file(), name
        assert result["removal"] is None  # no export yet: skipped, said so
        assert result["stats"]["steps"] == 18
        assert (
            json.loads((out / "overlap.json").read_text())["share_above"] == result["overlap"]["share_above"]
        )
        report = report_flow(run=RUN, config=config)
        index = Path(report["index"])
        assert index.is_file() and "overlap" in index.read_text()
        assert report["missing_images"] == 0
    finally:
        close_all()

    async def artifacts():
        async with get_client() as client:
            return await client.read_artifacts(
                artifact_filter=ArtifactFilter(
                    key=ArtifactFilterKey(any_=[f"report-{RUN}", f"analyze-{RUN}"])
                )
            )

    import asyncio

    found = {a.key: a for a in asyncio.run(artifacts())}
    # Prefect stores a link artifact as markdown: [text](link)
    assert f"[report of run {RUN}]({index.resolve().as_uri()})" in str(found[f"report-{RUN}"].data)
    assert "overlap" in str(found[f"analyze-{RUN}"].data)
