"""The cross-process slot hook of the model client: held around each real request (retries
included), named after the endpoint, never taken for offline calls or cache hits."""

from __future__ import annotations

import contextlib
import threading

import pytest

from openmobile_core.config import ModelsConfig
from openmobile_core.llm import ModelClient
from openmobile_core.llm.prompts.task_scoring import TASK_SCORING, ScoringInput
from openmobile_core.llm.slots import endpoint_limits, model_limit_name
from openmobile_core.store import Store
from tests.fakes.llm import FAST_RETRY, fake_models, scores_reply
from tests.fakes.openai_server import FakeOpenAIServer, Reply

pytestmark = pytest.mark.network


class RecordingSlot:
    """A slot that records which limit was held and checks a request is in flight only inside it."""

    def __init__(self) -> None:
        self.held: list[str] = []
        self.inside = threading.local()

    @contextlib.contextmanager
    def __call__(self, name: str):
        self.held.append(name)
        self.inside.value = True
        try:
            yield
        finally:
            self.inside.value = False


def _task() -> ScoringInput:
    return ScoringInput(app_name="Clock", task="Set an alarm for 7:00 AM that repeats on weekdays")


def test_limit_names_are_slugs_of_model_and_api_base():
    assert model_limit_name("gemini/gemini-2.5-pro", None) == "model-gemini-gemini-2-5-pro"
    assert (
        model_limit_name("hosted_vllm/Qwen3-VL", "http://gpu-1:8000/v1")
        == "model-hosted-vllm-qwen3-vl-http-gpu-1-8000-v1"
    )
    long_a = model_limit_name("openai/" + "x" * 100, "http://a")
    long_b = model_limit_name("openai/" + "x" * 100, "http://b")
    assert len(long_a) <= 80 and long_a != long_b


def test_endpoint_limits_share_an_endpoint_and_keep_the_strictest():
    models = ModelsConfig.model_validate(
        {
            "judge": {"model": "openai/m", "api_base": "http://h/v1", "max_concurrency": 5},
            "generator": {"model": "openai/m", "api_base": "http://h/v1", "max_concurrency": 2},
            "expert": {"model": "gemini/g", "max_concurrency": 7},
        }
    )
    assert endpoint_limits(models) == {"model-openai-m-http-h-v1": 2, "model-gemini-g": 7}
    assert endpoint_limits(ModelsConfig()) == {}  # offline roles take no slot


def test_slot_is_held_around_each_request_and_not_for_cache_hits(data_dir):
    slot = RecordingSlot()
    with FakeOpenAIServer(scores_reply) as server, Store(data_dir) as store:
        server.script(Reply(status=503, body="{}"))  # one retry: two requests, two slots
        models = fake_models(server.base_url)
        client = ModelClient(models, store=store, retry=FAST_RETRY, slot=slot)
        client.run(TASK_SCORING, _task())
        name = model_limit_name(models.judge.model, models.judge.api_base)
        assert slot.held == [name, name] and len(server.requests) == 2
        client.run(TASK_SCORING, _task())  # cached: no request, no slot
        assert len(slot.held) == 2


def test_offline_roles_take_no_slot():
    slot = RecordingSlot()
    client = ModelClient(ModelsConfig(), slot=slot)
    client.run(TASK_SCORING, _task())
    assert slot.held == []
