"""The stages that exist so far, chained: explore, build the memory of what was explored, synthesize
tasks from that memory, roll the accepted tasks out (error-intervention switching by default),
export the trajectories as a LLaMA-Factory dataset, analyse the run (statistics, benchmark overlap,
functionality coverage, removal subsets) and write its HTML report.

What ``openmobile run`` runs. A stage with failed shards stops the chain: the next stage would
build on missing data (``openmobile rerun --failed`` completes them, then run again).
"""

from __future__ import annotations

from typing import Any

from prefect import flow

from flows.analysis import analysis_flow, report_flow
from flows.explore import explore_flow
from flows.export import export_flow
from flows.memory import memory_flow
from flows.rollout import accepted_tasks, rollout_flow
from flows.synthesize import synthesize_flow
from openmobile_core.config import Settings

# Stage families in pipeline order (rollout's stages are ``rollout.<strategy>[.r<round>]``).
STAGES = ("explore", "memory", "synthesize", "rollout")


@flow(name="pipeline", log_prints=True)
def pipeline_flow(
    run: str,
    apps: list[str] | None = None,
    sessions_per_app: int | None = None,
    seed: int | None = None,
    config: dict[str, Any] | None = None,
    rollout_strategy: str = "error_intervention",
    rollout_limit: int | None = None,
    export_format: str | None = "llamafactory",
    analyze: bool = True,
) -> dict[str, Any]:
    """Run every stage in ``STAGES`` order as a subflow; returns ``{stage: summary}`` for the stages
    that ran (a stage after one with failed shards is absent). The rollout plays the first
    ``rollout_limit`` accepted tasks per app (all when None) under ``rollout_strategy``; the export
    (``export_format``, None for none) replaces an earlier export of the pipeline in
    ``<data_dir>/export`` (never a folder that is not an export); with ``analyze`` the analyses and the
    report of the run follow (``<data_dir>/analysis/<run>``, ``<data_dir>/report/<run>``)."""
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
    if summaries["synthesize"]["failed"]:
        return summaries
    if not accepted_tasks(Settings.model_validate(config or {}), run):
        print(f"run {run}: no accepted tasks, nothing to roll out")
        return summaries
    summaries["rollout"] = rollout_flow(
        run=run, strategy=rollout_strategy, limit=rollout_limit, seed=seed, config=config
    )
    if summaries["rollout"]["failed"] or export_format is None:
        return summaries
    summaries["export"] = export_flow(run=run, format=export_format, config=config, overwrite=True)
    if analyze:
        summaries["analyze"] = analysis_flow(run=run, config=config, seed=seed)
        summaries["report"] = report_flow(run=run, config=config, seed=seed)
    return summaries
