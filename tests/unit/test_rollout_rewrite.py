"""Reasoning rewrite: the red action marker, what the rewriter is sent, skip-on-rerun, failures kept apart."""

from __future__ import annotations

import base64
import dataclasses
import hashlib
import io
import json

import pytest
from PIL import Image

from openmobile_core.config import ModelsConfig
from openmobile_core.errors import BlobNotFoundError
from openmobile_core.llm.client import ModelClient
from openmobile_core.llm.prompts.reasoning_rewrite import REASONING_REWRITE
from openmobile_core.rollout.rewrite import mark_action, rewrite_steps
from openmobile_core.store.records.producer import Producer
from openmobile_core.store.records.rollout import MonitorRecord, StepRecord
from openmobile_core.ui.actions import Action
from tests.fakes.llm import FAST_RETRY, fake_models
from tests.fakes.openai_server import FakeOpenAIServer, RecordedRequest

W, H = 200, 400
INSTRUCTION = "Add a contact named 'Ann Lee'"
ACTOR = Producer("model", "openai/qwen3-vl", "mobile_use_step", "1")


def _png(shade: int) -> bytes:
    buf = io.BytesIO()
    Image.new("RGB", (W, H), (shade, shade, shade)).save(buf, format="PNG")
    return buf.getvalue()


def _pixel(png: bytes, xy: tuple[int, int]) -> tuple[int, int, int]:
    return Image.open(io.BytesIO(png)).convert("RGB").getpixel(xy)


def _is_red(rgb: tuple[int, int, int]) -> bool:
    return rgb[0] > 200 and rgb[1] < 60 and rgb[2] < 60


SHOTS = {hashlib.sha256(p).hexdigest(): p for p in (_png(30), _png(60), _png(90))}
SHAS = list(SHOTS)


def _step(index: int, action: Action, **kw) -> StepRecord:
    return StepRecord(
        trajectory_id="traj-1",
        index=index,
        actor=kw.pop("actor", "expert"),
        action=action,
        thought=kw.pop("thought", f"thought {index}"),
        summary=kw.pop("summary", f"summary {index}"),
        screenshot_sha=SHAS[index % len(SHAS)],
        screen_size=(W, H),
        producer=ACTOR,
        raw_response=kw.pop("raw_response", f"Thought: raw {index}"),
        **kw,
    )


