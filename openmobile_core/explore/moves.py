"""Turn a policy's ``Move`` into the mobile_use ``Action``s that carry it out on the phone.

The action a transition records is the action executed (through ``ui.actuation.perform``), so a
recorded step replays on a fresh phone from the same state. Typing into a field that has no focus
is two steps, as for a finger and as in the mobile_use action space: a click that focuses the
field, then ``type`` (the next step, if the field did get the focus).
"""

from __future__ import annotations

import random
from dataclasses import dataclass
from typing import Protocol

from openmobile_core.explore.observe import Observation
from openmobile_core.explore.policy import Move
from openmobile_core.explore.scroll import scroll_target
from openmobile_core.ui.actions import Action
from openmobile_core.ui.element import UIElement


class TextSource(Protocol):
    """Chooses the text to type into an editable field (the ``text_input`` role)."""

    def text_for(self, element: UIElement, app: str, screen_texts: list[str], rng: random.Random) -> str: ...


@dataclass(frozen=True, slots=True)
class Step:
    """One executed step: the move it records (kind and target) and the action carried out."""

    move: Move
    action: Action


def scroll_box(obs: Observation) -> tuple[int, int, int, int]:
    """The scroll target's bounds (the middle of the screen when nothing scrolls)."""
    target = scroll_target(obs.elements)
    if target is not None:
        return target.bounds.as_tuple()
    w, h = obs.size
    return (0, h // 5, w, h * 4 // 5)


def plan(
    move: Move, obs: Observation, app: str, text: TextSource, rng: random.Random
) -> tuple[Step, Step | None]:
    """The step that carries out ``move`` now and, for a type into an unfocused field, the type that
    is to follow the focusing click."""
    size = obs.size
    if move.kind in ("click", "long_press", "type"):
        assert move.element is not None
        center = move.element.bounds.center
        if move.kind == "click":
            return Step(move, Action.from_pixels("click", size, xy=center)), None
        if move.kind == "long_press":
            return Step(move, Action.from_pixels("long_press", size, xy=center, time=1.0)), None
        value = text.text_for(move.element, app, [e.text for e in obs.elements if e.text], rng)
        typing = Step(move, Action.type_text(value))
        if move.element.focused:
            return typing, None
        return Step(Move("click", move.element), Action.from_pixels("click", size, xy=center)), typing
    if move.kind in ("scroll_up", "scroll_down"):
        left, top, right, bottom = scroll_box(obs)
        cx = (left + right) // 2
        hi, lo = top + (bottom - top) // 5, bottom - (bottom - top) // 5
        start, end = ((cx, lo), (cx, hi)) if move.kind == "scroll_down" else ((cx, hi), (cx, lo))
        return Step(move, Action.from_pixels("swipe", size, xy=start, xy2=end)), None
    return Step(move, Action.system_button("Back")), None


def still_due(pending: Step, after: Observation) -> Step | None:
    """The pending type, aimed at the field as it is now, if the focusing click gave it the focus."""
    target = pending.move.element
    assert target is not None
    signature = target.signature()
    for e in after.elements:
        if e.focused and e.is_editable and e.signature() == signature:
            return Step(Move("type", e), pending.action)
    return None
