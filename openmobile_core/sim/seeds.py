"""Per-device seeds of a run: what makes the N simulated phones of one run distinct and reproducible."""

from __future__ import annotations

import hashlib


def derive_seed(run_seed: int, index: int) -> int:
    """The seed of device ``index`` in a run: stable across processes, distinct per index."""
    digest = hashlib.sha256(f"device:{run_seed}:{index}".encode()).digest()
    return int.from_bytes(digest[:4], "big") & 0x7FFFFFFF
