"""Deterministic ids: a short hash of what defines a row, so reruns upsert instead of duplicating."""

from __future__ import annotations

import hashlib
import json
from typing import Any


def stable_id(prefix: str, *parts: Any) -> str:
    """``prefix_`` + 20 hex chars of sha256 over the JSON of ``parts`` (order matters)."""
    payload = json.dumps(parts, sort_keys=True, default=str, separators=(",", ":"))
    return f"{prefix}_{hashlib.sha256(payload.encode()).hexdigest()[:20]}"
