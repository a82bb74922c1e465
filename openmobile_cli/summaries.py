"""Printing a stage's outcome: one row per shard, and the rerun hint when some failed."""

from __future__ import annotations

from typing import Any

import typer
from rich.table import Table

from openmobile_cli.context import err_console, print_table


def report(summary: dict[str, Any], stage: str, *, exit_on_failure: bool = True) -> None:
    """Print the outcome; exit 1 naming the shards that remain failed (unless ``exit_on_failure`` is
    off: the pipeline prints its own failure table at the end)."""
    table = Table(title=f"{stage} run {summary['run']}")
    table.add_column("shard", no_wrap=True)
    table.add_column("status")
    for name in sorted(summary["done"]):
        table.add_row(name, "[green]done[/]")
    for name in summary["skipped"]:
        table.add_row(name, "done earlier (skipped)")
    for name, error in sorted(summary["failed"].items()):
        table.add_row(name, f"[red]failed[/] {error[:90]}")
    print_table(table)
    if summary["failed"]:
        err_console.print(
            f"[red]{len(summary['failed'])} shard(s) failed:[/red] {', '.join(sorted(summary['failed']))}\n"
            f"rerun them with: openmobile rerun --failed --run {summary['run']}",
            highlight=False,
        )
        if exit_on_failure:
            raise typer.Exit(1)
