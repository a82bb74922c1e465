"""Prompts: the paper's texts kept verbatim, ids and versions, image order, and parsing into output records."""

from __future__ import annotations

import json

import pytest

from openmobile_core.llm.messages import ImagePart
from openmobile_core.llm.prompts import PROMPTS, get_prompt
from openmobile_core.llm.prompts.expert_intervention import EXPERT_INTERVENTION, ExpertStep, InterventionInput
from openmobile_core.llm.prompts.functionality_extraction import (
    FUNCTIONALITY_EXTRACTION,
    AnnotationInput,
    ExtractedFunctionality,
)
from openmobile_core.llm.prompts.monitor import MONITOR, MonitorInput
from openmobile_core.llm.prompts.reasoning_rewrite import REASONING_REWRITE, RewriteInput
from openmobile_core.llm.prompts.success_judge import SUCCESS_JUDGE, JudgeInput
from openmobile_core.llm.prompts.task_scoring import TASK_SCORING, ScoringInput
from openmobile_core.llm.prompts.task_synthesis import TASK_SYNTHESIS, SynthesisInput, SynthesisScreen
from openmobile_core.llm.prompts.text_input import TEXT_INPUT, TextInputRequest
from openmobile_core.llm.structured import OutputInvalid
from openmobile_core.ui.actions import Action
from openmobile_core.ui.element import Bounds

BEFORE, AFTER, OTHER = b"before-png", b"after-png", b"other-png"


def test_prompt_ids_are_unique_and_versioned():
    assert len(PROMPTS) == 10
    for prompt_id, prompt in PROMPTS.items():
        assert prompt.id == prompt_id and prompt.version and prompt.role
        assert get_prompt(prompt_id) is prompt


def test_functionality_extraction_is_the_papers_prompt_with_the_boxed_before_screen_first():
    msgs = FUNCTIONALITY_EXTRACTION.format_input(
        AnnotationInput(
            "Clock", AFTER, action_type="click", before_png=BEFORE, action_bounds=Bounds(1, 2, 3, 4)
        )
    )
    sys_text = msgs[0].text
    for sentence in (
        "You are a GUI screenshot analysis expert.",
        "Your task is to analyze the elements on the second screenshot (Screen After) ONLY.",
        "This toggle under System Settings > Network & Internet > Wi-Fi enables or disables Wi-Fi on the device",
        "Output a JSON list only. No markdown, no comments, no extra text. Start with [ and end with ].",
    ):
        assert sentence in sys_text
    images = msgs[1].images
    assert (
        [i.png for i in images] == [BEFORE, AFTER]
        and images[0].mark == Bounds(1, 2, 3, 4)
        and images[1].mark is None
    )
    assert "App: Clock\nAction: click" in msgs[1].text
    launch = FUNCTIONALITY_EXTRACTION.format_input(AnnotationInput("Clock", AFTER))
    assert [i.png for i in launch[1].images] == [AFTER]


def test_functionality_output_accepts_wrapped_lists_and_drops_repeats():
    reply = json.dumps(
        {
            "elements": [
                {"type": "Functionality", "label": "Add alarm", "description": "Creates an alarm."},
                {"type": "functionality", "label": "add alarm", "description": "Again."},
                {"type": "data", "label": "7:00 AM", "description": "An alarm time."},
            ]
        }
    )
    out = FUNCTIONALITY_EXTRACTION.parse(reply, AnnotationInput("Clock", AFTER))
    assert out == [
        ExtractedFunctionality("functionality", "Add alarm", "Creates an alarm."),
        ExtractedFunctionality("data", "7:00 AM", "An alarm time."),
    ]
    with pytest.raises(OutputInvalid, match="type"):
        FUNCTIONALITY_EXTRACTION.parse('[{"type": "button", "label": "x", "description": "y"}]', None)


def test_task_synthesis_is_the_papers_prompt_with_memory_sections():
    current = SynthesisScreen(AFTER, (ExtractedFunctionality("functionality", "Add", "Adds an alarm."),))
    inputs = SynthesisInput(
        "Clock",
        current,
        preceding=(SynthesisScreen(BEFORE, ()),),
        successors=(SynthesisScreen(OTHER, (ExtractedFunctionality("data", "7:00", "Alarm time."),)),),
        related=("Sets the snooze length in Clock settings.",),
    )
    msgs = TASK_SYNTHESIS.format_input(inputs)
    assert "You are a GUI explorer." in msgs[0].text
    assert "Generated tasks should start from the phone's home screen" in msgs[0].text
    assert "Record an audio file in Wav format with 48kHz sample rate" in msgs[0].text
    assert [i.png for i in msgs[1].images] == [AFTER, BEFORE, OTHER]
    text = msgs[1].text
    for piece in (
        "**Elements on Current Screen** (1 items):",
        '1. "type": functionality, "description": Adds an alarm.',
        "### Preceding Screen 1",
        "### Associated Screen 1",
        "## Related Functionalities from Other Screens (1 items)",
        "generate 1–3 high-quality GUI tasks",
    ):
        assert piece in text
    tasks = TASK_SYNTHESIS.parse('{"reasoning": "r", "task": "Set an alarm for 7 AM on weekdays"}', inputs)
    assert [t.task for t in tasks] == ["Set an alarm for 7 AM on weekdays"]


