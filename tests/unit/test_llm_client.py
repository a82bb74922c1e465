"""The model client through litellm's real HTTP path against the fake server: cache, retries, re-asks, costs."""

from __future__ import annotations

import json
import threading

import pytest

from openmobile_core.errors import (
    ModelClientError,
    ModelOutputError,
    ModelRateLimitError,
    ModelServerError,
    ModelTimeoutError,
    is_transient,
)
from openmobile_core.llm import ModelClient
from openmobile_core.llm.messages import system, user
from openmobile_core.llm.prompts.task_scoring import TASK_SCORING, ScoringInput, TaskScores
from openmobile_core.store import Store
from openmobile_core.store.llm_calls import LlmCallRepo
from tests.fakes.llm import FAST_RETRY, fake_models, scores_reply
from tests.fakes.openai_server import FakeOpenAIServer, Faults, Reply

pytestmark = pytest.mark.network

VALID = '{"complexity": 3, "clarity": 4, "reasonableness": 5, "reason": "fine"}'


@pytest.fixture()
def server():
    with FakeOpenAIServer(scores_reply) as s:
        yield s


def _client(server, store=None, run_id="r1", **overrides) -> ModelClient:
    return ModelClient(
        fake_models(server.base_url, **overrides), store=store, run_id=run_id, retry=FAST_RETRY
    )


def _task(i: int = 0) -> ScoringInput:
    return ScoringInput(app_name="Clock", task=f"Set an alarm for 7:{i:02d} AM that repeats on weekdays")


def test_structured_call_is_validated_recorded_and_priced(server, data_dir):
    with Store(data_dir) as store:
        result = _client(server, store).run_detailed(TASK_SCORING, _task())
        assert isinstance(result.value, TaskScores) and result.value.clarity == 4
        (row,) = LlmCallRepo(store).calls()
    request = server.requests[0]
    assert request.body["model"] == "gpt-4o-mini" and request.body["temperature"] == 0.0
    assert row.status == "ok" and row.role == "judge" and row.model == "openai/gpt-4o-mini"
    assert (row.prompt_id, row.prompt_version, row.run_id) == ("task_scoring", "1", "r1")
    assert (row.tokens_in, row.tokens_out, row.attempts, row.reasks) == (11, 7, 1, 0)
    assert row.cost_known and row.cost == pytest.approx(result.info.cost) and row.cost > 0
    assert json.loads(row.response)["clarity"] == 4


def test_cache_hit_sends_nothing_and_costs_nothing_in_the_next_run(server, data_dir):
    with Store(data_dir) as store:
        first = _client(server, store, run_id="r1").run(TASK_SCORING, _task())
        server.reset_log()
        again = _client(server, store, run_id="r2").run_detailed(TASK_SCORING, _task())
        assert again.value == first and again.info.cached and again.info.cost == 0.0
        assert server.requests == []
        repo = LlmCallRepo(store)
        assert [c.run_id for c in repo.calls()] == ["r1"]  # the rerun paid nothing, so no ledger row
        _client(server, store).run(TASK_SCORING, _task(), use_cache=False)
        assert len(server.requests) == 1  # bypassing the cache on purpose does ask


def test_changed_prompt_input_misses_the_cache(server, data_dir):
    with Store(data_dir) as store:
        client = _client(server, store)
        client.run(TASK_SCORING, _task(1))
        client.run(TASK_SCORING, _task(2))
        client.run(TASK_SCORING, _task(1))
    assert len(server.requests) == 2


def test_429_is_retried_after_the_servers_retry_after(server):
    server.script(Reply(status=429, headers={"retry-after-ms": "300"}, body='{"error": {"message": "slow"}}'))
    result = _client(server).run_detailed(TASK_SCORING, _task())
    assert result.info.attempts == 2 and len(server.requests) == 2
    gap = server.requests[1].at - server.requests[0].at
    assert gap >= 0.3  # backoff alone (FAST_RETRY) would be ≤ 50 ms


def test_5xx_and_connection_failures_are_retried(server):
    server.script(Reply(status=500, body='{"error": {"message": "boom"}}'), Reply(status=503, body="{}"))
    assert _client(server).run_detailed(TASK_SCORING, _task()).info.attempts == 3


def test_4xx_is_not_retried_and_is_permanent(server, data_dir):
    server.script(Reply(status=400, body='{"error": {"message": "bad image"}}'))
    with Store(data_dir) as store:
        with pytest.raises(ModelClientError) as info:
            _client(server, store).run(TASK_SCORING, _task())
        (row,) = LlmCallRepo(store).calls()
    assert len(server.requests) == 1 and not is_transient(info.value) and info.value.status_code == 400
    assert row.status == "error" and "bad image" in row.error


def test_persistent_rate_limit_ends_in_a_transient_error(server):
    server.script(*[Reply(status=429, headers={"Retry-After": "0"}, body="{}")] * 4)
    with pytest.raises(ModelRateLimitError) as info:
        _client(server, max_retries=3).run(TASK_SCORING, _task())
    assert is_transient(info.value) and info.value.attempts == 4 and len(server.requests) == 4


