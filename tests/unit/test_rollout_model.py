"""Model-backed rollout pieces over the fake OpenAI server through litellm: policy, monitor, judge."""

from __future__ import annotations

import base64
import hashlib
import io
import json

import pytest
from PIL import Image

from openmobile_core.errors import ModelOutputError
from openmobile_core.llm.client import ModelClient
from openmobile_core.llm.prompts.mobile_use_step import assistant_text, system_prompt, user_text
from openmobile_core.rollout.model_policy import ModelMonitor, ModelPolicy, judge_success
from openmobile_core.rollout.policy import EpisodeTask, MonitorView, Observation, StepView
from openmobile_core.store.db import Store
from openmobile_core.store.llm_calls import LlmCallRepo
from openmobile_core.store.records.tasks import Goal
from openmobile_core.ui.actions import Action
from tests.fakes.llm import FAST_RETRY, fake_models
from tests.fakes.openai_server import FakeOpenAIServer, RecordedRequest

pytestmark = pytest.mark.network

TASK = EpisodeTask("t1", "com.example.contacts", "Contacts", "Add a contact named 'Ann Lee'", Goal(), 7)


def _png(shade: int) -> bytes:
    buf = io.BytesIO()
    Image.new("RGB", (108, 240), (shade, shade, shade)).save(buf, format="PNG")
    return buf.getvalue()


def _obs(index: int, shade: int) -> Observation:
    png = _png(shade)
    return Observation(index, png, hashlib.sha256(png).hexdigest(), "<hierarchy/>", (1080, 2400), TASK.app)


def _image_bytes(url: str) -> bytes:
    return base64.b64decode(url.split(",", 1)[1])


def _client(
    server: FakeOpenAIServer, roles: tuple[str, ...], store: Store | None = None, **kw
) -> ModelClient:
    return ModelClient(
        fake_models(server.base_url, roles=roles, **kw), store=store, run_id="r1", retry=FAST_RETRY
    )


CLICK = Action.click(512, 300)
REPLY = assistant_text("The form is open; the name field comes first.", "Tap the name field", CLICK)


def test_policy_action_is_the_tool_call_and_the_request_is_the_qwen3vl_turn(data_dir):
    view = StepView(TASK, _obs(2, 40), ("Open Contacts", "Tap 'Add'"))
    with FakeOpenAIServer(lambda r: REPLY) as server, Store(data_dir) as store:
        policy = ModelPolicy(_client(server, ("learner",), store), "learner", "learner")
        proposal = policy.propose(view)
        (row,) = LlmCallRepo(store).calls()
    assert proposal.action == CLICK
    assert proposal.thought == "The form is open; the name field comes first."
    assert proposal.summary == "Tap the name field" and proposal.raw_response == REPLY
    assert proposal.producer.backend == "model" and proposal.producer.model == "openai/gpt-4o-mini"
    assert (proposal.producer.prompt_id, proposal.producer.prompt_version) == ("mobile_use_step", "1")
    assert proposal.call_ids == (row.id,) and proposal.producer.call_id == row.id and row.role == "learner"
    assert proposal.cost is not None and proposal.cost > 0 and proposal.latency_s > 0
    assert policy.actor == "learner" and policy.model == f"openai/gpt-4o-mini @ {server.base_url}"
    (request,) = server.requests
    system, user = request.messages
    assert system["content"] == system_prompt()
    assert user["content"][0] == {"type": "text", "text": user_text(TASK.instruction, view.history)}
    assert [_image_bytes(u) for u in request.images()] == [view.observation.screenshot]


def test_a_malformed_reply_is_reasked_then_surfaces_as_model_output_error(data_dir):
    with FakeOpenAIServer(lambda r: "Sure, I will tap the name field.") as server, Store(data_dir) as store:
        policy = ModelPolicy(_client(server, ("expert",), store, reasks=2), "expert", "expert")
        with pytest.raises(ModelOutputError, match=r"mobile_use_step.*no valid reply after 3 asks"):
            policy.propose(StepView(TASK, _obs(0, 10), ()))
        (row,) = LlmCallRepo(store).calls()
    assert len(server.requests) == 3 and row.status == "invalid" and row.reasks == 2
    reask = server.requests[1].messages[-1]
    assert reask["role"] == "user" and "no <tool_call>" in reask["content"]
    # The re-ask restates the Thought/Action/tool-call format, not the JSON prompts' reminder.
    assert "Thought:" in reask["content"] and "valid JSON" not in reask["content"]


