"""Prefect flows ``analyze`` (overlap, coverage, statistics, removal subsets of a run) and ``report``
(the static HTML site, published as a link artifact). Both run after export in the pipeline and are
deployable on their own; each reads the store the flow process owns."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from prefect import flow, get_run_logger
from prefect.artifacts import create_link_artifact, create_markdown_artifact

from flows.entry import configure_process, flow_settings, run_settings
from flows.naming import flow_run_namer, tag_flow_run
from flows.sharding import artifact_key
from openmobile_core.config import Settings
from openmobile_core.errors import ConfigError
from tasks.analysis import coverage_task, overlap_task, removal_task, report_task, stats_task
from tasks.retry import with_retries

ANALYSES = ("overlap", "coverage", "stats", "removal")


def analysis_dir(settings: Settings, run: str, out: str | None = None) -> Path:
    return Path(out) if out else settings.data_dir / "analysis" / run


@flow(name="analyze", flow_run_name=flow_run_namer("analyze"), log_prints=True)
def analysis_flow(
    run: str,
    config: dict[str, Any] | None = None,
    seed: int | None = None,
    analyses: list[str] | None = None,
    benchmark: str | None = None,
    out: str | None = None,
    export: str | None = None,
) -> dict[str, Any]:
    """Run the ``analyses`` of ``run`` (default: all; ``removal`` only when the export exists, default
    ``<data-dir>/export``) into ``out`` (default ``<data-dir>/analysis/<run>``)."""
    settings = flow_settings(config)
    configure_process(settings)
    settings = run_settings(settings, run, seed, must_exist=True)
    tag_flow_run(run, "analyze")
    wanted = list(analyses or ANALYSES)
    unknown = sorted(set(wanted) - set(ANALYSES))
    if unknown:
        raise ConfigError(f"unknown analyses {', '.join(unknown)}; known: {', '.join(ANALYSES)}")
    target = analysis_dir(settings, run, out)
    o = settings.orchestration
    results: dict[str, Any] = {"out": str(target)}
    if "overlap" in wanted:
        results["overlap"] = with_retries(overlap_task, o)(run, settings, str(target), benchmark)
    if "coverage" in wanted:
        results["coverage"] = with_retries(coverage_task, o)(run, settings, str(target), benchmark)
    if "stats" in wanted:
        # After coverage: the statistics count the run's model calls, the decomposer's among them; run
        # first, a rerun of the analyses (after a kill) saw calls the first one had not made yet.
        results["stats"] = with_retries(stats_task, o)(run, settings, str(target))
    if "removal" in wanted:
        source = Path(export) if export else settings.data_dir / "export"
        if (source / "dataset_info.json").is_file():
            results["removal"] = with_retries(removal_task, o)(
                run, settings, str(source), str(target / "removal"), benchmark
            )
        else:
            get_run_logger().info(f"removal subsets skipped: no LLaMA-Factory export at {source}")
            results["removal"] = None
    _publish(run, results)
    return results


def _publish(run: str, results: dict[str, Any]) -> None:
    lines = [f"# Analyses of run {run}", "", f"Output: `{results['out']}`", ""]
    if results.get("overlap"):
        o = results["overlap"]
        lines.append(f"- overlap: {o['share_above']:.1%} of {o['synthetic_count']} instructions above "
                     f"{o['threshold']:g} (mean {o['mean']:.3f}, {o['model']})")  # fmt: skip
    if results.get("coverage"):
        c = results["coverage"]
        lines.append(
            f"- coverage ({c['decomposer']}): {c['final'].get('all', 0):.1%} of benchmark functionalities"
        )
    if results.get("stats"):
        s = results["stats"]
        lines.append(f"- {s['instructions']} instructions, {s['trajectories']} trajectories, {s['steps']} steps, "
                     f"{s['steps_per_trajectory']} steps per trajectory")  # fmt: skip
    if results.get("removal"):
        lines.append(
            f"- removal subsets: {len(results['removal']['subsets'])} datasets in `{results['removal']['out']}`"
        )
    create_markdown_artifact(
        markdown="\n".join(lines), key=artifact_key("analyze", run), description=f"analyses of {run}"
    )


@flow(name="report", flow_run_name=flow_run_namer("report"), log_prints=True)
def report_flow(
    run: str,
    config: dict[str, Any] | None = None,
    seed: int | None = None,
    out: str | None = None,
    analysis: str | None = None,
) -> dict[str, Any]:
    """Write the HTML report of ``run`` (default ``<data-dir>/report/<run>``, with the analysis output
    of ``analysis`` or ``<data-dir>/analysis/<run>``) and publish its index as a link artifact."""
    settings = flow_settings(config)
    configure_process(settings)
    settings = run_settings(settings, run, seed, must_exist=True)
    tag_flow_run(run, "report")
    target = Path(out) if out else settings.data_dir / "report" / run
    result = with_retries(report_task, settings.orchestration)(
        run, settings, str(target), str(analysis_dir(settings, run, analysis))
    )
    index = Path(result["index"]).resolve()
    create_link_artifact(
        link=index.as_uri(), link_text=f"report of run {run}", key=artifact_key("report", run),
        description=f"{result['pages']} pages, {result['images']} images",
    )  # fmt: skip
    get_run_logger().info(f"report of run {run}: {index}")
    return result
