"""The synthesis stage on a small explored run of the simulated phone: context, failures, idempotence,
strategies, filter reasons and ids (the generator behind the fake OpenAI-compatible server)."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from openmobile_core.config import MemoryConfig, ModelsConfig, SynthesisConfig
from openmobile_core.errors import ModelError
from openmobile_core.llm import ModelClient
from openmobile_core.llm.images import png_data_url, prepare_png
from openmobile_core.memory.stage import screen_context
from openmobile_core.store import Store
from openmobile_core.store.records.producer import Producer
from openmobile_core.store.records.tasks import Goal, GoalCheck, TaskRecord, TaskScoresRecord
from openmobile_core.store.tasks import TaskRepo, task_id
from openmobile_core.synthesis.candidates import memory_candidates, pick, split_budget
from openmobile_core.synthesis.filter import decide
from tests.fakes.openai_server import FakeOpenAIServer
from tests.unit.synthesis_helpers import (
    CLOCK,
    CONTACTS,
    RUN,
    build_run,
    copy_run,
    model_client,
    synthesize,
    tasks_reply,
)

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    path = tmp_path_factory.mktemp("synthesis") / "base"
    build_run(path)
    return path


@pytest.fixture()
def run_dir(built, tmp_path):
    return copy_run(built, tmp_path / "data")


def test_generator_request_holds_the_context_in_order(run_dir):
    """Each request: the current screen's functionalities, the images current → predecessor →
    successors, and the long-term memory (30 related functionalities where the app has them)."""
    with Store(run_dir) as store, FakeOpenAIServer(tasks_reply) as server:
        client = model_client(store, server.base_url)
        result = synthesize(store, client, budget=4)
        assert result.generated_now == 4 and len(server.requests) == 4
        side = client.config("generator").max_image_side
        by_current = {r.images()[0]: r for r in server.requests}
        sources = {t.source_id for t in TaskRepo(store).tasks(RUN, CONTACTS)}
        assert len(sources) == 4
        related_counts = []
        for screen_id in sources:
            c = screen_context(store, screen_id, MemoryConfig())
            url = lambda sha: png_data_url(prepare_png(store.blobs.get(sha), side))  # noqa: E731
            expected = [url(c.screen.screenshot_sha)]
            expected += [url(n.screenshot_sha) for n in c.short_term.predecessors]
            expected += [url(n.screenshot_sha) for n in c.short_term.successors]
            request = by_current[expected[0]]
            assert request.images() == expected
            assert len(c.short_term.predecessors) == 1 and len(c.short_term.successors) <= 3
            text = request.text()
            current = text.split("These are screens")[0]
            assert c.functionalities and all(f.description in current for f in c.functionalities)
            related = text.split("## Related Functionalities from Other Screens")[1].split("## Your Task")[0]
            lines = re.findall(r"^  \d+\. (.*)$", related, re.M)
            assert lines == [r.functionality.description for r in c.long_term]
            related_counts.append(len(lines))
        assert related_counts == [30] * 4


def test_invalid_reply_is_reasked_then_recorded_failed_and_redone(run_dir):
    with Store(run_dir) as store, FakeOpenAIServer(lambda r: "Sure, here are some ideas!") as server:
        client = model_client(store, server.base_url, reasks=1)
        with pytest.raises(ModelError) as err:
            synthesize(store, client, budget=2)
        assert err.value.transient is False and "2 source(s)" in str(err.value)
        assert len(server.requests) == 4  # each source: asked, re-asked once, still invalid
        reasks = [r for r in server.requests if len(r.messages) > 2]  # the reply and the error appended
        assert len(reasks) == 2
        repo = TaskRepo(store)
        progress = repo.sources(RUN, CONTACTS, "memory")
        assert {p.status for p in progress.values()} == {"failed"} and len(progress) == 2
        assert all(
            "ModelOutputError" in (p.error or "") and p.error_transient is False for p in progress.values()
        )
        assert repo.tasks(RUN) == []
        # An automatic retry leaves permanent failures for the next run: no request.
        server.reset_log()
        with pytest.raises(ModelError):
            synthesize(store, client, budget=2, retry_permanent=False)
        assert server.requests == []
        # The next run asks again, and a good reply completes the sources.
        server.responder = tasks_reply
        result = synthesize(store, client, budget=2)
        assert len(server.requests) == 2 and result.failed_sources == 0
        assert {p.status for p in repo.sources(RUN, CONTACTS, "memory").values()} == {"done"}


def test_a_second_synthesis_sends_nothing_and_adds_no_rows(run_dir):
    with Store(run_dir) as store, FakeOpenAIServer(tasks_reply) as server:
        client = model_client(store, server.base_url, roles=("generator", "judge"))
        server.responder = lambda r: (
            '{"complexity": 4, "clarity": 5, "reasonableness": 5, "reason": "ok"}'
            if "Instruction:" in r.text()
            else tasks_reply(r)
        )
        first = synthesize(store, client, budget=3)
        assert first.generated == 6 and len(server.requests) == 3 + 6  # 3 generations, 6 scores
        counts = store.table_counts()
        rows = [(t.id, t.status, t.reason, t.scores) for t in TaskRepo(store).tasks(RUN)]
        server.reset_log()
        again = synthesize(store, client, budget=3)
        assert server.requests == [] and again.generated_now == 0
        assert store.table_counts() == counts
        assert [(t.id, t.status, t.reason, t.scores) for t in TaskRepo(store).tasks(RUN)] == rows


def test_tasks_carry_provenance_producer_seed_and_deterministic_ids(run_dir):
    with Store(run_dir) as store, FakeOpenAIServer(tasks_reply) as server:
        synthesize(store, model_client(store, server.base_url), budget=2)
        tasks = TaskRepo(store).tasks(RUN)
        seeds = {r[0] for r in store.cursor().execute("SELECT seed FROM sessions").fetchall()}
        calls = {
            r[0]
            for r in store.cursor().execute("SELECT id FROM llm_calls WHERE role = 'generator'").fetchall()
        }
    assert len(tasks) == 4
    for t in tasks:
        assert t.id == task_id(RUN, "memory", t.source_id, t.index)
        assert t.source_screen_id == t.source_id and t.seed in seeds
        assert (t.producer.backend, t.producer.model, t.producer.prompt_id) == (
            "model",
            "openai/fake-vlm",
            "task_synthesis",
        )
        assert t.producer.call_id in calls and t.provenance["llm_call_id"] == t.producer.call_id
        p = t.provenance
        assert p["screens"]["current"] == t.source_id and len(p["screens"]["predecessors"]) == 1
        assert len(p["functionalities"]["long_term"]) == 30 and p["functionalities"]["current"]
        assert p["prompt"] == {"id": "task_synthesis", "version": "1"}
        assert t.scores is not None and t.scores.producer.model == "offline:heuristic-judge"


def test_coupled_and_reverse_land_in_the_same_tables(run_dir):
    with Store(run_dir) as store, FakeOpenAIServer(tasks_reply) as server:
        client = model_client(store, server.base_url)
        synthesize(store, client, budget=2)
        coupled = synthesize(store, client, strategy="coupled", budget=2)
        assert coupled.generated_now == 2 and len(server.requests) == 4
        for request in server.requests[2:]:  # one session's screenshots, no long-term memory
            assert "Related Functionalities from Other Screens (0 items)" in request.text()
            assert 1 < len(request.images()) <= 5
        reverse = synthesize(
            store, ModelClient(ModelsConfig(), store=store, run_id=RUN), strategy="reverse", budget=3
        )
        assert reverse.generated == 3 and len(server.requests) == 4  # offline reverse: no request
        repo = TaskRepo(store)
        strategies = {(a, s) for a, s, _status, _n in repo.counts(RUN)}
        assert strategies == {(CONTACTS, "memory"), (CONTACTS, "coupled"), (CONTACTS, "reverse")}
        rev = repo.tasks(RUN, strategy="reverse")
        assert all(
            t.producer.model == "offline:reverse-templater" and "low-level:" in t.reasoning for t in rev
        )
        assert all(t.provenance["source_transition_id"] == t.source_id for t in rev)
        cpl = repo.tasks(RUN, strategy="coupled")
        assert {t.source_id for t in cpl} <= {
            r[0] for r in store.cursor().execute("SELECT id FROM sessions").fetchall()
        }


def _task(i: int, clarity=5, reasonableness=5, total_extra=0, goal="valid") -> TaskRecord:
    producer = Producer("offline", "x", "task_synthesis", "1")
    return TaskRecord(
        id=f"t{i}", run_id="r", app="a", strategy="memory", source_screen_id="s", index=i,
        instruction=f"task {i}", reasoning="", goal=Goal((GoalCheck("a", "c"),), status=goal), seed=None,
        producer=producer, scores=TaskScoresRecord(2 + total_extra, clarity, reasonableness), source_id=f"s{i}",
    )  # fmt: skip


def test_filter_keeps_a_reason_for_every_dropped_task():
    tasks = [
        _task(0, total_extra=3),  # best: kept
        _task(1, total_extra=2),  # near-copy of 0 → duplicate_of:t0
        _task(2, clarity=3),  # low_clarity
        _task(3, reasonableness=2),  # low_reasonableness
        _task(4, goal="invalid"),  # invalid_goal
        _task(5, total_extra=1),  # distinct, kept
        _task(6),  # distinct but over the cap of 2
        _task(7, total_extra=1),  # near-copy of an earlier run's task
    ]
    e = np.eye(8, dtype=np.float32)
    v = e.copy()
    v[1] = 0.9 * e[0] + np.sqrt(1 - 0.9**2) * e[1]  # cosine 0.9 with task 0
    earlier = (0.95 * e[7] + np.sqrt(1 - 0.95**2) * e[3])[None, :]  # cosine 0.95 with task 7
    config = SynthesisConfig(cap_per_app=2, dedup_against_threshold=0.9)
    got = {d.task_id: (d.status, d.reason) for d in decide(tasks, v, config, ["old1"], earlier)}
    assert got == {
        "t0": ("accepted", ""),
        "t1": ("filtered", "duplicate_of:t0"),
        "t2": ("filtered", "low_clarity"),
        "t3": ("filtered", "low_reasonableness"),
        "t4": ("filtered", "invalid_goal"),
        "t5": ("accepted", ""),
        "t6": ("filtered", "over_cap"),
        "t7": ("filtered", "duplicate_of:old1"),
    }
    # Below the threshold nothing is a duplicate: 0.8 is the paper's bound, 0.9 > 0.8.
    loose = {d.task_id: d.reason for d in decide(tasks, v, SynthesisConfig(dedup_threshold=0.95))}
    assert loose["t1"] == ""


def test_filter_scope_embeds_each_distinct_text_once_and_only_what_dedup_reads(tmp_path):
    """Tasks filtered before dedup are not embedded, an instruction repeated in the scope and the task
    file is embedded once; the decisions are those of ``decide`` over every task's embedding."""
    from dataclasses import replace

    from openmobile_core.memory.embed import CallableEmbedder
    from openmobile_core.synthesis.stage import filter_scope

    tasks = [_task(0, total_extra=3), _task(1, clarity=3), _task(2, goal="invalid"), _task(3, total_extra=1)]
    tasks.append(replace(_task(4), instruction="task 0"))  # the same text as t0
    task_file = tmp_path / "tasks.txt"
    task_file.write_text("task 3\nsomething else\n")
    basis = {f"task {i}": i for i in range(5)} | {"something else": 5}
    asked: list[str] = []

    def fn(texts):
        asked.extend(texts)
        return np.eye(6, dtype=np.float32)[[basis[t] for t in texts]]

    config = SynthesisConfig(dedup_against_file=str(task_file))
    got = filter_scope(None, CallableEmbedder("eye", fn), tasks, config)  # type: ignore[arg-type]
    assert sorted(asked) == ["something else", "task 0", "task 3"]
    every = np.eye(6, dtype=np.float32)[[basis[t.instruction] for t in tasks]]
    earlier = np.eye(6, dtype=np.float32)[[3, 5]]
    assert got == decide(tasks, every, config, ["file:tasks.txt#1", "file:tasks.txt#2"], earlier)
    assert {d.task_id: d.reason for d in got} == {
        "t0": "", "t1": "low_clarity", "t2": "invalid_goal", "t3": "duplicate_of:file:tasks.txt#1",
        "t4": "duplicate_of:t0",
    }  # fmt: skip


