"""Functionality extraction F(s) for one screen — the paper's appendix prompt, verbatim."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

from pydantic import Field, RootModel, field_validator, model_validator

from openmobile_core.llm.messages import ImagePart, Message, system, user
from openmobile_core.llm.prompts.base import Prompt, Reply
from openmobile_core.ui.element import Bounds

ElementType = Literal["functionality", "data"]


@dataclass(frozen=True, slots=True)
class AnnotationInput:
    """One screen to annotate and how the explorer got there.

    ``screen_png`` is the paper's "Screen After" (the screen annotated); ``before_png`` with
    ``action_bounds`` is the previous screen with the action area boxed in red. ``hierarchy_xml``
    and ``breadcrumb`` (where the screen is, by its own name: the memory stage passes the screen's
    title, e.g. "Network & internet") feed the offline annotator; the paper's prompt does not show
    them to the model.
    """

    app_name: str
    screen_png: bytes
    hierarchy_xml: str = ""
    breadcrumb: str = ""
    action_type: str = "launch"
    before_png: bytes | None = None
    action_bounds: Bounds | None = None


@dataclass(frozen=True, slots=True)
class ExtractedFunctionality:
    """One element of F(s). ``bounds`` is known only when the offline annotator read it from the tree."""

    type: ElementType
    label: str
    description: str
    bounds: Bounds | None = None


class ElementOut(Reply):
    type: ElementType
    label: str = Field(min_length=1)
    description: str = Field(min_length=1)

    @field_validator("type", mode="before")
    @classmethod
    def _lower(cls, value: Any) -> Any:
        return value.strip().lower() if isinstance(value, str) else value


class ElementsOut(RootModel[list[ElementOut]]):
    @model_validator(mode="before")
    @classmethod
    def _unwrap(cls, value: Any) -> Any:
        # Some models wrap the list: {"elements": [...]}. Accept exactly one list-valued key.
        if isinstance(value, dict):
            lists = [v for v in value.values() if isinstance(v, list)]
            if len(lists) == 1:
                return lists[0]
        return value


SYSTEM = """You are a GUI screenshot analysis expert. You will be provided with:
1. A screenshot of a UI screen (Screen Before) with the action area marked in red
2. The action type performed
3. The resulting screenshot after the action (Screen After)
4. The name of the Android app

Your task is to analyze the elements on the second screenshot (Screen After) ONLY. The first screenshot is provided only as context to help you understand the app's state.

Each element should be output as a dictionary:

{
    "type": "functionality" or "data",
    "label": "A short phrase describing its identifier on this screen",
    "description": "A few sentences describing this element's functionality"
}

The description should be comprehensive and detailed:
- Include the hierarchical location within the app (e.g., which menu, which settings page, which sub-section)
- Explain what this element does at the phone/device level, so that someone reading this description can fully understand the element's role and functionality without seeing the screenshot.

Here are examples showing bad descriptions and their improved versions:

Example 1:
- Bad: "A WiFi toggle that enables or disables WiFi connectivity."
- Reason: Too vague; does not specify location or device-level changes.
- Good: "This toggle under System Settings > Network & Internet > Wi-Fi enables or disables Wi-Fi on the device, allowing the phone to scan for available wireless networks and connect/disconnect from them."

Example 2:
- Bad: "A Reminder option enables users to set a reminder."
- Reason: Too vague; does not explain what scenario it is used for.
- Good: "In the calendar app's event creation/edit screen, this reminder option schedules a notification before the event starts (e.g., 10 minutes in advance), helping the user receive an alert at the chosen lead time."

Output a JSON list only. No markdown, no comments, no extra text. Start with [ and end with ]."""

USER = """App: {app_name}
Action: {action_type}

The first image is Screen Before (with action area marked in red). The second image is Screen After. Please analyze the elements on the second image."""

# Our addition for the one case the paper's template does not cover: a session's first screen.
USER_NO_BEFORE = """App: {app_name}
Action: {action_type}

There is no Screen Before: the image is the screen shown when the app was launched. Please analyze the elements on this image."""


class FunctionalityExtractionPrompt(
    Prompt[AnnotationInput, list[ExtractedFunctionality]],
    id="functionality_extraction",
    version="1",
    role="annotator",
    schema=ElementsOut,
):
    def format_input(self, inputs: AnnotationInput) -> list[Message]:
        if inputs.before_png is None:
            text = USER_NO_BEFORE.format(app_name=inputs.app_name, action_type=inputs.action_type)
            return [system(SYSTEM), user(ImagePart(inputs.screen_png), text)]
        text = USER.format(app_name=inputs.app_name, action_type=inputs.action_type)
        before = ImagePart(inputs.before_png, mark=inputs.action_bounds)
        return [system(SYSTEM), user(before, ImagePart(inputs.screen_png), text)]

    def format_output(self, parsed: ElementsOut, inputs: AnnotationInput) -> list[ExtractedFunctionality]:
        seen: set[tuple[str, str]] = set()
        out = []
        for element in parsed.root:
            key = (element.type, element.label.strip().lower())
            if key in seen:  # models sometimes list one element twice
                continue
            seen.add(key)
            out.append(
                ExtractedFunctionality(element.type, element.label.strip(), element.description.strip())
            )
        return out


FUNCTIONALITY_EXTRACTION = FunctionalityExtractionPrompt()
