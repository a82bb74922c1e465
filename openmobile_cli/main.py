"""Root of the ``openmobile`` CLI: global options and sub-command registration."""

from __future__ import annotations

import os

# The entry point owns the process environment: no network at import, no telemetry, quiet logs.
os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")
os.environ.setdefault("PREFECT_SERVER_ANALYTICS_ENABLED", "false")
os.environ.setdefault("DO_NOT_TRACK", "1")
# Quiet console, full record: Prefect's console handler shows warnings only, while the flow and task
# run loggers keep INFO so a run's logs still reach the API (the UI's Logs tab). Lowering
# PREFECT_LOGGING_LEVEL instead would drop those records before any handler sees them.
os.environ.setdefault("PREFECT_LOGGING_HANDLERS_CONSOLE_LEVEL", "WARNING")
# The core logs through stdlib loggers (openmobile_core.*); this sends them to a flow run's Logs tab too.
os.environ.setdefault("PREFECT_LOGGING_EXTRA_LOGGERS", "openmobile_core")
os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("HF_HUB_DISABLE_PROGRESS_BARS", "1")
os.environ.setdefault("TRANSFORMERS_VERBOSITY", "error")

import json
from pathlib import Path
from typing import Annotated

import click
import typer
import yaml
from rich.table import Table
from typer.core import TyperGroup

from openmobile_cli.context import (
    AppContext,
    JsonOption,
    RunOption,
    console,
    ctx_of,
    err_console,
    open_store,
    print_table,
)
from openmobile_core.config import redacted
from openmobile_core.errors import ConfigError, OpenMobileError
from openmobile_core.store.exploration import ExplorationRepo
from openmobile_core.store.runs import RunRepo

GLOBAL_OPTIONS = ("--config", "-c", "--data-dir", "--seed")


class GlobalOptionsGroup(TyperGroup):
    """Accept the global options anywhere on the line (``openmobile status --data-dir D``)."""

    def parse_args(self, ctx: click.Context, args: list[str]) -> list[str]:
        hoisted: list[str] = []
        rest: list[str] = []
        i = 0
        while i < len(args):
            arg = args[i]
            name = arg.split("=", 1)[0]
            if arg == "--":
                rest.extend(args[i:])
                break
            if name in GLOBAL_OPTIONS:
                if "=" in arg:
                    hoisted.append(arg)
                else:
                    hoisted.extend(args[i : i + 2])
                    i += 1
            else:
                rest.append(arg)
            i += 1
        return super().parse_args(ctx, hoisted + rest)

    def invoke(self, ctx: click.Context) -> object:
        try:
            return super().invoke(ctx)
        except OpenMobileError as exc:
            # A known failure (a locked store, a lost device, a bad model reply) is a message, not a traceback.
            err_console.print(f"[red]error:[/red] {exc}", highlight=False)
            raise typer.Exit(2 if isinstance(exc, ConfigError) else 1) from None


app = typer.Typer(
    cls=GlobalOptionsGroup,
    name="openmobile",
    help="OpenMobile Factory: explore Android apps, build environment memory, synthesize tasks, "
    "roll them out with policy switching, export training data.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
)
config_app = typer.Typer(help="Inspect the effective configuration.", no_args_is_help=True)
app.add_typer(config_app, name="config")


@app.callback()
def root(
    ctx: typer.Context,
    config: Annotated[
        Path | None,
        typer.Option("--config", "-c", help="openmobile.yaml to read", envvar="OPENMOBILE_CONFIG"),
    ] = None,
    data_dir: Annotated[
        Path | None, typer.Option("--data-dir", help="where the DuckDB file and blobs live")
    ] = None,
    seed: Annotated[int | None, typer.Option("--seed", help="run seed")] = None,
) -> None:
    ctx.obj = AppContext(config_path=config, overrides={"data_dir": data_dir, "seed": seed})


@config_app.command("show")
def config_show(
    ctx: typer.Context,
    as_json: Annotated[bool, typer.Option("--json", help="print JSON instead of YAML")] = False,
) -> None:
    """Print the effective configuration (defaults ← file ← env ← flags), secrets redacted."""
    data = redacted(ctx_of(ctx).settings())
    if as_json:
        typer.echo(json.dumps(data, indent=2))
    else:
        typer.echo(yaml.safe_dump(data, sort_keys=False))


@app.command()
def status(
    ctx: typer.Context,
    run: RunOption = None,
    as_json: JsonOption = False,
) -> None:
    """One row per shard: run, stage, app, status, attempts, no-op steps (explore), last error."""
    with open_store(ctx) as store:
        shards = RunRepo(store).shards(run_id=run)
        explored = ExplorationRepo(store)
        noop = {r: explored.noop_steps(r) for r in sorted({s.run_id for s in shards if s.stage == "explore"})}

    def noop_of(s) -> tuple[int, int] | None:
        return noop[s.run_id].get(s.app) if s.stage == "explore" and s.run_id in noop else None

    if as_json:
        typer.echo(
            json.dumps(
                [
                    {
                        "run": s.run_id,
                        "stage": s.stage,
                        "app": s.app,
                        "slice": s.slice,
                        "status": s.status,
                        "attempts": s.attempts,
                        "noop_steps": list(noop_of(s) or ()) or None,
                        "last_error": s.last_error,
                    }
                    for s in shards
                ]
            )
        )
        return
    if not shards:
        console.print("no shards yet" + (f" for run {run!r}" if run else ""))
        return
    table = Table(title="shards")
    for column in ("run", "stage", "app", "slice", "status", "attempts", "no-op steps", "last error"):
        table.add_column(column, no_wrap=column in ("run", "app"))
    colors = {"done": "green", "failed": "red", "running": "yellow", "pending": "white"}
    for s in shards:
        table.add_row(
            s.run_id,
            s.stage,
            s.app,
            s.slice,
            f"[{colors.get(s.status, 'white')}]{s.status}[/]",
            str(s.attempts),
            _noop_cell(noop_of(s)),
            (s.last_error or "")[:80],
        )
    print_table(table)


def _noop_cell(counts: tuple[int, int] | None) -> str:
    """Steps whose next screen equalled the screen, of all the shard's steps."""
    if counts is None or not counts[1]:
        return ""
    return f"{counts[0]}/{counts[1]} ({counts[0] / counts[1]:.0%})"


def _register() -> None:
    from openmobile_cli import (
        commands_analysis,
        commands_deploy,
        commands_devices,
        commands_explore,
        commands_export,
        commands_llm,
        commands_memory,
        commands_rollout,
        commands_run,
        commands_sim,
        commands_store,
        commands_synthesize,
    )

    commands_run.register(app)
    commands_devices.register(app)
    commands_explore.register(app)
    commands_llm.register(app)
    commands_sim.register(app)
    commands_memory.register(app)
    commands_synthesize.register(app)
    commands_rollout.register(app)
    commands_export.register(app)
    commands_analysis.register(app)
    commands_deploy.register(app)
    commands_store.register(app)


_register()


def main() -> None:
    app()


if __name__ == "__main__":
    main()