def test_the_marker_is_red_at_the_point_an_arrow_for_a_swipe_and_absent_without_a_point():
    png = _png(30)
    click = Action.click(500, 250)
    x, y = click.pixel((W, H))
    marked = mark_action(png, click)
    assert _is_red(_pixel(marked, (x, y))) and not _is_red(_pixel(marked, (10, 10)))
    assert Image.open(io.BytesIO(marked)).size == (W, H)
    swipe = Action.swipe(500, 800, 500, 200)
    marked = mark_action(png, swipe)
    (sx, sy), (ex, ey) = swipe.pixel((W, H)), swipe.pixel2((W, H))
    assert _is_red(_pixel(marked, (sx, (sy + ey) // 2))) and _is_red(_pixel(marked, (ex, ey)))
    for action in (Action.type_text("Ann"), Action.system_button("Back"), Action.terminate("success")):
        assert mark_action(png, action) == png


def _rewrite_reply(request: RecordedRequest) -> str:
    if "poison" in request.text():
        return "I cannot help with that."
    index = request.text().split("Thought: raw ", 1)[1].split()[0]
    thinking = f"Step {index}: " + " ".join(["reasoning"] * 110)
    return json.dumps({"thinking": thinking, "conclusion": f"Tap the field for step {index}."})


def _client(server: FakeOpenAIServer, **kw) -> ModelClient:
    return ModelClient(fake_models(server.base_url, roles=("rewriter",), **kw), retry=FAST_RETRY)


@pytest.mark.network
def test_rewrite_sends_history_raw_response_monitor_reason_and_marked_screen_and_a_rerun_sends_nothing():
    monitor = MonitorRecord(True, "the learner opened the dialer", "nothing typed")
    steps = [
        _step(0, Action.click(100, 100), actor="learner", summary="Open Phone"),
        _step(1, Action.system_button("Back"), monitor=monitor, intervention=True, summary="Go back"),
        _step(2, Action.click(500, 250), summary="Tap 'Add'"),
    ]
    samples = steps[1:]  # the caller picks the expert steps; the learner's step is history only
    with FakeOpenAIServer(_rewrite_reply) as server:
        client = _client(server)
        batch = rewrite_steps(client, INSTRUCTION, samples, SHOTS.__getitem__, context=steps)
        assert len(server.requests) == 2 and batch.failed == 0 and batch.skipped == 0
        by_index = {r.text().split("Thought: raw ", 1)[1].split()[0]: r for r in server.requests}
        back, tap = by_index["1"], by_index["2"]
        assert "Step 1: Open Phone" in back.text() and "Step 2: Go back" not in back.text()
        assert "Step 1: Open Phone\nStep 2: Go back" in tap.text()
        assert "the learner opened the dialer" in back.text() and "opened the dialer" not in tap.text()
        assert INSTRUCTION in back.text() and "Thought: raw 1" in back.text()
        sent = base64.b64decode(tap.images()[0].split(",", 1)[1])
        assert _is_red(_pixel(sent, Action.click(500, 250).pixel((W, H))))
        assert base64.b64decode(back.images()[0].split(",", 1)[1]) == SHOTS[samples[0].screenshot_sha]
        assert [r[0] for r in batch] == [s.id for s in samples]
        _, thinking, conclusion, producer = batch[1]
        assert thinking.startswith("Step 2: reasoning") and conclusion == "Tap the field for step 2."
        assert producer.source() == ("model", "openai/gpt-4o-mini", "reasoning_rewrite", "2")
        # What the repo would store: a rerun over the rewritten steps asks nothing again.
        rewritten = {r[0]: r for r in batch}
        stored = [
            dataclasses.replace(
                s, rewritten_thought=rewritten[s.id][1], rewritten_conclusion=rewritten[s.id][2],
                rewrite_producer=rewritten[s.id][3],
            )
            for s in samples
        ]  # fmt: skip
        again = rewrite_steps(client, INSTRUCTION, stored, SHOTS.__getitem__, context=steps)
        assert len(server.requests) == 2 and list(again) == [] and again.skipped == 2
        # Another rewriter model is another source: those steps are rewritten again.
        other = ModelClient(
            fake_models(server.base_url, roles=("rewriter",), model="openai/other"), retry=FAST_RETRY
        )
        redo = rewrite_steps(other, INSTRUCTION, stored, SHOTS.__getitem__, context=steps)
        assert len(redo) == 2 and len(server.requests) == 4


@pytest.mark.network
def test_a_failed_rewrite_is_counted_and_left_out_never_a_lost_batch():
    steps = [
        _step(0, Action.click(100, 100)),
        _step(1, Action.click(200, 200), raw_response="Thought: poison 1"),
        _step(2, Action.click(300, 300)),
        dataclasses.replace(_step(3, Action.wait()), screenshot_sha="0" * 64),
    ]

    def shots(sha: str) -> bytes:
        if sha not in SHOTS:
            raise BlobNotFoundError(f"blob {sha}.png is missing")
        return SHOTS[sha]

    with FakeOpenAIServer(_rewrite_reply) as server:
        batch = rewrite_steps(_client(server, reasks=0), INSTRUCTION, steps, shots)
    assert [r[0] for r in batch] == [steps[0].id, steps[2].id]
    assert batch.failed == 2 and len(server.requests) == 3  # the missing screenshot is never sent
    assert any(steps[1].id in e for e in batch.errors) and any("missing" in e for e in batch.errors)


def test_offline_rewrite_is_a_labelled_template_and_is_skipped_on_rerun():
    client = ModelClient(ModelsConfig())
    monitor = MonitorRecord(True, "typed the wrong name", "")
    steps = [
        _step(0, Action.click(100, 100), summary="Open Contacts"),
        _step(1, Action.type_text("Ann Lee"), monitor=monitor, intervention=True, thought="Fix the name."),
    ]
    batch = rewrite_steps(client, INSTRUCTION, steps, SHOTS.__getitem__)
    assert len(batch) == 2
    _, thinking, conclusion, producer = batch[1]
    assert producer.is_offline and producer.model == "offline:template"
    assert producer.source() == client.producer(REASONING_REWRITE).source()
    assert INSTRUCTION in thinking and "Open Contacts" in thinking and "typed the wrong name" in thinking
    # The label lives on the producer, never in the text that becomes a training target.
    assert "Fix the name." in thinking and "model" not in thinking.lower()
    assert conclusion == 'I will type "Ann Lee" into the focused field.'
    first = batch[0][1]
    assert "first action" in first and "deviation" not in first
    stored = [dataclasses.replace(s, rewrite_producer=r[3]) for s, r in zip(steps, batch, strict=True)]
    assert list(rewrite_steps(client, INSTRUCTION, stored, SHOTS.__getitem__)) == []


def test_offline_conclusion_is_the_policys_own_words_for_the_action():
    # Later steps' history (and the exported task progress) shows the conclusion: it must name the
    # element as the policy did, not a grid point.
    client = ModelClient(ModelsConfig())
    said = _step(
        0,
        Action.click(933, 75),
        raw_response="Thought: open the sort menu.\nAction: \"Click 'Sort by'\"\n<tool_call>{}</tool_call>",
    )
    silent = _step(1, Action.click(933, 75), raw_response="")
    batch = rewrite_steps(client, INSTRUCTION, [said, silent], SHOTS.__getitem__)
    assert [r[2] for r in batch] == ["Click 'Sort by'.", "I will click the element at grid point [933, 75]."]
