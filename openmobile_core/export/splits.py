"""Deterministic train/validation split by trajectory (never inside one), or by whole app.

A key (a trajectory id, or an app) goes to validation when its seeded hash falls below the fraction,
so adding trajectories later never moves the ones already assigned. With two keys or more neither
split is left empty (the lowest hash is held out, the highest trained on); one key is all train.
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence

from openmobile_core.store.records.rollout import TrajectoryRecord

SPLITS: tuple[str, ...] = ("train", "validation")


def _unit(seed: int, key: str) -> float:
    digest = hashlib.sha256(f"{seed}:{key}".encode()).digest()
    return int.from_bytes(digest[:8], "big") / 2**64


def assign(
    trajectories: Sequence[TrajectoryRecord], fraction: float, by: str = "trajectory", seed: int = 0
) -> dict[str, str]:
    """Trajectory id → ``train`` or ``validation``."""
    keys = {t.id: (t.app if by == "app" else t.id) for t in trajectories}
    units = {k: _unit(seed, k) for k in set(keys.values())}
    if fraction <= 0 or len(units) < 2:
        return dict.fromkeys(keys, "train")
    held = {k for k, u in units.items() if u < fraction}
    order = sorted(units, key=lambda k: (units[k], k))
    if not held:
        held = {order[0]}
    elif len(held) == len(units):  # training needs something too
        held.discard(order[-1])
    return {tid: "validation" if key in held else "train" for tid, key in keys.items()}