def test_a_malformed_reply_then_a_good_one_gives_the_good_action():
    with FakeOpenAIServer() as server:
        server.script("Thought: tap\nAction: tap it", REPLY)
        proposal = ModelPolicy(_client(server, ("expert",)), "expert", "expert").propose(
            StepView(TASK, _obs(0, 10), ())
        )
    assert proposal.action == CLICK and len(server.requests) == 2


def test_the_expert_on_an_intervention_receives_the_monitors_reason():
    reason = "the agent opened the Phone dialer instead of Contacts"
    view = StepView(
        TASK, _obs(3, 90), ("Open Phone",), guidance=reason, guidance_summary="nothing entered yet"
    )
    with FakeOpenAIServer(lambda r: REPLY) as server:
        ModelPolicy(_client(server, ("expert",)), "expert", "expert").propose(view)
        ModelPolicy(_client(server, ("expert",)), "expert", "expert").propose(
            StepView(TASK, _obs(3, 90), ("Open Phone",))
        )
    guided, plain = server.requests
    assert reason in guided.text() and "nothing entered yet" in guided.text()
    assert reason not in plain.text()


def _verdict(request: RecordedRequest) -> str:
    deviated = "Open Phone" in request.text()
    return json.dumps(
        {"deviated": deviated, "reason": "opened the dialer" if deviated else "fine", "summary": "s"}
    )


def test_the_monitor_request_carries_exactly_the_last_two_screenshots_and_the_history(data_dir):
    older, previous, current = _obs(0, 10), _obs(1, 120), _obs(2, 230)
    history = ("Press the Home button", "Open Phone")
    view = MonitorView(TASK, history, current, previous, distances=(3, 4, 5))
    with FakeOpenAIServer(_verdict) as server, Store(data_dir) as store:
        outcome = ModelMonitor(_client(server, ("monitor",), store)).check(view)
        (row,) = LlmCallRepo(store).calls()
    (request,) = server.requests
    images = [_image_bytes(u) for u in request.images()]
    assert images == [previous.screenshot, current.screenshot] and older.screenshot not in images
    assert "Step 1: Press the Home button\nStep 2: Open Phone" in request.text()
    assert TASK.instruction in request.text()
    record = outcome.record
    assert record.deviated and record.reason == "opened the dialer" and record.summary == "s"
    assert record.producer is not None and record.producer.prompt_id == "monitor"
    assert outcome.call_ids == (row.id,) and outcome.cost is not None and outcome.cost > 0


def test_judge_verdict_is_parsed_with_the_final_screens_and_labelled_offline_without_a_model():
    finals = (_png(50), _png(60))
    with FakeOpenAIServer(lambda r: '{"success": true, "reason": "Ann Lee is listed"}') as server:
        ok, producer, call_ids, cost = judge_success(
            _client(server, ("judge",)),
            TASK,
            finals,
            ("Open Contacts",),
            None,
            ended_with="terminate(success)",
        )
        server.script('{"success": "no", "reason": "not saved"}')
        failed, *_ = judge_success(_client(server, ("judge",)), TASK, finals[-1:], ("Open Contacts",), None)
    assert ok is True and failed is False
    assert producer.backend == "model" and (producer.prompt_id, producer.prompt_version) == (
        "success_judge",
        "2",
    )
    assert call_ids == () and cost is not None and cost > 0  # no store: no ledger row
    first, second = server.requests
    assert [_image_bytes(u) for u in first.images()] == list(finals)
    assert len(second.images()) == 1 and "terminate(success)" in first.text()
    # The offline heuristic judge reads how the episode ended; its producer says offline.
    offline = ModelClient(fake_models("http://127.0.0.1:9/v1", roles=()))
    verdict, producer, _, cost = judge_success(
        offline, TASK, finals, ("Open Contacts",), None, ended_with="max_steps"
    )
    assert (
        verdict is False
        and producer.is_offline
        and producer.model == "offline:heuristic-judge"
        and cost == 0.0
    )
    answered, *_ = judge_success(offline, TASK, finals, ("Open Contacts",), "Ann Lee")
    assert answered is True  # an answer without ended_with counts as "answer"
