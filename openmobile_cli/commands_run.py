"""``openmobile run``: the main job on the configured devices (the simulated phone by default)."""

from __future__ import annotations

import typer

from openmobile_cli.context import console, ctx_of
from openmobile_core.store import Store


def register(app: typer.Typer) -> None:
    @app.command()
    def run(ctx: typer.Context) -> None:
        """Run the pipeline stages that exist so far on the embedded default (sim phone, offline models)."""
        settings = ctx_of(ctx).settings()
        with Store(settings.data_dir) as store:
            counts = store.table_counts()
            version = store.schema_version()
        console.print(f"[bold]OpenMobile Factory[/bold] — store at {settings.db_path} (schema v{version})")
        console.print(f"devices: {settings.devices.spec}; models: offline backend unless configured")
        console.print("tables: " + ", ".join(f"{k}={v}" for k, v in counts.items()))
