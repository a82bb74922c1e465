"""The stages that exist so far, chained: explore, build the memory of what was explored, synthesize
tasks from that memory.

What ``openmobile run`` runs. A stage with failed shards stops the chain: the next stage would
build on missing data (``openmobile rerun --failed`` completes them, then run again).
"""

from __future__ import annotations

from typing import Any

from prefect import flow

from flows.explore import explore_flow
from flows.memory import memory_flow
from flows.synthesize import synthesize_flow

STAGES = ("explore", "memory", "synthesize")


@flow(name="pipeline", log_prints=True)
def pipeline_flow(
    run: str,
    apps: list[str] | None = None,
    sessions_per_app: int | None = None,
    seed: int | None = None,
    config: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """Run every stage in ``STAGES`` order as a subflow; returns ``{stage: summary}`` for the stages
    that ran (a stage after one with failed shards is absent)."""
    summaries: dict[str, Any] = {}
    summaries["explore"] = explore_flow(
        run=run, apps=apps, sessions_per_app=sessions_per_app, seed=seed, config=config
    )
    if summaries["explore"]["failed"]:
        return summaries
    summaries["memory"] = memory_flow(run=run, seed=seed, config=config)
    if summaries["memory"]["failed"]:
        return summaries
    summaries["synthesize"] = synthesize_flow(run=run, seed=seed, config=config)
    return summaries
