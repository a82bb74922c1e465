"""Error-recovery annotation: which steps start to undo a step that moved the phone away from the goal."""

from __future__ import annotations

from collections.abc import Sequence


def error_recovery_flags(distances: Sequence[int | None]) -> list[bool]:
    """One flag per step, from the goal distance of every observation (``len(distances)`` = steps + 1:
    the screen before each step, then the final screen).

    Step ``i`` is an error-recovery instance when step ``i - 1`` increased the distance
    (``d[i] > d[i - 1]``) and step ``i`` decreases it (``d[i + 1] < d[i]``). An unknown distance
    (None: a real device, or a search past its budget) never makes an instance.
    """
    steps = max(len(distances) - 1, 0)
    flags = [False] * steps
    for i in range(1, steps):
        before, here, after = distances[i - 1], distances[i], distances[i + 1]
        if before is None or here is None or after is None:
            continue
        flags[i] = here > before and after < here
    return flags


def count_error_recoveries(distances: Sequence[int | None]) -> int:
    return sum(error_recovery_flags(distances))