def test_candidates_are_seeded_capped_and_need_a_predecessor(built):
    from openmobile_core.store.memory import MemoryRepo

    with Store(built) as store:
        repo = MemoryRepo(store)
        screens = [s.id for s in repo.screens(RUN, CLOCK)]
        neighbors = repo.neighbors(RUN, CLOCK)
    with_pred = {
        n.screen_id for n in neighbors if n.direction == "predecessor" and n.neighbor_id != n.screen_id
    }
    assert set(memory_candidates(screens, neighbors, 1)) == with_pred and with_pred < set(screens)
    assert memory_candidates(screens, neighbors, 0) == screens
    first = pick(screens, 5, 7, CLOCK, "memory")
    assert first == pick(list(reversed(screens)), 5, 7, CLOCK, "memory") and len(first) == 5
    assert pick(screens, 8, 7, CLOCK, "memory")[:5] == first  # a larger budget only adds
    assert pick(screens, 5, 8, CLOCK, "memory") != first  # another run seed, another order
    assert split_budget(["b", "a", "c"], 40, 7) == {"a": 3, "b": 2, "c": 2}
    assert split_budget(["a", "b"], 2, 100) == {"a": 2, "b": 2} and split_budget(["a"], 9, None) == {"a": 9}


def test_dedup_against_a_task_file(run_dir, tmp_path):
    """A task that repeats an instruction of the configured task file is dropped as
    ``duplicate_of:file:<name>#<line>``, without asking the generator again."""
    from openmobile_core.errors import ConfigError
    from openmobile_core.synthesis.filter import load_task_file

    with Store(run_dir) as store, FakeOpenAIServer(tasks_reply) as server:
        client = model_client(store, server.base_url)
        synthesize(store, client, budget=2)
        first = sorted(TaskRepo(store).tasks(RUN, status="accepted"), key=lambda t: t.id)[0]
        task_file = tmp_path / "tasks.jsonl"
        task_file.write_text(
            '\n{"instruction": "Water the plants on the balcony every Sunday"}\n'
            + json.dumps({"instruction": first.instruction})
            + "\n"
        )
        server.reset_log()
        synthesize(store, client, budget=2, config=SynthesisConfig(dedup_against_file=str(task_file)))
        assert server.requests == []
        again = TaskRepo(store).task(first.id)
        assert (again.status, again.reason) == ("filtered", "duplicate_of:file:tasks.jsonl#3")
    assert [i for i, _ in load_task_file(task_file)] == ["file:tasks.jsonl#2", "file:tasks.jsonl#3"]
    (tmp_path / "bad.jsonl").write_text('{"title": "no instruction"}\n')
    with pytest.raises(ConfigError, match="needs an 'instruction'"):
        load_task_file(tmp_path / "bad.jsonl")
    with pytest.raises(ConfigError, match="cannot read"):
        load_task_file(tmp_path / "missing.jsonl")
