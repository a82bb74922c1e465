"""``openmobile deploy``, ``serve`` and ``worker``: register the deployments of deploy/prefect.yaml and
this host's concurrency limits, serve them from one process, or start this host's Prefect worker."""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

from openmobile_cli.context import console, ctx_of, fail, print_table
from openmobile_core.errors import OpenMobileError

FileOption = Annotated[
    Path | None, typer.Option("--file", help="deployments file (default: deploy/prefect.yaml of the project)")
]
OnlyOption = Annotated[
    list[str] | None,
    typer.Option("--only", help="only this deployment (name or flow/name); repeat for more"),
]
ActivateOption = Annotated[
    bool,
    typer.Option(
        "--activate-schedules", help="turn every schedule on (the file ships them off: docs/deployments.md)"
    ),
]


def register(app: typer.Typer) -> None:
    @app.command()
    def deploy(
        ctx: typer.Context,
        file: FileOption = None,
        only: OnlyOption = None,
        activate: ActivateOption = False,
    ) -> None:
        """Register the deployments (and their schedules, work pools) on the Prefect server at
        PREFECT_API_URL, and this host's device and model-endpoint concurrency limits. Idempotent."""
        from flows.deployments import (
            DEFAULT_FILE,
            DEFAULT_POOL,
            ensure_limits,
            limits_for,
            load_specs,
            register,
            require_api_url,
            select,
        )

        settings = ctx_of(ctx).settings()
        try:
            url = require_api_url()
            specs = select(load_specs(file or DEFAULT_FILE), only)
            limits = limits_for(settings)
            done = register(specs, pools={DEFAULT_POOL: settings.orchestration.work_pool}, activate=activate)
            ensure_limits(limits)
        except OpenMobileError as exc:
            raise fail(exc, 1 if exc.transient else 2) from None
        table = Table(title=f"deployments on {url}")
        for column in ("deployment", "work pool", "schedules", "id"):
            table.add_column(column, no_wrap=True)
        for d in done:
            table.add_row(d.full_name, d.work_pool, str(d.schedules), str(d.id))
        print_table(table)
        limit_table = Table(title="global concurrency limits")
        for column in ("limit", "slots", "for"):
            limit_table.add_column(column, no_wrap=True)
        for spec in limits:
            limit_table.add_row(spec.name, str(spec.limit), spec.what)
        print_table(limit_table)
        if not any(d.schedules for d in done) or activate:
            return
        console.print(
            "schedules are registered paused unless the file or --activate-schedules turns them on "
            "(docs/deployments.md)"
        )

    @app.command()
    def serve(
        ctx: typer.Context,
        file: FileOption = None,
        only: OnlyOption = None,
        activate: ActivateOption = False,
        limit: Annotated[int, typer.Option(help="flow runs at once (they share one DuckDB file)")] = 1,
    ) -> None:
        """Serve every deployment with its schedules from this process (one machine, no worker);
        creates this host's concurrency limits first. Runs until interrupted."""
        from flows.deployments import DEFAULT_FILE, ensure_limits, limits_for, load_specs, select, serve_all

        settings = ctx_of(ctx).settings()
        try:
            specs = select(load_specs(file or DEFAULT_FILE), only)
            ensure_limits(limits_for(settings))
            serve_all(specs, activate=activate, limit=limit)
        except OpenMobileError as exc:
            raise fail(exc, 1 if exc.transient else 2) from None

    @app.command()
    def worker(
        ctx: typer.Context,
        pool: Annotated[str | None, typer.Option(help="work pool (default: orchestration.work_pool)")] = None,
        name: Annotated[str | None, typer.Option(help="worker name (default: this host's name)")] = None,
        limit: Annotated[
            int | None,
            typer.Option(
                help="flow runs at once (default: 1 on the flows' pool, whose runs share the DuckDB file; "
                "the device pool's size on any other pool, e.g. openmobile-devices)"
            ),
        ] = None,
    ) -> None:
        """Create this host's device concurrency limit, then become `prefect worker start --type
        process` on the pool (the process is replaced by the worker)."""
        from flows.deployments import ensure_limits, ensure_work_pool, limits_for
        from tasks.runtime import host_name

        settings = ctx_of(ctx).settings()
        host = host_name(settings.orchestration)
        pool = pool or settings.orchestration.work_pool
        try:
            device = limits_for(settings, host)[0]
            ensure_limits([device])
            ensure_work_pool(pool)
        except OpenMobileError as exc:
            raise fail(exc, 1 if exc.transient else 2) from None
        slots = limit or (1 if pool == settings.orchestration.work_pool else device.limit)
        prefect = shutil.which("prefect", path=str(Path(sys.executable).parent)) or shutil.which("prefect")
        if prefect is None:
            raise fail("the `prefect` command is not installed next to this Python", 2)
        argv = [prefect, "worker", "start", "--pool", pool, "--type", "process", "--name", name or host]
        argv += ["--limit", str(slots)]
        console.print(f"device limit {device.name} ({device.limit} slots); exec {' '.join(argv)}")
        sys.stdout.flush()
        os.execv(prefect, argv)
