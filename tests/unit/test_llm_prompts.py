"""Prompts: the paper's texts kept verbatim, ids and versions, image order, and parsing into output records."""

from __future__ import annotations

import json

import pytest

from openmobile_core.llm.messages import ImagePart
from openmobile_core.llm.prompts import PROMPTS, get_prompt
from openmobile_core.llm.prompts.functionality_extraction import (
    FUNCTIONALITY_EXTRACTION,
    AnnotationInput,
    ExtractedFunctionality,
)
from openmobile_core.llm.prompts.mobile_use_step import (
    MOBILE_USE_STEP,
    StepInput,
    StepOutput,
    assistant_text,
    system_prompt,
    tool_schema,
    user_text,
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
            JudgeInput("t", (), (AFTER,), ended_with="answer", answer="3"),
            '{"success": false, "reason": "no"}',
            lambda o: not o.success,
        ),
        (
            REASONING_REWRITE,
            RewriteInput("t", (), AFTER, Action.click(1, 2)),
            json.dumps({"thinking": " ".join(["word"] * 99) + "\n  end", "conclusion": "Tap  Add."}),
            lambda o: o.thinking == " ".join(["word"] * 99) + " end" and o.conclusion == "Tap Add.",
        ),
        (
            TEXT_INPUT,
            TextInputRequest("Contacts", "id/name"),
            '```json\n{"text": "Alice Baker"}\n```',
            lambda o: o.text == "Alice Baker",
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


# mobile_use_step (Qwen3-VL) -------------------------------------------------------------------
STEP = StepInput("Add a contact named 'Ann'", ("Open Contacts", "Tap 'Add'"), AFTER, (1080, 2400))


def test_mobile_use_system_prompt_is_the_qwen3vl_tool_block_on_the_999_grid():
    text = system_prompt()
    assert text.count("<tools>\n") == 1 and text.count("\n</tools>") == 1
    tools = json.loads(text.split("<tools>\n", 1)[1].split("\n</tools>", 1)[0])
    fn = tools["function"]
    assert tools["type"] == "function" and fn["name"] == "mobile_use"
    assert "The screen's resolution is 999x999." in fn["description"]
    props = fn["parameters"]["properties"]
    assert props["action"]["enum"] == [
        "click", "long_press", "swipe", "type", "answer", "system_button", "wait", "terminate"
    ]  # fmt: skip
    assert props["button"]["enum"] == ["Back", "Home", "Menu", "Enter"]
    assert props["status"]["enum"] == ["success", "failure"]
    assert "<tool_call>" in text and "Thought" in text and "Action" in text
    # Qwen2.5-VL: the resolution line states the resized image, in pixels.
    assert (
        "The screen's resolution is 1092x2436."
        in tool_schema((1092, 2436), grid="qwen25vl")["function"]["description"]
    )
    assert "999x999" not in system_prompt((1092, 2436), grid="qwen25vl")
    with pytest.raises(ValueError, match="size"):
        system_prompt(grid="qwen25vl")


def test_mobile_use_user_text_lists_the_progress_after_the_first_step():
    assert user_text("Open the clock", []) == "The user query: Open the clock"
    assert user_text("Open the clock", ["Press the Home button", "Tap 'Clock'"]) == (
        "The user query: Open the clock\n"
        "Task progress (You have done the following operation on the current device): "
        "Step 1: Press the Home button; Step 2: Tap 'Clock'; "
    )


@pytest.mark.parametrize(
    "action",
    [
        Action.click(500, 120),
        Action.long_press(3, 998, 2.0),
        Action.swipe(500, 800, 500, 200),
        Action.type_text('Ann "A." Lee'),
        Action.answer("3"),
        Action.system_button("Back"),
        Action.wait(2.0),
        Action.terminate("success"),
    ],
)
def test_mobile_use_assistant_text_round_trips_through_the_parser(action):
    text = assistant_text("The form is open; the name field is next.", "Tap the name field", action)
    assert text.startswith(
        'Thought: The form is open; the name field is next.\nAction: "Tap the name field"\n'
    )
    out = MOBILE_USE_STEP.parse(text, STEP)
    assert out == StepOutput("The form is open; the name field is next.", "Tap the name field", action, text)
    quoted = assistant_text("Type the name.", 'Type "Ann"', action)
    assert MOBILE_USE_STEP.parse(quoted, STEP).summary == 'Type "Ann"'


def test_mobile_use_request_is_text_then_screenshot_and_carries_the_monitor_guidance():
    plain = MOBILE_USE_STEP.format_input(STEP)
    assert plain[0].role == "system" and plain[0].text == system_prompt()
    assert [p.png for p in plain[1].images] == [AFTER]
    assert plain[1].text == user_text(STEP.instruction, STEP.history)
    assert "deviated" not in plain[1].text
    guided = StepInput(
        STEP.instruction, STEP.history, AFTER, (1080, 2400), "opened the dialer", "name not typed"
    )
    text = MOBILE_USE_STEP.format_input(guided)[1].text
    assert text.startswith(user_text(STEP.instruction, STEP.history))
    assert "opened the dialer" in text and "name not typed" in text


@pytest.mark.parametrize(
    "reply, problem",
    [
        ("", "empty"),
        ("Thought: tap it\nAction: tap", "no <tool_call>"),
        (
            'Thought: x\n<tool_call>\n{"name": "mobile_use", "arguments": {"action": "fly"}}\n</tool_call>',
            "fly",
        ),
        (
            'Thought: x\n<tool_call>\n{"name": "mobile_use", "arguments": {"action": "click", "coordinate": [5000, 1]}}\n</tool_call>',
            "outside",
        ),
        ('Thought: x\n<tool_call>\n{"name": "computer_use", "arguments": {}}\n</tool_call>', "mobile_use"),
        ('<tool_call>\n{"name": "mobile_use", "arguments": {"action": "wait"}}\n</tool_call>', "Thought"),
    ],
)
def test_mobile_use_rejects_malformed_replies_with_a_reason(reply, problem):
    with pytest.raises(OutputInvalid, match=problem):
        MOBILE_USE_STEP.parse(reply, STEP)
    assert "Thought:" in MOBILE_USE_STEP.reask("x").text and "<tool_call>" in MOBILE_USE_STEP.reask("x").text


def test_mobile_use_summary_falls_back_to_the_action_and_only_the_first_tool_call_counts():
    reply = (
        "Thought: go back\n"
        '<tool_call>\n{"name": "mobile_use", "arguments": {"action": "system_button", "button": "Back"}}\n</tool_call>\n'
        '<tool_call>\n{"name": "mobile_use", "arguments": {"action": "terminate", "status": "success"}}\n</tool_call>'
    )
    out = MOBILE_USE_STEP.parse(reply, STEP)
    assert out.action == Action.system_button("Back") and out.summary == "Press the Back button"


def test_success_judge_shows_the_last_screens_in_order():
    msgs = SUCCESS_JUDGE.format_input(
        JudgeInput("t", ("click",), (BEFORE, AFTER), ended_with="terminate(success)")
    )
    assert [i.png for i in msgs[1].images] == [BEFORE, AFTER] and "last one is the final screen" in msgs[
        1
    ].text
    none = SUCCESS_JUDGE.format_input(JudgeInput("t", ()))
    assert not none[1].images and "No final screenshot" in none[1].text


def test_reasoning_rewrite_sends_the_raw_response_and_the_monitor_reason_and_bounds_the_length():
    inputs = RewriteInput(
        "Add Ann",
        ("Open Contacts",),
        AFTER,
        Action.click(1, 2),
        "Thought: tap\nAction: ...",
        "opened the dialer",
    )
    msgs = REASONING_REWRITE.format_input(inputs)
    assert [i.png for i in msgs[1].images] == [AFTER]
    text = msgs[1].text
    assert "Thought: tap" in text and "opened the dialer" in text and "Step 1: Open Contacts" in text
    assert (
        "deviation"
        not in REASONING_REWRITE.format_input(RewriteInput("Add Ann", (), AFTER, Action.wait()))[1].text
    )
    with pytest.raises(OutputInvalid, match="words"):
        REASONING_REWRITE.parse('{"thinking": "too short", "conclusion": "Tap."}', inputs)
    with pytest.raises(OutputInvalid, match="conclusion"):
        REASONING_REWRITE.parse(json.dumps({"thinking": "w " * 120, "conclusion": "x " * 80}), inputs)
