"""The pipeline flow on a real temporary Prefect server: one app that never starts fails its explore
shard; the later stages run for the other app; the flow run ends Failed with the table of what
failed; nothing swallows the failure (Prefect and the shards table both say failed, with the error)."""

from __future__ import annotations

import asyncio

import pytest

from openmobile_core.config import Settings
from openmobile_core.store.rollout import TrajectoryRepo
from openmobile_core.store.runs import RunRepo
from tasks.runtime import close_all, store_for

pytestmark = [pytest.mark.prefect, pytest.mark.slow]
BROKEN, GOOD = "org.tasks", "com.arduia.expense"


@pytest.fixture(autouse=True)
def _fresh_runtime():
    yield
    close_all()


def _runs(flow_run_id: str):
    """(the flow run, its subflow runs, the task runs of every one of them) from the server."""
    from prefect.client.orchestration import get_client
    from prefect.client.schemas.filters import FlowRunFilter, FlowRunFilterParentFlowRunId, TaskRunFilter

    async def fetch():
        async with get_client() as client:
            parent = await client.read_flow_run(flow_run_id)
            children = await client.read_flow_runs(
                flow_run_filter=FlowRunFilter(
                    parent_flow_run_id=FlowRunFilterParentFlowRunId(any_=[parent.id])
                )
            )
            task_runs = await client.read_task_runs(task_run_filter=TaskRunFilter())
            ids = {c.id for c in children}
            return parent, children, [t for t in task_runs if t.flow_run_id in ids]

    return asyncio.run(fetch())


def test_a_failed_app_lets_the_others_finish_and_fails_the_run_with_a_table(prefect_server, data_dir):
    from prefect.artifacts import Artifact

    from flows.pipeline import PipelineFailed, PipelineParams, StageBudgets, StageSwitches, pipeline_flow

    settings = Settings.model_validate(
        {
            "data_dir": str(data_dir),
            "devices": {"spec": "sim:2", "sim": {"broken_apps": [BROKEN]}},
            "explore": {"steps": 3},
            "orchestration": {"retries": 1, "retry_delay": 0.0},
        }
    )
    params = PipelineParams(
        run="p1",
        apps=[BROKEN, GOOD],
        budgets=StageBudgets(sessions_per_app=1, rollout_limit=1),
        stages=StageSwitches(analyze=False),
    )
    state = pipeline_flow(params=params, config=settings.model_dump(mode="json"), return_state=True)
    assert state.is_failed()
    with pytest.raises(PipelineFailed) as caught:
        state.result()
    failed = caught.value
    assert [(f["stage"], f["shard"]) for f in failed.failures] == [("explore", BROKEN)]
    assert "does not start" in failed.failures[0]["error"]
    # The later stages ran for the app that succeeded, and only for it.
    assert list(failed.summaries["memory"]["done"]) == [GOOD]
    assert list(failed.summaries["synthesize"]["done"]) == [GOOD]
    assert [n.split(":")[0] for n in failed.summaries["rollout"]["done"]] == [GOOD]
    # The export still ran (over the good app's trajectories) and wrote a dataset.
    assert (data_dir / "export" / "dataset_info.json").is_file()
    store = store_for(data_dir)
    assert {t.app for t in TrajectoryRepo(store).trajectories("p1")} == {GOOD}
    shards = {(s.stage, s.app): s for s in RunRepo(store).shards(run_id="p1")}
    assert shards[("explore", BROKEN)].status == "failed"
    assert "does not start" in (shards[("explore", BROKEN)].last_error or "")
    assert not any(app == BROKEN for stage, app in shards if stage != "explore")
    assert all(s.status == "done" for (_, app), s in shards.items() if app == GOOD)

    # In Prefect: the run is named after the run id, its explore task run for the broken app is Failed
    # and tagged, and the pipeline's summary names what failed.
    parent, children, task_runs = _runs(str(state.state_details.flow_run_id))
    assert parent.name == "p1-pipeline" and parent.state.is_failed()
    assert {c.name for c in children} >= {"p1-explore", "p1-memory", "p1-synthesize", "p1-export"}
    broken = [t for t in task_runs if t.name == f"explore:{BROKEN}"]
    assert broken and all(t.state.is_failed() for t in broken)
    assert {"run:p1", "stage:explore", f"app:{BROKEN}"} <= set(broken[0].tags)
    assert {"run:p1", "stage:pipeline"} <= set(parent.tags)
    assert all({"run:p1"} <= set(c.tags) for c in children)
    summary = Artifact.get("pipeline-p1")
    assert summary is not None and BROKEN in str(summary.data) and "rerun --failed" in str(summary.data)
