"""The dataset card (``README.md``) of an export: what is in it, where it came from, how to load it."""

from __future__ import annotations

import json
import statistics
from collections import Counter
from collections.abc import Sequence
from typing import Any

from openmobile_core import __version__
from openmobile_core.export.select import Selected, reasoning


def _dist(values: Sequence[float]) -> str:
    if not values:
        return "n/a"
    return (
        f"min {min(values):g}, median {statistics.median(values):g}, "
        f"mean {statistics.fmean(values):.1f}, max {max(values):g}"
    )


def _table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return lines


def dataset_card(
    *,
    run: dict[str, Any] | None,
    run_id: str,
    selected: Sequence[Selected],
    splits: dict[str, str],
    manifest: dict[str, Any],
    files: Sequence[str],
    dropped: dict[str, int],
    samples: int,
    usage: str,
) -> str:
    """The card's Markdown; ``splits`` maps trajectory id → split, ``usage`` is the format's how-to."""
    per: Counter[tuple[str, str]] = Counter()
    per_samples: Counter[tuple[str, str]] = Counter()
    for sel in selected:
        key = (sel.trajectory.app, sel.trajectory.strategy)
        per[key] += 1
        per_samples[key] += len(sel.samples)
    trajs = [s.trajectory for s in selected]
    signals = {
        name: sum(1 for t in trajs if getattr(t, name) is True)
        for name in ("success", "verified_success", "judge_success", "agent_claimed_success")
    }
    er = [t.error_recoveries for t in trajs]
    thoughts = [
        len(reasoning(sel.steps[i], manifest["rewrite_reasoning"])[0].split())
        for sel in selected
        for i in sel.samples
    ]
    split_counts = Counter(splits.values())
    models = sorted({f"{s.producer.model} ({s.producer.backend})" for sel in selected for s in sel.steps})
    lines = [
        "---",
        "license: other",
        "task_categories:",
        "- image-text-to-text",
        "tags:",
        "- mobile-agent",
        "- gui-agent",
        "- openmobile",
        "---",
        "",
        f"# {manifest['dataset_name']}: OpenMobile Factory export of run `{run_id}`",
        "",
        f"Format `{manifest['format']}` ({manifest['model_format']}); {len(selected)} trajectories, "
        f"{sum(len(s.steps) for s in selected)} steps, {samples} samples. "
        + ", ".join(f"{split} {split_counts[split]} trajectories" for split in sorted(split_counts)),
        "",
        "Files: " + ", ".join(f"`{f}`" for f in files),
        "",
        "## Per app and strategy",
        "",
        *_table(
            ("app", "strategy", "trajectories", "samples"),
            [(a, s, per[(a, s)], per_samples[(a, s)]) for a, s in sorted(per)],
        ),
        "",
        "## Outcomes",
        "",
        *_table(("signal", "true in kept trajectories"), sorted(signals.items())),
        "",
        f"- error recoveries: {sum(er)} in {sum(1 for e in er if e)} trajectories ({_dist(er)} per trajectory)",
        f"- interventions: {sum(t.interventions for t in trajs)}",
        f"- steps per trajectory: {_dist([len(s.steps) for s in selected])}",
        f"- words per sample thought: {_dist(thoughts)}",
        "",
        "## Left out",
        "",
        *(_table(("reason", "count"), sorted(dropped.items())) if dropped else ["nothing"]),
        "",
        "## Provenance",
        "",
        f"- openmobile-factory {__version__}; run code version {(run or {}).get('code_version')}, "
        f"seed {(run or {}).get('seed')}",
        f"- producers of the steps: {', '.join(models) or 'none'}",
        "- offline producers (`offline:…`) are the factory's model-free baselines, not a model's output",
        "",
        "Export options:",
        "",
        "```json",
        json.dumps(manifest, indent=2, sort_keys=True),
        "```",
        "",
        "Run configuration:",
        "",
        "```json",
        json.dumps((run or {}).get("config", {}), indent=2, sort_keys=True, default=str),
        "```",
        "",
        "## Usage",
        "",
        usage.strip(),
        "",
    ]
    return "\n".join(lines)
