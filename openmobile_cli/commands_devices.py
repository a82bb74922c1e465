"""``openmobile devices``: build the device pool of a spec and print one health row per device."""

from __future__ import annotations

import json
from typing import Annotated

import typer
from rich.table import Table

from openmobile_cli.context import JsonOption, console, ctx_of, fail, print_table
from openmobile_core.errors import OpenMobileError


def register(app: typer.Typer) -> None:
    @app.command()
    def devices(
        ctx: typer.Context,
        spec: Annotated[
            str | None, typer.Option("--devices", help="sim:N | adb:SERIAL,… | adb:auto (default: config)")
        ] = None,
        adb_port: Annotated[
            int | None,
            typer.Option(
                "--adb-port",
                help="adb server port for adb: specs (default: devices.adb_port, ANDROID_ADB_SERVER_PORT)",
            ),
        ] = None,
        timeout: Annotated[
            float | None, typer.Option("--timeout", help="seconds per health check (default: config)")
        ] = None,
        as_json: JsonOption = False,
    ) -> None:
        """Health of every device in the pool: a screenshot and a hierarchy within the timeout."""
        from openmobile_core.device.pool import DevicePool
        from tasks.runtime import host_name

        settings = ctx_of(ctx).settings(
            **{"devices.spec": spec, "devices.adb_port": adb_port, "devices.health_timeout": timeout}
        )
        config = settings.devices
        try:
            pool = DevicePool(config.spec, config=config, seed=settings.seed)
        except OpenMobileError as exc:
            raise fail(exc) from None
        limit_name = pool.concurrency_name(host_name(settings.orchestration))
        with pool:
            reports = pool.health()
        if as_json:
            typer.echo(
                json.dumps(
                    {
                        "spec": config.spec,
                        "size": sum(r.healthy for r in reports),
                        "concurrency_limit": limit_name,
                        "devices": [
                            {
                                "serial": r.serial,
                                "healthy": r.healthy,
                                "seconds": round(r.seconds, 3),
                                "screen": list(r.screen) if r.screen else None,
                                "foreground": r.foreground,
                                "elements": r.elements,
                                "error": r.error,
                            }
                            for r in reports
                        ],
                    }
                )
            )
        else:
            table = Table(title=f"devices {config.spec} (concurrency limit {limit_name})")
            table.add_column("serial", no_wrap=True)
            for column in ("health", "screen", "foreground app", "nodes", "check ms"):
                table.add_column(column, overflow="fold")
            table.add_column("error", overflow="fold")
            for r in reports:
                table.add_row(
                    r.serial,
                    "[green]healthy[/]" if r.healthy else "[red]unhealthy[/]",
                    f"{r.screen[0]}x{r.screen[1]}" if r.screen else "",
                    r.foreground,
                    str(r.elements) if r.healthy else "",
                    f"{r.seconds * 1000:.0f}",
                    r.error[:80],
                )
            print_table(table)
            healthy = sum(r.healthy for r in reports)
            console.print(f"{healthy}/{len(reports)} healthy", highlight=False)
        if not all(r.healthy for r in reports):
            raise typer.Exit(1)
