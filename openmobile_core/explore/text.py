"""Text for editable fields during exploration, from the ``text_input`` role (model or offline rules)."""

from __future__ import annotations

import random
from collections.abc import Callable

from openmobile_core.llm.prompts.text_input import TextInputRequest
from openmobile_core.ui.element import UIElement


class RoleTextSource:
    """Builds the field's request (hints, nearby labels, a seed from the session's rng) and asks ``ask``."""

    def __init__(
        self, ask: Callable[[TextInputRequest], str], app_names: dict[str, str] | None = None
    ) -> None:
        self.ask = ask
        self.app_names = app_names or {}

    def text_for(self, element: UIElement, app: str, screen_texts: list[str], rng: random.Random) -> str:
        labels = tuple(t for t in (element.hint, *screen_texts[:6]) if t)
        request = TextInputRequest.for_element(
            element,
            self.app_names.get(app, app),
            screen_title=screen_texts[0] if screen_texts else "",
            nearby_labels=labels,
            seed=rng.randrange(2**31),
        )
        return self.ask(request)
