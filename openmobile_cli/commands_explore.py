"""``openmobile explore`` and ``openmobile rerun``: run exploration, re-submit failed shards."""

from __future__ import annotations

from typing import Annotated

import typer
from rich.table import Table

from openmobile_cli.context import console, ctx_of, err_console
from openmobile_cli.progress import follow
from openmobile_core.config import Settings
from openmobile_core.errors import OpenMobileError
from openmobile_core.store.runs import RunRepo


def _count_sessions(settings: Settings, run: str) -> int:
    from tasks.runtime import store_for

    return store_for(settings.data_dir).count("sessions", "run_id = ?", [run])


def report(summary: dict, stage: str) -> None:
    """Print the outcome; exit 1 naming the shards that remain failed."""
    table = Table(title=f"{stage} run {summary['run']}")
    table.add_column("shard")
    table.add_column("status")
    for name in sorted(summary["done"]):
        table.add_row(name, "[green]done[/]")
    for name in summary["skipped"]:
        table.add_row(name, "done earlier (skipped)")
    for name, error in sorted(summary["failed"].items()):
        table.add_row(name, f"[red]failed[/] {error[:90]}")
    console.print(table)
    if summary["failed"]:
        err_console.print(
            f"[red]{len(summary['failed'])} shard(s) failed:[/red] {', '.join(sorted(summary['failed']))}\n"
            f"rerun them with: openmobile rerun --failed --run {summary['run']}"
        )
        raise typer.Exit(1)


def run_explore(settings: Settings, run: str, apps: list[str], sessions: int, force: bool = False) -> dict:
    from flows.explore import explore_flow

    total = len(apps) * sessions
    with follow(f"explore {run}", total, lambda: _count_sessions(settings, run)):
        return explore_flow(
            run=run,
            apps=apps,
            sessions_per_app=sessions,
            config=settings.model_dump(mode="json"),
            force=force,
        )


def register(app: typer.Typer) -> None:
    @app.command()
    def explore(
        ctx: typer.Context,
        devices: Annotated[
            str | None, typer.Option(help="device pool: sim:N, adb:SERIAL,…, adb:auto")
        ] = None,
        apps: Annotated[
            str | None, typer.Option(help="'all' or comma-separated packages (default: explore.apps)")
        ] = None,
        sessions: Annotated[int | None, typer.Option(help="sessions per app")] = None,
        steps: Annotated[int | None, typer.Option(help="steps per session")] = None,
        policy: Annotated[str | None, typer.Option(help="random | frontier")] = None,
        run: Annotated[str, typer.Option(help="run name")] = "default",
        force: Annotated[bool, typer.Option(help="redo shards that are already done")] = False,
    ) -> None:
        """Explore apps on the device pool and record screen–action–screen transitions."""
        from flows.explore import resolve_apps

        settings = ctx_of(ctx).settings(
            **{
                "devices.spec": devices,
                "explore.sessions_per_app": sessions,
                "explore.steps": steps,
                "explore.policy": policy,
            }
        )
        try:
            targets = resolve_apps(apps or settings.explore.apps)
            summary = run_explore(settings, run, targets, settings.explore.sessions_per_app, force)
        except OpenMobileError as exc:
            err_console.print(f"[red]error:[/red] {exc}")
            raise typer.Exit(2 if not exc.transient else 1) from None
        report(summary, "explore")

    @app.command()
    def rerun(
        ctx: typer.Context,
        failed: Annotated[bool, typer.Option("--failed", help="re-submit only the failed shards")] = False,
        run: Annotated[str | None, typer.Option(help="run name (default: the latest run)")] = None,
    ) -> None:
        """Re-submit a run's failed shards as a new flow run (per stage)."""
        if not failed:
            err_console.print("nothing to do: pass --failed to re-submit the failed shards")
            raise typer.Exit(2)
        settings = ctx_of(ctx).settings()
        from tasks.runtime import store_for

        runs = RunRepo(store_for(settings.data_dir))
        run = run or runs.latest_run()
        if run is None or runs.get_run(run) is None:
            err_console.print(f"[red]error:[/red] no run {run!r} in {settings.data_dir}")
            raise typer.Exit(2)
        shards = runs.shards(run_id=run, status="failed")
        if not shards:
            console.print(f"run {run}: no failed shards")
            return
        stages = sorted({s.stage for s in shards})
        unknown = [s for s in stages if s not in RERUNNERS]
        if unknown:
            err_console.print(f"[red]error:[/red] cannot rerun stage(s) {', '.join(unknown)} yet")
            raise typer.Exit(2)
        any_failed = False
        for stage in stages:
            stage_shards = [s for s in shards if s.stage == stage]
            console.print(f"re-submitting {len(stage_shards)} failed {stage} shard(s) of run {run}")
            summary = RERUNNERS[stage](settings, run, stage_shards)
            try:
                report(summary, stage)
            except typer.Exit:
                any_failed = True
        if any_failed:
            raise typer.Exit(1)


def _rerun_explore(settings: Settings, run: str, shards: list) -> dict:
    params = shards[0].params
    settings = settings.with_overrides(
        {"explore.steps": params.get("steps"), "explore.policy": params.get("policy")}
    )
    sessions = int(params.get("sessions", settings.explore.sessions_per_app))
    return run_explore(settings, run, [s.app for s in shards], sessions, force=True)


def _rerun_memory(settings: Settings, run: str, shards: list) -> dict:
    from openmobile_cli.commands_memory import run_memory

    return run_memory(settings, run, [s.app for s in shards])


RERUNNERS = {"explore": _rerun_explore, "memory": _rerun_memory}
