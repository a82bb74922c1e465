"""Prefect tasks of the analyze and report stages: each runs one job of ``openmobile_core.analysis`` or
the report builder on the flow process's store, and returns plain data (paths as strings)."""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path

from prefect import task
from prefect.cache_policies import NO_CACHE

from openmobile_core.analysis.jobs import (
    benchmark_instructions,
    coverage_job,
    overlap_job,
    removal_job,
    stats_job,
    synthetic_instructions,
)
from openmobile_core.config import Settings
from openmobile_core.report.site import write_report
from tasks.runtime import client_for, embedder_for, store_for


def _files(paths: dict[str, Path]) -> dict[str, str]:
    return {k: str(v) for k, v in paths.items()}


@task(name="analyze-overlap", cache_policy=NO_CACHE, task_run_name="overlap:{run_id}")
def overlap_task(run_id: str, settings: Settings, out: str, benchmark: str | None = None) -> dict:
    synthetic = synthetic_instructions(store_for(settings.data_dir), run_id, None)
    result, paths = overlap_job(
        synthetic, benchmark_instructions(settings.analysis, benchmark), embedder_for(settings),
        settings.analysis, Path(out),
    )  # fmt: skip
    return {**result.summary(), "files": _files(paths)}


@task(name="analyze-coverage", cache_policy=NO_CACHE, task_run_name="coverage:{run_id}")
def coverage_task(run_id: str, settings: Settings, out: str, benchmark: str | None = None) -> dict:
    synthetic = synthetic_instructions(store_for(settings.data_dir), run_id, None)
    client = client_for(settings).bind(run_id=run_id, shard_id="analyze:coverage")
    result, paths = coverage_job(
        synthetic, benchmark_instructions(settings.analysis, benchmark), client, embedder_for(settings),
        settings.analysis, Path(out), seed=settings.seed,
    )  # fmt: skip
    return {"decomposer": result.decomposer, "final": result.final, "files": _files(paths)}


@task(name="analyze-stats", cache_policy=NO_CACHE, task_run_name="stats:{run_id}")
def stats_task(run_id: str, settings: Settings, out: str) -> dict:
    result, paths = stats_job(store_for(settings.data_dir), run_id, Path(out))
    return {**result.to_dict(), "files": _files(paths)}


@task(name="analyze-removal", cache_policy=NO_CACHE, task_run_name="removal:{run_id}")
def removal_task(
    run_id: str, settings: Settings, export: str, out: str, benchmark: str | None = None
) -> dict:
    subsets = removal_job(
        Path(export), benchmark_instructions(settings.analysis, benchmark), embedder_for(settings),
        settings.analysis, Path(out), seed=settings.seed, dataset_name=settings.export.dataset_name,
    )  # fmt: skip
    return {"out": out, "subsets": [asdict(s) for s in subsets]}


@task(name="report", cache_policy=NO_CACHE, task_run_name="report:{run_id}")
def report_task(run_id: str, settings: Settings, out: str, analysis_dir: str | None = None) -> dict:
    summary = write_report(
        store_for(settings.data_dir), run_id, Path(out),
        analysis_dir=Path(analysis_dir) if analysis_dir else None, page_size=settings.analysis.report_page_size,
    )  # fmt: skip
    return {"out": str(summary.out), "index": str(summary.out / "index.html"), "pages": summary.pages,
            "images": summary.images, "missing_images": summary.missing_images}  # fmt: skip
