"""``openmobile explore`` and ``openmobile rerun``: check the arguments, call one flow, print."""

from __future__ import annotations

from typing import Annotated

import typer

from openmobile_cli.context import console, ctx_of, fail, run_store
from openmobile_cli.progress import follow
from openmobile_cli.summaries import report
from openmobile_core.config import Settings
from openmobile_core.errors import OpenMobileError


def _count_sessions(settings: Settings, run: str) -> int:
    return run_store(settings).count("sessions", "run_id = ?", [run])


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
        sessions: Annotated[
            int | None, typer.Option(help="sessions per app (more than a shard has extends it)")
        ] = None,
        steps: Annotated[int | None, typer.Option(help="steps per session")] = None,
        policy: Annotated[str | None, typer.Option(help="random | frontier")] = None,
        run: Annotated[str, typer.Option(help="run name")] = "default",
    ) -> None:
        """Explore apps on the device pool and record screen–action–screen transitions."""
        from flows.explore import explore_flow, plan_explore
        from flows.sharding import summary_of

        context = ctx_of(ctx)
        settings = context.settings(
            **{
                "devices.spec": devices,
                "explore.sessions_per_app": sessions,
                "explore.steps": steps,
                "explore.policy": policy,
            }
        )
        seed = context.explicit_seed()
        try:
            # Every check (run name, seed, apps, shard params) before a flow starts.
            plan = plan_explore(settings, run, apps, seed)
            with follow(f"explore {run}", plan.sessions, lambda: _count_sessions(settings, run)):
                summary = summary_of(
                    lambda: explore_flow(
                        run=run, apps=list(plan.labels), seed=seed, config=settings.model_dump(mode="json")
                    )
                )
        except OpenMobileError as exc:
            raise fail(exc, 1 if exc.transient else 2) from None
        report(summary, "explore")

    @app.command()
    def rerun(
        ctx: typer.Context,
        failed: Annotated[bool, typer.Option("--failed", help="re-submit only the failed shards")] = False,
        run: Annotated[str | None, typer.Option(help="run name (default: the latest run)")] = None,
        stage: Annotated[
            str | None,
            typer.Option(
                help="only these stages, comma-separated: a stage (rollout.expert) or a family (rollout)"
            ),
        ] = None,
        apps: Annotated[
            str | None, typer.Option(help="only the failed shards of these packages, comma-separated")
        ] = None,
    ) -> None:
        """Re-submit a run's failed shards as a new flow run, each with its own recorded parameters."""
        from flows.rerun import plan_rerun, rerun_flow
        from flows.sharding import ShardsFailed

        if not failed:
            raise fail("nothing to do: pass --failed to re-submit the failed shards", 2)
        context = ctx_of(ctx)
        settings = context.settings()
        seed = context.explicit_seed()
        try:
            stages = [s.strip() for s in stage.split(",") if s.strip()] if stage else None
            packages = apps.split(",") if apps is not None else None
            plan = plan_rerun(settings, run, seed, stages, packages)
            if not plan.failed:
                console.print(f"run {plan.run}: no failed shards")
                return
            for name, shards in plan.failed.items():
                console.print(f"re-submitting {len(shards)} failed {name} shard(s) of run {plan.run}")
            try:
                summaries = rerun_flow(
                    run=plan.run,
                    seed=seed,
                    config=settings.model_dump(mode="json"),
                    stages=stages,
                    apps=[a.strip() for a in packages if a.strip()] if packages is not None else None,
                )
            except ShardsFailed as exc:
                summaries = exc.summaries
        except OpenMobileError as exc:
            raise fail(exc, 1 if exc.transient else 2) from None
        any_failed = False
        for stage, summary in summaries.items():
            try:
                report(summary, stage)
            except typer.Exit:
                any_failed = True
        if any_failed:
            raise typer.Exit(1)