def test_unreachable_endpoint_is_a_transient_server_error():
    models = fake_models("http://127.0.0.1:9/v1", max_retries=1)
    with pytest.raises(ModelServerError) as info:
        ModelClient(models, retry=FAST_RETRY).run(TASK_SCORING, _task())
    assert is_transient(info.value) and info.value.attempts == 2


def test_slow_reply_times_out_and_the_retry_succeeds():
    faults = Faults(rate_slow=1.0, slow_seconds=3.0, max_errors_per_body=1)
    with FakeOpenAIServer(scores_reply, faults=faults) as server:
        result = _client(server, timeout=0.4).run_detailed(TASK_SCORING, _task())
    assert result.info.attempts == 2 and server.fault_log == ["slow"]


def test_timeouts_on_every_attempt_end_in_a_timeout_error():
    with (
        FakeOpenAIServer(lambda r: Reply(content=VALID, delay=3.0)) as server,
        pytest.raises(ModelTimeoutError) as info,
    ):
        _client(server, timeout=0.3, max_retries=1).run(TASK_SCORING, _task())
    assert is_transient(info.value) and len(server.requests) == 2


def test_malformed_reply_is_reasked_with_the_problem(server):
    server.script('{"complexity": 3, "clarity": 4, "reasonab', "Sure, it looks like a fine task to me!")
    result = _client(server).run_detailed(TASK_SCORING, _task())
    assert result.value.reasonableness == 5 and result.info.reasks == 2
    first_reask = server.requests[1].messages
    assert first_reask[-2] == {"role": "assistant", "content": '{"complexity": 3, "clarity": 4, "reasonab'}
    assert "cut off" in first_reask[-1]["content"]
    assert "no JSON" in server.requests[2].messages[-1]["content"]


def test_schema_violation_is_reasked_with_the_validation_error(server):
    server.script('{"complexity": 7, "clarity": 4, "reasonableness": 5}')
    assert _client(server).run(TASK_SCORING, _task()).complexity != 7
    assert "complexity" in server.requests[1].messages[-1]["content"]


def test_a_reply_that_never_validates_is_a_recorded_failure(data_dir):
    with FakeOpenAIServer(lambda r: "I cannot score this task.") as server, Store(data_dir) as store:
        with pytest.raises(ModelOutputError) as info:
            _client(server, store, reasks=1).run(TASK_SCORING, _task())
        (row,) = LlmCallRepo(store).calls()
        assert not is_transient(info.value) and len(server.requests) == 2
        assert row.status == "invalid" and row.reasks == 1 and row.tokens_in == 22
        assert row.response == "I cannot score this task." and "no JSON" in row.error
        # A failed call is never served from the cache: the rerun asks again.
        server.responder = lambda r: VALID
        assert _client(server, store).run(TASK_SCORING, _task()).clarity == 4


def test_unknown_model_has_null_cost_flagged(server, data_dir):
    with Store(data_dir) as store:
        info = _client(server, store, model="openai/our-own-qwen").run_detailed(TASK_SCORING, _task()).info
        (row,) = LlmCallRepo(store).calls()
    assert info.cost is None and row.cost is None and row.cost_known is False and row.tokens_in == 11


def test_concurrency_per_model_is_bounded_by_max_concurrency():
    with FakeOpenAIServer(scores_reply, latency=0.15) as server:
        outcomes = _client(server, max_concurrency=3).map(
            TASK_SCORING, [_task(i) for i in range(12)], max_workers=8
        )
    assert all(o.ok for o in outcomes)
    assert 2 <= server.max_in_flight <= 3


def test_map_keeps_order_and_reports_failures_per_item(server):
    def reply(request):
        return "no json here" if "7:05" in request.text() else scores_reply(request)

    server.responder = reply
    outcomes = _client(server, reasks=0).map(TASK_SCORING, [_task(i) for i in range(8)])
    assert [o.ok for o in outcomes] == [i != 5 for i in range(8)]
    assert isinstance(outcomes[5].error, ModelOutputError)
    assert outcomes[3].value.reason == f"len {len(_task(3).task)}"


def test_identical_concurrent_calls_send_one_request(data_dir):
    with FakeOpenAIServer(scores_reply, latency=0.2) as server, Store(data_dir) as store:
        client = _client(server, store)
        results: list[TaskScores] = []
        threads = [
            threading.Thread(target=lambda: results.append(client.run(TASK_SCORING, _task())))
            for _ in range(6)
        ]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert len(server.requests) == 1 and len(set(results)) == 1 and len(results) == 6
        assert client.stats.cache_hits == 5


def test_free_text_completion_is_cached_too(server, data_dir):
    server.responder = lambda r: "Hello there"
    with Store(data_dir) as store:
        client = _client(server, store)
        first = client.complete(
            "judge", [system("be brief"), user("say hello")], prompt_id="greet", prompt_version="1"
        )
        second = client.complete(
            "judge", [system("be brief"), user("say hello")], prompt_id="greet", prompt_version="1"
        )
    assert first.value == second.value == "Hello there" and second.info.cached and len(server.requests) == 1


