"""The three-stage quality filter (paper appendix "Quality Filtering") as a pure decision over records.

0. a task whose goal failed validation is kept but filtered: ``invalid_goal``;
1. judge scores: clarity < ``min_clarity`` → ``low_clarity``, else reasonableness <
   ``min_reasonableness`` → ``low_reasonableness``;
2. the rest, best score first (total, then complexity, then id), greedily deduplicated by embedding
   cosine ≥ ``dedup_threshold``: a task that close to one already kept is ``duplicate_of:<that id>``
   (the closest one); optionally also against earlier runs' accepted tasks and a task file
   (``file:<name>#<line>``) at ``dedup_against_threshold``;
3. the per-app cap: past ``cap_per_app`` kept tasks → ``over_cap``.

A task without scores (its judge call failed) stays ``pending`` and takes no part in 2–3 until it is
scored. One scope is one (run, app, strategy): strategies are filtered apart so that they compare.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from openmobile_core.config import SynthesisConfig
from openmobile_core.errors import ConfigError
from openmobile_core.store.records.tasks import TaskRecord


@dataclass(frozen=True, slots=True)
class Decision:
    task_id: str
    status: str  # accepted | filtered | pending
    reason: str = ""


def rank_key(task: TaskRecord) -> tuple[int, int, str]:
    assert task.scores is not None
    return (-task.scores.total, -task.scores.complexity, task.id)


def screen(task: TaskRecord, config: SynthesisConfig) -> Decision | None:
    """Steps 0–1 (no embedding needed): the task's decision, or None when it goes on to dedup."""
    if task.goal.status == "invalid":
        return Decision(task.id, "filtered", "invalid_goal")
    if task.scores is None:
        return Decision(task.id, "pending", "unscored")
    if task.scores.clarity < config.min_clarity:
        return Decision(task.id, "filtered", "low_clarity")
    if task.scores.reasonableness < config.min_reasonableness:
        return Decision(task.id, "filtered", "low_reasonableness")
    return None


def decide(
    tasks: Sequence[TaskRecord],
    vectors: np.ndarray,
    config: SynthesisConfig,
    earlier_ids: Sequence[str] = (),
    earlier_vectors: np.ndarray | None = None,
) -> list[Decision]:
    """Status and reason for every task of one scope. ``vectors[i]`` is task ``i``'s unit-length
    instruction embedding (read only for tasks ``screen`` lets through); ``earlier_*`` are accepted
    tasks of earlier runs."""
    if len(tasks) != len(vectors):
        raise ValueError(f"{len(tasks)} tasks but {len(vectors)} vectors")
    out: dict[str, Decision] = {}
    ranked: list[int] = []
    for i, t in enumerate(tasks):
        early = screen(t, config)
        if early is None:
            ranked.append(i)
        else:
            out[t.id] = early
    ranked.sort(key=lambda i: rank_key(tasks[i]))
    kept: list[int] = []
    for i in ranked:
        t = tasks[i]
        if kept:
            sims = vectors[kept] @ vectors[i]
            j = int(np.argmax(sims))
            if float(sims[j]) >= config.dedup_threshold:
                out[t.id] = Decision(t.id, "filtered", f"duplicate_of:{tasks[kept[j]].id}")
                continue
        if earlier_vectors is not None and len(earlier_ids):
            sims = earlier_vectors @ vectors[i]
            j = int(np.argmax(sims))
            if float(sims[j]) >= config.dedup_against_threshold:
                out[t.id] = Decision(t.id, "filtered", f"duplicate_of:{earlier_ids[j]}")
                continue
        kept.append(i)
    for n, i in enumerate(kept):
        t = tasks[i]
        out[t.id] = (
            Decision(t.id, "accepted") if n < config.cap_per_app else Decision(t.id, "filtered", "over_cap")
        )
    return [out[t.id] for t in tasks]


def load_task_file(path: str | Path) -> list[tuple[str, str]]:
    """(id, instruction) of a task file: JSONL objects with ``instruction`` (or ``task``), or plain
    lines; blank lines are skipped. The id is ``file:<name>#<line>``."""
    p = Path(path).expanduser()
    try:
        lines = p.read_text(encoding="utf-8").splitlines()
    except OSError as exc:
        raise ConfigError(f"synthesis.dedup_against_file: cannot read {p}: {exc}") from None
    out = []
    for n, line in enumerate(lines, 1):
        text = line.strip()
        if not text:
            continue
        if text.startswith("{"):
            try:
                data = json.loads(text)
            except json.JSONDecodeError:
                raise ConfigError(f"{p}:{n}: not valid JSON") from None
            text = str(data.get("instruction") or data.get("task") or "").strip()
            if not text:
                raise ConfigError(f"{p}:{n}: a JSON line needs an 'instruction'")
        out.append((f"file:{p.name}#{n}", text))
    return out


def task_file_digest(path: str | Path) -> str:
    """What the filter's result depends on in a task file (for the shard's params)."""
    return hashlib.sha256(json.dumps(load_task_file(path)).encode()).hexdigest()[:16]


def score_histogram(tasks: Sequence[TaskRecord]) -> dict[int, int]:
    """Score total (3–15) → how many scored tasks have it."""
    hist: dict[int, int] = {}
    for t in tasks:
        if t.scores is not None:
            hist[t.scores.total] = hist.get(t.scores.total, 0) + 1
    return dict(sorted(hist.items()))
