"""A rich progress bar that follows a stage by polling the store while its flow runs."""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Callable, Iterator

from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from openmobile_cli.context import console


@contextlib.contextmanager
def follow(description: str, total: int, done: Callable[[], int], interval: float = 0.5) -> Iterator[None]:
    """Show ``done()`` of ``total`` until the block exits; polling errors only pause the bar."""
    stop = threading.Event()
    with Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        console=console,
        transient=False,
    ) as progress:
        task = progress.add_task(description, total=total)

        def poll() -> None:
            while not stop.wait(interval):
                with contextlib.suppress(Exception):
                    progress.update(task, completed=done())

        thread = threading.Thread(target=poll, daemon=True)
        thread.start()
        try:
            yield
        finally:
            stop.set()
            thread.join()
            with contextlib.suppress(Exception):
                progress.update(task, completed=done())
