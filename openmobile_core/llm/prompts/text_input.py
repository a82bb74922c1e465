"""Text to type into an editable field during exploration, fitting the field's hints (ours)."""

from __future__ import annotations

from dataclasses import dataclass

from pydantic import Field

from openmobile_core.llm.messages import ImagePart, Message, system, user
from openmobile_core.llm.prompts.base import Prompt, Reply
from openmobile_core.ui.element import UIElement


@dataclass(frozen=True, slots=True)
class TextInputRequest:
    """An editable field and what surrounds it; ``seed`` makes the offline choice reproducible."""

    app_name: str
    resource_id: str = ""
    text: str = ""  # current text or hint shown in the field
    content_desc: str = ""
    screen_title: str = ""
    nearby_labels: tuple[str, ...] = ()  # texts next to the field, e.g. a "Phone" label above it
    screenshot_png: bytes | None = None
    seed: int = 0

    @classmethod
    def for_element(
        cls,
        element: UIElement,
        app_name: str,
        *,
        screen_title: str = "",
        nearby_labels: tuple[str, ...] = (),
        screenshot_png: bytes | None = None,
        seed: int = 0,
    ) -> TextInputRequest:
        return cls(
            app_name=app_name,
            resource_id=element.resource_id,
            text=element.text,
            content_desc=element.content_desc,
            screen_title=screen_title,
            nearby_labels=nearby_labels,
            screenshot_png=screenshot_png,
            seed=seed,
        )

    @property
    def hints(self) -> str:
        """Everything that says what the field is for, lower-cased, for keyword matching."""
        rid = self.resource_id.rsplit("/", 1)[-1].replace("_", " ")
        return " ".join([rid, self.text, self.content_desc, *self.nearby_labels]).lower()


@dataclass(frozen=True, slots=True)
class TextValue:
    text: str


class TextOut(Reply):
    text: str = Field(min_length=1, max_length=500)


SYSTEM = """You fill in text fields while exploring Android apps. Given an editable field and its context, reply with a realistic value a real user would type into it: a plausible name for a name field, a phone number for a phone field, a date in the format the field suggests, an amount for a price, a short meaningful title or note otherwise. Use fictional but realistic data. Never use real personal data and never leave the value empty.

Answer with one JSON object only, no markdown and no extra text:
{"text": "<the value to type>"}"""


class TextInputPrompt(
    Prompt[TextInputRequest, TextValue], id="text_input", version="1", role="text_input", schema=TextOut
):
    def format_input(self, inputs: TextInputRequest) -> list[Message]:
        lines = [f"App: {inputs.app_name}"]
        if inputs.screen_title:
            lines.append(f"Screen: {inputs.screen_title}")
        lines.append(f"Field resource-id: {inputs.resource_id or '(none)'}")
        lines.append(f"Field text or hint: {inputs.text or '(empty)'}")
        if inputs.content_desc:
            lines.append(f"Field description: {inputs.content_desc}")
        if inputs.nearby_labels:
            lines.append("Labels near the field: " + "; ".join(inputs.nearby_labels))
        text = "\n".join(lines)
        if inputs.screenshot_png is not None:
            return [system(SYSTEM), user(ImagePart(inputs.screenshot_png), text)]
        return [system(SYSTEM), user(text)]

    def format_output(self, parsed: TextOut, inputs: TextInputRequest) -> TextValue:
        return TextValue(parsed.text.strip() or parsed.text)


TEXT_INPUT = TextInputPrompt()
