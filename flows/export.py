"""The export flow (a run's trajectories → a training dataset) and the official-rollouts import flow.

One task each: an export reads the store once and writes one folder, atomically; there is no shard
to fan out. A rerun with the same options writes the same bytes (``--overwrite`` to replace).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from prefect import flow, get_run_logger

from flows.entry import configure_process, flow_settings, run_settings
from flows.naming import flow_run_namer, tag_flow_run
from openmobile_core.config import Settings
from openmobile_core.errors import ConfigError
from openmobile_core.export.options import FORMATS, ExportOptions
from openmobile_core.store.records.rollout import STRATEGIES
from openmobile_core.store.runs import validate_run_name
from tasks.export import export_run_task, import_official_task
from tasks.retry import with_retries

MIN_SUCCESS_ALIASES = {"verified": "verified", "checks": "verified", "judge": "judge", "claimed": "claimed"}


def default_out(settings: Settings) -> Path:
    return Path(settings.data_dir) / "export"


def export_options(
    settings: Settings,
    out: str | Path,
    format: str | None = None,
    *,
    model_format: str | None = None,
    strategies: list[str] | None = None,
    apps: list[str] | None = None,
    min_success: str | None = None,
    history_images: int | None = None,
    split_by: str | None = None,
    overwrite: bool = False,
) -> ExportOptions:
    """The options of one export: ``export.*`` from the config, then the flags (``ConfigError`` for a
    bad value)."""
    if format is not None and format not in FORMATS:
        raise ConfigError(f"unknown export format {format!r}; expected one of {', '.join(FORMATS)}")
    unknown = [s for s in strategies or [] if s not in STRATEGIES]
    if unknown:
        raise ConfigError(f"unknown strategy {', '.join(unknown)}; expected one of {', '.join(STRATEGIES)}")
    level = MIN_SUCCESS_ALIASES.get(min_success, min_success) if min_success else None
    checked = settings.with_overrides(
        {
            "export.format": format,
            "export.model_format": model_format,
            "export.min_success": level,
            "export.history_images": history_images,
            "export.split_by": split_by,
        }
    )
    return ExportOptions.from_config(
        checked.export,
        Path(out),
        strategies=tuple(strategies) if strategies else None,
        apps=tuple(apps) if apps else None,
        overwrite=overwrite,
    )


@flow(name="export", flow_run_name=flow_run_namer("export"), log_prints=True)
def export_flow(
    run: str,
    format: str = "llamafactory",
    out: str | None = None,
    config: dict[str, Any] | None = None,
    model_format: str | None = None,
    strategies: list[str] | None = None,
    apps: list[str] | None = None,
    min_success: str | None = None,
    history_images: int | None = None,
    split_by: str | None = None,
    overwrite: bool = False,
) -> dict[str, Any]:
    """Export ``run`` as ``format`` (llamafactory | jsonl | parquet | official) into ``out`` (default
    ``<data_dir>/export``)."""
    settings = flow_settings(config)
    configure_process(settings)
    settings = run_settings(settings, run, None, must_exist=True)
    tag_flow_run(run, "export")
    options = export_options(
        settings,
        out if out is not None else default_out(settings),
        format,
        model_format=model_format,
        strategies=strategies,
        apps=apps,
        min_success=min_success,
        history_images=history_images,
        split_by=split_by,
        overwrite=overwrite,
    )
    summary = with_retries(export_run_task, settings.orchestration)(run, settings, options)
    get_run_logger().info(
        f"export run {run}: {summary['samples']} samples from {summary['trajectories']} trajectories "
        f"({summary['format']}) in {summary['out']}"
    )
    return summary


@flow(name="import-official", flow_run_name=flow_run_namer("import-official"), log_prints=True)
def import_official_flow(source: str, run: str, config: dict[str, Any] | None = None) -> dict[str, Any]:
    """Read the official OpenMobile code's rollout folders under ``source`` into run ``run``."""
    settings = flow_settings(config)
    validate_run_name(run)
    if not Path(source).is_dir():
        raise ConfigError(f"{source} is not a folder of official OpenMobile rollouts")
    summary = with_retries(import_official_task, settings.orchestration)(run, settings, source)
    get_run_logger().info(
        f"import-official into run {run}: {summary['trajectories']} trajectories, skipped {summary['skipped']}"
    )
    return summary
