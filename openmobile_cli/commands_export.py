"""``openmobile export`` (a run's trajectories → a training dataset) and ``openmobile import official``."""

from __future__ import annotations

import json
from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer

from openmobile_cli.context import console, ctx_of, fail, require_run, run_store
from openmobile_cli.progress import follow
from openmobile_core.errors import OpenMobileError
from openmobile_core.export.official import ImportSummary
from openmobile_core.export.options import ExportSummary
from openmobile_core.store.rollout import TrajectoryRepo


class Format(StrEnum):
    llamafactory = "llamafactory"
    jsonl = "jsonl"
    parquet = "parquet"
    official = "official"


class ModelFormat(StrEnum):
    qwen3vl = "qwen3vl"
    qwen25vl = "qwen25vl"


class MinSuccess(StrEnum):
    verified = "verified"
    judge = "judge"
    claimed = "claimed"
    configured = "configured"
    any = "any"


class SplitBy(StrEnum):
    trajectory = "trajectory"
    app = "app"


import_app = typer.Typer(help="Bring trajectories made elsewhere into a run.")


def export(
    ctx: typer.Context,
    out: Annotated[
        Path | None,
        typer.Option("--out", help="the dataset folder to write, new or empty (default: <data-dir>/export)"),
    ] = None,
    run: Annotated[str | None, typer.Option(help="run name (default: the latest run)")] = None,
    format: Annotated[Format | None, typer.Option("--format", help="default: export.format")] = None,
    model_format: Annotated[
        ModelFormat | None, typer.Option(help="qwen3vl: 0-999 grid; qwen25vl: smart_resize pixels")
    ] = None,
    strategy: Annotated[
        list[str] | None, typer.Option("--strategy", help="only this strategy (repeatable)")
    ] = None,
    app: Annotated[list[str] | None, typer.Option("--app", help="only this app package (repeatable)")] = None,
    min_success: Annotated[
        MinSuccess | None,
        typer.Option(help="which success signal a trajectory needs (default: the rollout's)"),
    ] = None,
    history_images: Annotated[int | None, typer.Option(help="also show the last K screenshots")] = None,
    split_by: Annotated[
        SplitBy | None, typer.Option(help="hold out whole trajectories or whole apps")
    ] = None,
    overwrite: Annotated[bool, typer.Option(help="replace an earlier export in --out")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="print the summary as JSON")] = False,
) -> None:
    """Export a run's trajectories: LLaMA-Factory sharegpt, trajectory JSONL, Parquet or the official format."""
    # imported late, as every command does: the CLI starts without the flow machinery
    from flows.export import default_out, export_flow, export_options
    from openmobile_core.export.run import check_target
    from tasks.export import export_progress

    settings = ctx_of(ctx).settings()
    run = require_run(settings, run)
    out = out if out is not None else default_out(settings)
    try:
        # bad flags and an occupied --out fail here, before a flow run is started
        options = export_options(
            settings, out, format.value if format else None,
            model_format=model_format.value if model_format else None, strategies=strategy, apps=app,
            min_success=min_success.value if min_success else None, history_images=history_images,
            split_by=split_by.value if split_by else None, overwrite=overwrite,
        )  # fmt: skip
        check_target(options.out, overwrite)
        total = len(TrajectoryRepo(run_store(settings)).trajectories(run))
        with follow(f"exporting run {run} ({options.format})", total, lambda: export_progress(out)[0]):
            summary = export_flow(
                run=run,
                format=options.format,
                out=str(out),
                config=settings.model_dump(mode="json"),
                model_format=options.model_format,
                strategies=list(options.strategies) or None,
                apps=list(options.apps) or None,
                min_success=options.min_success,
                history_images=options.history_images,
                split_by=options.split_by,
                overwrite=overwrite,
            )
    except OpenMobileError as exc:
        raise fail(exc, 1 if exc.transient else 2) from None
    if as_json:
        typer.echo(json.dumps(summary))
        return
    console.print(ExportSummary(**summary).line(), highlight=False)
    if options.format == "llamafactory":
        template = "qwen3_vl_nothink" if options.model_format == "qwen3vl" else "qwen2_vl"
        console.print(
            f"train on it with LLaMA-Factory: dataset_dir: {out}, template: {template} "
            "(the full command is in docs/export.md)",
            highlight=False,
        )


@import_app.command("official")
def import_official(
    ctx: typer.Context,
    source: Annotated[Path, typer.Argument(help="a folder of the official code's rollout folders")],
    run: Annotated[str, typer.Option("--run", help="the run to import into (created when new)")],
    as_json: Annotated[bool, typer.Option("--json", help="print the summary as JSON")] = False,
) -> None:
    """Read the official OpenMobile rollouts (result.json, screenshot_step{k}.png, metadata.json)."""
    from flows.export import import_official_flow

    settings = ctx_of(ctx).settings()
    try:
        with console.status(f"importing {source} into run {run}"):
            summary = import_official_flow(
                source=str(source), run=run, config=settings.model_dump(mode="json")
            )
    except OpenMobileError as exc:
        raise fail(exc, 1 if exc.transient else 2) from None
    if as_json:
        typer.echo(json.dumps(summary))
        return
    console.print(
        ImportSummary(**{**summary, "problems": tuple(summary["problems"])}).line(), highlight=False
    )
    for problem in summary["problems"]:
        console.print(f"  skipped: {problem}", highlight=False)


def register(app: typer.Typer) -> None:
    app.command("export")(export)
    app.add_typer(import_app, name="import")
