"""What a flow run and its task runs are called and tagged in the Prefect UI: runs are searchable by
run id, stage and app (``<run>-<stage>`` flow runs, ``<stage>:<package>`` task runs, tags
``run:<id>``, ``stage:<stage>``, ``app:<package>``)."""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator
from typing import Any

from prefect import tags
from prefect.runtime import flow_run


def run_tag(run: str) -> str:
    return f"run:{run}"


def stage_tag(stage: str) -> str:
    return f"stage:{stage}"


def app_tag(app: str) -> str:
    return f"app:{app}"


def _parameter(name: str) -> Any:
    params = flow_run.parameters or {}
    if name in params:
        return params[name]
    # The pipeline takes one parameter model (``params``): its fields, as a model or as JSON data.
    model = params.get("params")
    if isinstance(model, dict):
        return model.get(name)
    return getattr(model, name, None)


def flow_run_namer(stage: str, *qualifiers: str) -> Callable[[], str]:
    """A ``flow_run_name`` callable: ``<run>-<stage>`` plus the values of ``qualifiers`` (parameter
    names, e.g. the rollout's strategy) that are set; ``<stage>`` alone when the run is not known yet
    (``rerun`` of the latest run)."""

    def name() -> str:
        run = _parameter("run")
        parts = [str(run)] if run else []
        parts.append(stage)
        parts += [str(v) for v in (_parameter(q) for q in qualifiers) if v not in (None, "")]
        return "-".join(parts)

    return name


@contextlib.contextmanager
def stage_tags(run: str, stage: str) -> Iterator[None]:
    """Tags for every flow run and task run created inside: the run and the stage."""
    with tags(run_tag(run), stage_tag(stage)):
        yield


@contextlib.contextmanager
def shard_tags(run: str, stage: str, app: str) -> Iterator[None]:
    """Tags for one shard's task run: the run, the stage (``rollout.<strategy>``) and the app."""
    with tags(run_tag(run), stage_tag(stage), app_tag(app)):
        yield


def add_flow_run_tags(*wanted: str) -> None:
    """Add ``wanted`` to the current flow run's tags (however it was started: the CLI, a deployment,
    the pipeline), keeping the tags it has (a deployment's)."""
    from prefect.client.orchestration import get_client  # the client module is heavy; only flows call this

    run_id = flow_run.id
    if run_id is None:
        return
    with get_client(sync_client=True) as client:
        current = client.read_flow_run(run_id).tags or []
        if not set(wanted) <= set(current):
            client.update_flow_run(run_id, tags=sorted({*current, *wanted}))


def tag_flow_run(run: str, stage: str) -> None:
    """Tag the current flow run with its run and stage."""
    add_flow_run_tags(run_tag(run), stage_tag(stage))
