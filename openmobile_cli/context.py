"""What every command shares: the effective settings, read once, the store they name, the common
options, and a console that prints tables whole (identifiers are never cut, on a terminal or in a
pipe)."""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.table import Table

from openmobile_core.config import Settings, load_config
from openmobile_core.errors import ConfigError, OpenMobileError
from openmobile_core.store import Store
from openmobile_core.store.runs import RunRepo

console = Console()
err_console = Console(stderr=True)

RunOption = Annotated[str | None, typer.Option("--run", help="only this run")]
JsonOption = Annotated[bool, typer.Option("--json", help="machine-readable output")]


@dataclass
class AppContext:
    config_path: Path | None = None
    overrides: dict[str, Any] = field(default_factory=dict)
    _settings: Settings | None = None

    def settings(self, **extra: Any) -> Settings:
        """Load (once per set of flags) and return the effective settings; exit 2 on a bad config."""
        if extra:
            return _load(self.config_path, {**self.overrides, **extra})
        if self._settings is None:
            self._settings = _load(self.config_path, self.overrides)
        return self._settings

    def explicit_seed(self) -> int | None:
        """The seed a file, the environment or ``--seed`` asked for; None when none did (an existing
        run then keeps its recorded seed)."""
        settings = self.settings()
        return settings.seed if "seed" in settings.model_fields_set else None


def _load(path: Path | None, overrides: dict[str, Any]) -> Settings:
    try:
        return load_config(path, overrides, env=os.environ)
    except ConfigError as exc:
        err_console.print(f"[red]configuration error[/red]\n{exc}", highlight=False)
        raise typer.Exit(2) from None


def ctx_of(ctx: typer.Context) -> AppContext:
    obj = ctx.find_root().obj
    if not isinstance(obj, AppContext):
        raise RuntimeError("CLI context not initialised")
    return obj


@contextmanager
def open_store(ctx: typer.Context) -> Iterator[Store]:
    """The store of the effective settings' data directory, open for the ``with`` block; a data dir
    without a database is an error (exit 2), never created: the commands that use this only read."""
    settings = ctx_of(ctx).settings()
    require_data(settings)
    with Store(settings.data_dir) as store:
        yield store


def require_data(settings: Settings) -> None:
    """Exit 2 with a message when ``settings.data_dir`` holds no database (a read-only command must not
    create one: a mistyped --data-dir would otherwise leave an empty data dir behind)."""
    if not settings.db_path.is_file():
        raise fail(
            f"no openmobile data in {settings.data_dir} ({settings.db_path.name} does not exist); check "
            "--data-dir or data_dir in the config, or create it with `openmobile explore`/`openmobile run`",
            2,
        )


def run_store(settings: Settings, *, must_exist: bool = False):
    """The shared store of ``settings``' data directory (the one the flows write); ``must_exist``: exit 2
    instead of creating a missing one (read-only commands)."""
    from tasks.runtime import store_for  # imported late: the CLI starts without the flow machinery

    if must_exist:
        require_data(settings)
    return store_for(settings.data_dir)


def require_run(settings: Settings, run: str | None) -> str:
    """``run``, or the latest run when None; exit 2 with a message when there is no such run (or no
    data dir at all: nothing is created)."""
    runs = RunRepo(run_store(settings, must_exist=True))
    run = run or runs.latest_run()
    if run is None or runs.get_run(run) is None:
        err_console.print(f"[red]error:[/red] no run {run!r} in {settings.data_dir}; explore it first")
        raise typer.Exit(2)
    return run


def fail(exc: OpenMobileError | str, code: int = 1) -> typer.Exit:
    err_console.print(f"[red]error:[/red] {exc}", highlight=False)
    return typer.Exit(code)


def print_table(table: Table, out: Console | None = None) -> None:
    """Print ``table`` without cutting a cell: off a terminal (CI logs, pipes) the table gets the
    width it needs; on a terminal long cells fold onto the next line instead of ending in '…'."""
    out = out or console
    for column in table.columns:
        if column.overflow == "ellipsis":
            column.overflow = "fold"
    if out.is_terminal:
        out.print(table)
        return
    needed = out.measure(table, options=out.options.update(width=10_000)).maximum
    width = out.width
    out.width = max(width, needed)  # print(width=…) cannot exceed the console's own width
    try:
        out.print(table)
    finally:
        out.width = width