def test_acceptance_200_calls_survive_429s_and_malformed_replies_and_rerun_sends_nothing(data_dir):
    """Issue 5 acceptance: 30% 429s, 10% malformed; all validate; an identical rerun makes zero requests."""
    faults = Faults(rate_429=0.3, rate_malformed=0.1, retry_after="0", retry_after_ms="2", seed=5)
    tasks = [ScoringInput("Clock", f"Task number {i}: set an alarm for 7 AM on weekdays") for i in range(200)]
    with FakeOpenAIServer(scores_reply, faults=faults) as server, Store(data_dir) as store:
        models = fake_models(server.base_url, roles=("judge", "annotator"))
        client = ModelClient(models, store=store, run_id="run1", retry=FAST_RETRY)
        half = len(tasks) // 2
        outcomes = client.map(TASK_SCORING, tasks[:half]) + client.map(
            TASK_SCORING, tasks[half:], role="annotator"
        )
        assert all(o.ok for o in outcomes), [str(o.error) for o in outcomes if not o.ok][:3]
        assert all(isinstance(o.value, TaskScores) for o in outcomes)
        n429 = server.fault_log.count("429")
        nbad = sum(server.fault_log.count(k) for k in ("truncated", "prose"))
        requests = len(server.requests)
        assert n429 / requests > 0.15 and nbad >= 10  # the faults really happened
        assert client.stats.retries == n429 and client.stats.reasks == nbad

        server.reset_log()
        rerun = ModelClient(models, store=store, run_id="run2", retry=FAST_RETRY)
        again = rerun.map(TASK_SCORING, tasks[:half]) + rerun.map(
            TASK_SCORING, tasks[half:], role="annotator"
        )
        assert server.requests == []
        assert [o.value for o in again] == [o.value for o in outcomes]

        by_role = {(c.role, c.model): c for c in LlmCallRepo(store).costs("run1")}
        assert set(by_role) == {("judge", "openai/gpt-4o-mini"), ("annotator", "openai/gpt-4o-mini")}
        assert all(
            c.calls == half and c.failed == 0 and c.cost > 0 and c.tokens_in > 0 for c in by_role.values()
        )
        assert sum(c.attempts for c in by_role.values()) == requests
        assert LlmCallRepo(store).costs("run2") == []


def test_screenshots_are_sent_downscaled_with_the_action_box_and_cached_by_hash(data_dir):
    import base64
    import io

    from PIL import Image

    from openmobile_core.llm.prompts.functionality_extraction import FUNCTIONALITY_EXTRACTION, AnnotationInput
    from openmobile_core.ui.element import Bounds
    from tests.fakes.llm import elements_reply

    def png(color):
        buf = io.BytesIO()
        Image.new("RGB", (1080, 2400), color).save(buf, format="PNG")
        return buf.getvalue()

    before, after = png((255, 255, 255)), png((0, 0, 0))
    inputs = AnnotationInput(
        "Settings", after, action_type="click", before_png=before, action_bounds=Bounds(0, 0, 540, 1200)
    )
    with FakeOpenAIServer(elements_reply) as server, Store(data_dir) as store:
        models = fake_models(server.base_url, roles=("annotator",), max_image_side=480)
        client = ModelClient(models, store=store, retry=FAST_RETRY)
        elements = client.run(FUNCTIONALITY_EXTRACTION, inputs)
        assert [e.label for e in elements] == ["Wi-Fi", "Home network"]
        urls = server.requests[0].images()
        sent = [Image.open(io.BytesIO(base64.b64decode(u.split(",", 1)[1]))).convert("RGB") for u in urls]
        assert [im.size for im in sent] == [(216, 480), (216, 480)]
        assert sent[0].getpixel((1, 100))[0] > 200 and sent[0].getpixel((1, 100))[1] < 80  # red edge survived
        assert sent[1].getpixel((1, 100)) == (0, 0, 0)
        assert client.run(FUNCTIONALITY_EXTRACTION, inputs) == elements and len(server.requests) == 1
        moved = AnnotationInput(
            "Settings", after, action_type="click", before_png=before, action_bounds=Bounds(0, 0, 10, 10)
        )
        client.run(FUNCTIONALITY_EXTRACTION, moved)
        assert len(server.requests) == 2  # another action box is another request


def test_the_bound_is_per_endpoint_across_separately_built_clients():
    with FakeOpenAIServer(scores_reply, latency=0.15) as server:
        clients = [_client(server, max_concurrency=2), _client(server, max_concurrency=2)]
        threads = [
            threading.Thread(target=c.map, args=(TASK_SCORING, [_task(i + 10 * k) for i in range(6)]))
            for k, c in enumerate(clients)
        ]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
    assert len(server.requests) == 12 and server.max_in_flight == 2