@pytest.mark.parametrize(
    "prompt, inputs, reply, check",
    [
        (
            TASK_SCORING,
            ScoringInput("Clock", "Set an alarm"),
            '{"complexity": 2, "clarity": "4", "reasonableness": 5}',
            lambda o: o.total == 11,
        ),
        (
            MONITOR,
            MonitorInput("t", ("click",), AFTER, BEFORE),
            '{"deviated": "yes", "reason": "wrong app", "summary": "s"}',
            lambda o: o.deviated,
        ),
        (
            SUCCESS_JUDGE,
            JudgeInput("t", (), AFTER, ended_with="answer", answer="3"),
            '{"success": false, "reason": "no"}',
            lambda o: not o.success,
        ),
        (
            REASONING_REWRITE,
            RewriteInput("t", (), AFTER, Action.click(1, 2)),
            '{"thought": "The  Add button\\ncreates it."}',
            lambda o: o.thought == "The Add button creates it.",
        ),
        (
            TEXT_INPUT,
            TextInputRequest("Contacts", "id/name"),
            '```json\n{"text": "Alice Baker"}\n```',
            lambda o: o.text == "Alice Baker",
        ),
        (
            EXPERT_INTERVENTION,
            InterventionInput("t", (), AFTER, "opened wrong app"),
            '{"thought": "go back", "action": {"action": "system_button", "button": "Back"}}',
            lambda o: o == ExpertStep("go back", Action.system_button("Back")),
        ),
    ],
)
def test_each_prompt_parses_into_its_record(prompt, inputs, reply, check):
    msgs = prompt.format_input(inputs)
    assert msgs[0].role == "system" and "JSON" in msgs[0].text and msgs[-1].role == "user"
    assert check(prompt.parse(reply, inputs))


def test_monitor_sees_the_last_two_screenshots_in_order():
    msgs = MONITOR.format_input(MonitorInput("Add a contact", ("click Contacts",), AFTER, BEFORE))
    assert [i.png for i in msgs[1].images] == [BEFORE, AFTER]
    assert "Step 1: click Contacts" in msgs[1].text


def test_expert_context_carries_the_monitor_analysis_and_rejects_invalid_actions():
    inputs = InterventionInput("Add a contact", ("click Phone",), AFTER, "opened the dialer", "nothing yet")
    text = EXPERT_INTERVENTION.format_input(inputs)[1].text
    assert "opened the dialer" in text and "nothing yet" in text
    with pytest.raises(OutputInvalid, match="action"):
        EXPERT_INTERVENTION.parse('{"thought": "x", "action": {"action": "fly"}}', inputs)
    with pytest.raises(OutputInvalid, match="outside"):
        EXPERT_INTERVENTION.parse(
            '{"thought": "x", "action": {"action": "click", "coordinate": [5000, 1]}}', inputs
        )


def test_image_parts_hash_their_bytes():
    assert ImagePart(b"a").sha256 != ImagePart(b"b").sha256
    assert "sha256" in repr(ImagePart(b"a")) and "b'a'" not in repr(ImagePart(b"a"))


def test_a_prompt_declares_its_identity_and_a_bad_one_fails_at_class_creation():
    from pydantic import BaseModel

    from openmobile_core.llm.prompts.base import Prompt

    class Out(BaseModel):
        x: int

    class Good(Prompt[str, int], id="probe", version="2", role="judge", schema=Out):
        def format_input(self, inputs: str) -> list:
            return []

        def format_output(self, parsed: BaseModel, inputs: str) -> int:
            return 0

    assert (Good.id, Good.version, Good.role, Good.schema) == ("probe", "2", "judge", Out)
    with pytest.raises(TypeError, match="unknown role 'oracle'"):

        class BadRole(Prompt[str, int], id="probe", version="1", role="oracle", schema=Out):
            pass

    with pytest.raises(TypeError, match="lacks version"):

        class NoVersion(Prompt[str, int], id="probe", role="judge", schema=Out):
            pass
