"""Reasoning rewrite of the steps that become training samples (paper §3.3), with the action point marked.

    rewrites = rewrite_steps(client, task.instruction, sample_steps, blobs.get, context=all_steps)
    repo.set_rewrites(rewrites)        # (step id, thinking, conclusion, producer) rows
    rewrites.failed, rewrites.skipped  # what was not rewritten, and why

A step already rewritten by what is configured now (same backend, model, prompt and version) is
skipped, so a rerun rewrites nothing twice; a failed rewrite is counted and left out, never a lost batch.
"""

from __future__ import annotations

import io
import logging
from collections.abc import Callable, Sequence

from PIL import Image, ImageDraw

from openmobile_core.errors import ImageDecodeError, OpenMobileError, is_transient
from openmobile_core.llm.client import ModelClient
from openmobile_core.llm.prompts.reasoning_rewrite import REASONING_REWRITE, RewriteInput
from openmobile_core.store.records.producer import Producer
from openmobile_core.store.records.rollout import StepRecord
from openmobile_core.ui.actions import Action

log = logging.getLogger("openmobile_core.rollout")

MARK_COLOR = (255, 0, 0)
Rewrite = tuple[str, str, str, Producer]  # (step id, thinking, conclusion, producer)


class RewriteBatch(list[Rewrite]):
    """The rewrites made, as ``TrajectoryRepo.set_rewrites`` takes them, plus what was not rewritten:
    ``skipped`` (already rewritten by the current producer) and ``failed`` (their errors in ``errors``)."""

    def __init__(
        self,
        items: Sequence[Rewrite] = (),
        *,
        skipped: int = 0,
        errors: Sequence[str] = (),
        transient: int = 0,
    ) -> None:
        super().__init__(items)
        self.skipped = skipped
        self.errors = tuple(errors)
        self.transient = transient  # how many of ``errors`` a later retry may heal (rate limit, 5xx, …)

    @property
    def failed(self) -> int:
        return len(self.errors)


def mark_action(png: bytes, action: Action) -> bytes:
    """``png`` with the action point in red: a ringed cross for click/long-press, a ring at the start
    and an arrow to the end for a swipe; the bytes unchanged for actions without a point."""
    if action.coordinate is None:
        return png
    try:
        image = Image.open(io.BytesIO(png))
        image.load()
    except (OSError, ValueError) as exc:
        raise ImageDecodeError(f"screenshot is not a readable image ({len(png)} bytes): {exc}") from None
    image = image.convert("RGB")
    size = image.size
    radius = max(6, round(min(size) * 0.03))
    stroke = max(2, round(min(size) * 0.006))
    draw = ImageDraw.Draw(image)
    x, y = action.pixel(size)
    draw.ellipse((x - radius, y - radius, x + radius, y + radius), outline=MARK_COLOR, width=stroke)
    if action.coordinate2 is None:
        arm = radius // 2
        draw.line((x - arm, y, x + arm, y), fill=MARK_COLOR, width=stroke)
        draw.line((x, y - arm, x, y + arm), fill=MARK_COLOR, width=stroke)
    else:
        x2, y2 = action.pixel2(size)
        draw.line((x, y, x2, y2), fill=MARK_COLOR, width=stroke)
        _arrow_head(draw, (x, y), (x2, y2), radius, stroke)
    buf = io.BytesIO()
    image.save(buf, format="PNG")
    return buf.getvalue()


def _arrow_head(
    draw: ImageDraw.ImageDraw, start: tuple[int, int], end: tuple[int, int], length: int, stroke: int
) -> None:
    dx, dy = end[0] - start[0], end[1] - start[1]
    norm = max(1e-9, (dx * dx + dy * dy) ** 0.5)
    ux, uy = dx / norm, dy / norm
    # Two barbs at ±~27° back from the tip.
    for sx, sy in ((-uy, ux), (uy, -ux)):
        bx = end[0] - length * ux + 0.5 * length * sx
        by = end[1] - length * uy + 0.5 * length * sy
        draw.line((end[0], end[1], round(bx), round(by)), fill=MARK_COLOR, width=stroke)


def _histories(steps: Sequence[StepRecord], context: Sequence[StepRecord]) -> dict[str, tuple[str, ...]]:
    """Each step's history: the summaries of the earlier steps of its trajectory, oldest first."""
    by_trajectory: dict[str, list[StepRecord]] = {}
    for s in [*context, *steps]:
        by_trajectory.setdefault(s.trajectory_id, []).append(s)
    out = {}
    for s in steps:
        earlier = {o.index: o.summary for o in by_trajectory[s.trajectory_id] if o.index < s.index}
        out[s.id] = tuple(earlier[i] for i in sorted(earlier))
    return out


def _monitor_reason(step: StepRecord) -> str:
    if step.intervention and step.monitor is not None and step.monitor.deviated:
        return step.monitor.reason
    return ""


def rewrite_steps(
    client: ModelClient,
    instruction: str,
    steps: Sequence[StepRecord],
    screenshots: Callable[[str], bytes],
    *,
    context: Sequence[StepRecord] = (),
) -> RewriteBatch:
    """Rewrite the reasoning of ``steps`` (the caller picks those that become samples) with the
    ``rewriter`` role, concurrently (``client.map``).

    ``screenshots`` maps a step's ``screenshot_sha`` to its PNG. ``context`` is every step of the
    trajectories (default: ``steps``), for the history each step was taken after when only some
    of a trajectory's steps are rewritten.
    """
    current = client.producer(REASONING_REWRITE)
    todo = [
        s for s in steps if not (s.rewrite_producer is not None and s.rewrite_producer.same_source(current))
    ]
    skipped = len(steps) - len(todo)
    if not todo:
        return RewriteBatch(skipped=skipped)
    histories = _histories(todo, context or steps)
    errors: list[str] = []
    transient = 0
    ready: list[tuple[StepRecord, RewriteInput]] = []
    for s in todo:
        try:
            marked = mark_action(screenshots(s.screenshot_sha), s.action)
        except OpenMobileError as exc:  # a missing or unreadable screenshot fails this step only
            errors.append(f"{s.id}: {type(exc).__name__}: {exc}")
            transient += is_transient(exc)
            continue
        inputs = RewriteInput(
            instruction=instruction,
            history=histories[s.id],
            marked_png=marked,
            action=s.action,
            raw_response=s.raw_response,
            monitor_reason=_monitor_reason(s),
            original_thought=s.thought,
        )
        ready.append((s, inputs))
    done: list[Rewrite] = []
    outcomes = client.map(REASONING_REWRITE, [i for _, i in ready])
    for (step, _), outcome in zip(ready, outcomes, strict=True):
        if outcome.error is not None or outcome.value is None or outcome.info is None:
            errors.append(f"{step.id}: {type(outcome.error).__name__}: {outcome.error}")
            transient += is_transient(outcome.error)
            continue
        done.append((step.id, outcome.value.thinking, outcome.value.conclusion, outcome.info.producer))
    if errors:
        log.warning("reasoning rewrite failed for %d of %d steps: %s", len(errors), len(todo), errors[0])
    return RewriteBatch(done, skipped=skipped, errors=errors, transient=transient)
