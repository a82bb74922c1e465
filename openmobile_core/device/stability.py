"""Wait until the screen settles: poll the hierarchy until two consecutive dumps are identical."""

from __future__ import annotations

import time
from collections.abc import Callable

from openmobile_core.errors import ScreenNotStableError


def wait_until_stable(
    dump: Callable[[], str],
    timeout: float = 5.0,
    poll: float = 0.05,
    clock: Callable[[], float] = time.monotonic,
) -> str:
    """Return the first dump that equals the one before it; raise ``ScreenNotStableError`` past
    ``timeout``. ``poll`` is the pause between dumps (a poll interval, not a wait for the screen)."""
    deadline = clock() + timeout
    previous = dump()
    while True:
        current = dump()
        if current == previous:
            return current
        if clock() >= deadline:
            raise ScreenNotStableError(f"screen still changing after {timeout:.1f}s")
        previous = current
        if poll:
            time.sleep(poll)  # poll interval between hierarchy dumps
