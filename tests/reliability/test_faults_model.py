"""Fault matrix, model cells: 429 storms with and without Retry-After, 5xx, timeouts, replies that are
not JSON, JSON of the wrong shape and empty replies, for every stage a model touches (memory,
synthesize, rollout; export calls no model), each through litellm's real HTTP path to the fake server
and the real flows on a temporary Prefect server, ending equal to a clean run's data with no call paid
twice; and the model client's backoff and concurrency bound under a storm."""

from __future__ import annotations

import hashlib
import itertools
import json
import re
import shutil
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest

from openmobile_core.config import ModelConfig, ModelsConfig, Settings
from openmobile_core.llm.client import ModelClient
from openmobile_core.llm.prompts.mobile_use_step import assistant_text
from openmobile_core.llm.prompts.task_scoring import TASK_SCORING, ScoringInput
from openmobile_core.llm.retry import RetryPolicy
from openmobile_core.llm.transport import configure_litellm
from openmobile_core.store import Store
from openmobile_core.store.llm_calls import LlmCallRepo
from openmobile_core.store.memory import MemoryRepo
from openmobile_core.store.rollout import TrajectoryRepo
from openmobile_core.store.runs import RunRepo
from openmobile_core.store.tasks import TaskRepo
from openmobile_core.ui.actions import Action
from tasks.runtime import close_all
from tests.fakes.llm import scores_reply
from tests.fakes.openai_server import FakeOpenAIServer, Faults, RecordedRequest, opening
from tests.reliability.datadiff import diff_data_dirs

pytestmark = [pytest.mark.prefect, pytest.mark.slow, pytest.mark.network]

APP = "com.google.android.contacts"
RUN = "fm"
STAGES = ("memory", "synthesize", "rollout")
ROLES = {
    "memory": ("annotator",),
    "synthesize": ("generator", "judge"),
    "rollout": ("learner", "monitor", "expert", "judge", "rewriter"),
}
MAX_RETRIES, REASKS, TIMEOUT, CONCURRENCY = 2, 1, 2.0, 4
ASKS = REASKS + 1
ATTEMPTS = MAX_RETRIES + 1

# The error class each fault ends in once its budget is spent, and whether that class is transient.
KIND_ERROR = {
    "429_retry_after": ("ModelRateLimitError", True),
    "429_bare": ("ModelRateLimitError", True),
    "500": ("ModelServerError", True),
    "timeout": ("ModelTimeoutError", True),
    "prose": ("ModelOutputError", False),
    "wrong_shape": ("ModelOutputError", False),
    "empty": ("ModelOutputError", False),
}
SERVED_AS = {"429_retry_after": "429", "429_bare": "429", "500": "500", "timeout": "slow"}


def faults_for(kind: str, *, beyond_budget: bool) -> Faults:
    """Within budget: every request meets the fault, as many times as the client may retry or
    re-ask, and heals. Beyond it: every second distinct request meets it on every retry or re-ask
    (sticky) and fails; the others never do."""
    rate = 1.0
    common: dict[str, Any] = {"sticky": beyond_budget, "seed": 17, "retry_after_ms": None}
    if kind in SERVED_AS:
        knobs: dict[str, Any] = {"max_errors_per_body": ATTEMPTS if beyond_budget else MAX_RETRIES}
        if kind.startswith("429"):
            knobs |= {"rate_429": rate, "retry_after": "0.05" if kind == "429_retry_after" else None}
        elif kind == "500":
            knobs["rate_500"] = rate
        else:
            knobs |= {"rate_slow": rate, "slow_seconds": TIMEOUT + 1.0}
        return Faults(**common, **knobs)
    return Faults(
        **common,
        rate_malformed=rate,
        malformed_kinds=(kind,),
        max_malformed_per_conversation=ASKS if beyond_budget else REASKS,
    )


# --- one responder for every role ------------------------------------------------------------------
def _digest(request: RecordedRequest) -> str:
    """The conversation's opening, hashed: a re-ask gets the answer its first ask would have had."""
    return hashlib.sha256(json.dumps(opening(request.messages), sort_keys=True).encode()).hexdigest()


def _opening_text(request: RecordedRequest) -> str:
    return RecordedRequest(request.path, {}, {"messages": opening(request.messages)}, 0.0).text()


WORDS = ["Gym", "Dentist", "Piano", "Budget", "Garden", "Flight", "Yoga", "Chess", "Laundry", "Taxes"]


def route(request: RecordedRequest) -> str:
    """A valid answer for each role, a pure function of the conversation's opening."""
    role = request.body["model"]
    d = _digest(request)
    text = _opening_text(request)
    word = WORDS[int(d[:2], 16) % len(WORDS)]
    if role == "annotator":
        return json.dumps(
            [
                {"type": "functionality", "label": f"{word} {d[:4]}", "description": f"Opens the {word} {d[:6]} page."},
                {"type": "data", "label": f"Entry {d[4:8]}", "description": f"The saved {word.lower()} entry {d[8:12]}."},
            ]
        )  # fmt: skip
    if role == "generator":
        return json.dumps(
            [
                {"reasoning": "form and list", "task": f"In Contacts, create a contact named '{word} {d[:4]}' with the phone number 555-01{int(d[4:6], 16) % 90 + 10}"},
                {"reasoning": "question", "task": f"In Contacts, how many contacts mention '{word} {d[6:10]}'? Answer with a single number."},
            ]
        )  # fmt: skip
    if role == "judge":
        if "reasonableness" in text:
            return json.dumps(
                {"complexity": 1 + int(d[:2], 16) % 5, "clarity": 5, "reasonableness": 5, "reason": d[:8]}
            )
        return json.dumps({"success": True, "reason": f"looks done {d[:6]}"})
    if role == "monitor":
        return json.dumps(
            {"deviated": True, "reason": f"The agent only waited ({d[:6]}).", "summary": "waited"}
        )
    if role == "rewriter":
        thinking = " ".join([f"The screen shows what the task needs ({d[:6]}), so finishing is right."] * 10)
        return json.dumps({"thinking": thinking, "conclusion": "Finish the task."})  # 110 words
    if role == "learner":
        return assistant_text("Let the screen settle.", "Wait", Action.wait(1))
    if role == "expert":
        return assistant_text("The task is done.", "Finish", Action.terminate("success"))
    raise AssertionError(f"no route for model {role!r}")


# --- the stages, run as flows ----------------------------------------------------------------------
def settings_for(data_dir: Path, base_url: str) -> dict[str, Any]:
    def seat(role: str) -> dict[str, Any]:
        return {
            "model": f"openai/{role}",
            "api_base": base_url,
            "timeout": TIMEOUT,
            "max_retries": MAX_RETRIES,
            "reasks": REASKS,
            "max_concurrency": CONCURRENCY,
        }

    roles = {r for rs in ROLES.values() for r in rs}
    return Settings.model_validate(
        {
            "data_dir": str(data_dir),
            "devices": {"spec": "sim:1"},
            "orchestration": {"retries": 0, "retry_delay": 0},
            "models": {
                "retry": {"base_delay": 0.02, "max_delay": 0.2, "jitter": 0.5, "max_retry_after": 1.0},
                **{r: seat(r) for r in sorted(roles)},
            },
            # Embeddings from the fake server too: deterministic, and no local model to load.
            "memory": {"embedding_model": "litellm:openai/embed", "embedding_api_base": base_url},
            "synthesis": {"max_screens_per_app": 2},
            "rollout": {
                "strategy": "error_intervention",
                "max_steps": 4,
                "success_source": "judge",
                "planner_budget": 10,
            },
        }
    ).model_dump(mode="json")


def run_stage(stage: str, config: dict[str, Any]) -> dict[str, Any]:
    from flows.memory import memory_flow
    from flows.rollout import rollout_flow
    from flows.sharding import summary_of
    from flows.synthesize import synthesize_flow

    flows: dict[str, Callable[[], dict[str, Any]]] = {
        "memory": lambda: memory_flow(run=RUN, config=config),
        "synthesize": lambda: synthesize_flow(run=RUN, config=config),
        "rollout": lambda: rollout_flow(run=RUN, limit=1, config=config),
    }
    try:
        return summary_of(flows[stage])
    finally:
        close_all()


def rerun_failed(config: dict[str, Any]) -> dict[str, Any]:
    """What `openmobile rerun --failed --run fm` runs."""
    from flows.rerun import rerun_flow

    try:
        return rerun_flow(run=RUN, config=config)
    finally:
        close_all()


def chat_requests(server: FakeOpenAIServer) -> list[RecordedRequest]:
    return [r for r in server.requests if r.path.rstrip("/").endswith("/chat/completions")]


@dataclass
class Chain:
    """Data dir snapshots of one clean run, built stage by stage as cells need them (a memory cell
    needs no synthesize or rollout): ``before[stage]`` is the data a stage starts from, ``after[stage]``
    what it ends with; ``paid[stage]`` the completions it was answered."""

    server: FakeOpenAIServer
    root: Path
    before: dict[str, Path] = field(default_factory=dict)
    after: dict[str, Path] = field(default_factory=dict)
    paid: dict[str, int] = field(default_factory=dict)

    @property
    def work(self) -> Path:
        return self.root / "work"

    def ready(self, stage: str) -> None:
        """Run the clean chain up to ``stage`` (once)."""
        config = settings_for(self.work, self.server.base_url)
        for step in STAGES[: STAGES.index(stage) + 1]:
            if step in self.after:
                continue
            self.before[step] = shutil.copytree(self.work, self.root / f"before-{step}")
            self.server.reset_faults()
            summary = run_stage(step, config)
            assert not summary["failed"] and APP in summary["done"], summary
            self.paid[step] = self.server.served["ok"]
            assert len(chat_requests(self.server)) == self.paid[step] > 0  # clean: no retry, no re-ask
            self.after[step] = shutil.copytree(self.work, self.root / f"after-{step}")


@pytest.fixture(scope="module")
def chain(tmp_path_factory, prefect_server):
    """One app explored offline; memory → synthesize → rollout then run with every role a model on
    one fake server (one server: its address is part of every request hash and shard's params)."""
    from flows.explore import explore_flow

    root = tmp_path_factory.mktemp("faults-model")
    with FakeOpenAIServer(route) as server:
        chain = Chain(server, root)
        offline = Settings.model_validate(
            {"data_dir": str(chain.work), "devices": {"spec": "sim:1"}, "orchestration": {"retries": 0}}
        ).model_dump(mode="json")
        assert not explore_flow(run=RUN, apps=[APP], sessions_per_app=1, steps=6, config=offline)["failed"]
        close_all()
        yield chain
    close_all()


# --- what a stage recorded about the failures ------------------------------------------------------
def item_errors(data_dir: Path, stage: str) -> list[tuple[str, bool | None]]:
    """(error, transient) of each failed item of the stage: a screen, a source or a trajectory."""
    with Store(data_dir) as store:
        if stage == "memory":
            return [
                (s.annotation_error or "", s.annotation_error_transient)
                for s in MemoryRepo(store).screens(RUN, APP)
                if s.annotation_status == "failed"
            ]
        if stage == "synthesize":
            return [
                (s.error or "", s.error_transient)
                for s in TaskRepo(store).sources(RUN, APP, "memory").values()
                if s.status == "failed"
            ]
        return [
            (t.error or "", None) for t in TrajectoryRepo(store).trajectories(RUN) if t.status == "failed"
        ]


def stage_shard(data_dir: Path, stage: str):
    with Store(data_dir) as store:
        [shard] = [s for s in RunRepo(store).shards(RUN) if s.stage.split(".")[0] == stage]
        return shard


def failed_calls(data_dir: Path, roles: tuple[str, ...]):
    with Store(data_dir) as store:
        return [c for c in LlmCallRepo(store).calls(RUN) if c.role in roles and c.status != "ok"]


# --- the cells -------------------------------------------------------------------------------------
KINDS = tuple(KIND_ERROR)
CELLS = [(stage, kind, beyond) for stage in STAGES for kind in KINDS for beyond in (False, True)]
# The default run: one cell per stage, covering a transient storm past its budget, a healed one and
# a permanent reply fault (the rollout cell guards the three rollout fixes); `--exhaustive` runs all 42.
DEFAULT = {("memory", "429_bare", True), ("synthesize", "500", False), ("rollout", "prose", True)}


def _cell_params():
    for stage, kind, beyond in CELLS:
        marks = () if (stage, kind, beyond) in DEFAULT else (pytest.mark.exhaustive,)
        name = f"{stage}-{kind}-{'rerun' if beyond else 'healed'}"
        yield pytest.param(stage, kind, beyond, id=name, marks=marks)


@pytest.mark.parametrize(("stage", "kind", "beyond_budget"), list(_cell_params()))
def test_model_fault_cell(chain, tmp_path, stage, kind, beyond_budget):
    server = chain.server
    chain.ready(stage)
    data_dir = shutil.copytree(chain.before[stage], tmp_path / "data")
    config = settings_for(data_dir, server.base_url)
    error_class, transient = KIND_ERROR[kind]
    served_as = SERVED_AS.get(kind, kind)

    server.reset_faults(faults_for(kind, beyond_budget=beyond_budget))
    summary = run_stage(stage, config)
    faulty = Counter(server.served)
    bodies = Counter(json.dumps(r.body, sort_keys=True) for r in chat_requests(server))
    conversations = Counter(_digest(r) for r in chat_requests(server))
    assert faulty[served_as] > 0, f"the fault never happened: {dict(faulty)}"
    if kind != "timeout":
        # A request the client gave up on (a timeout) still occupies the server until it answers;
        # the client's bound is on the requests it waits for (see the storm test below).
        assert server.max_in_flight <= CONCURRENCY, server.max_in_flight

    if not beyond_budget:
        # Every request met the fault as often as the budget allows, and every call healed in it.
        assert not summary["failed"], summary
        if kind in SERVED_AS:
            assert set(bodies.values()) == {ATTEMPTS}, bodies.values()
            assert faulty[served_as] == MAX_RETRIES * faulty["ok"]
        else:
            assert set(conversations.values()) == {ASKS}, conversations.values()
            assert faulty[served_as] == REASKS * faulty["ok"]
        assert not failed_calls(data_dir, ROLES[stage])
        rerun = Counter()
    else:
        # Some calls spent their budget: recorded with their kind on the call, the item and the
        # shard; only those items failed; then the storm is over and a rerun redoes just them.
        assert APP in summary["failed"] and error_class in summary["failed"][APP], summary
        calls = failed_calls(data_dir, ROLES[stage])
        assert calls and all(error_class in (c.error or "") or c.status == "invalid" for c in calls)
        assert {c.status for c in calls} == ({"error"} if transient else {"invalid"})
        per_call = ATTEMPTS if transient else ASKS
        counts = bodies if transient else conversations
        assert set(counts.values()) <= {1, per_call} and sum(n == per_call for n in counts.values()) == len(
            calls
        )
        shard = stage_shard(data_dir, stage)
        assert shard.status == "failed" and error_class in (shard.last_error or ""), shard
        items = item_errors(data_dir, stage)
        if stage != "rollout" or not transient:  # a transient rollout error fails the shard, not an episode
            assert items and all(error_class in e for e, _ in items), items
            assert all(t is None or t is transient for _, t in items), items
        server.reset_faults()
        result = rerun_failed(config)
        assert not any(s["failed"] for s in result.values()), result
        rerun = Counter(server.served)
        assert set(rerun) == {"ok"}, rerun

    # The same rows as the clean run, and every answer paid for once over the faulty run and the rerun.
    volatile = _volatile_for(kind, beyond_budget)
    diff = diff_data_dirs(chain.after[stage], data_dir, volatile=volatile)
    assert diff.empty, str(diff)
    assert faulty["ok"] + rerun["ok"] == chain.paid[stage], (faulty, rerun, chain.paid[stage])
    assert stage_shard(data_dir, stage).status == "done"


def _volatile_for(kind: str, beyond_budget: bool):
    """A call that healed by a re-ask honestly paid for the unusable reply too: its ledger row counts
    that ask (reasks, tokens, cost). Only those cells compare the ledger without those columns."""
    from openmobile_core.store.dump import VOLATILE

    if kind in SERVED_AS or beyond_budget:
        return VOLATILE
    return {**VOLATILE, "llm_calls": VOLATILE["llm_calls"] | {"reasks", "tokens_in", "tokens_out", "cost"}}


# --- the model client alone: backoff without Retry-After, the concurrency bound under a storm --------
def _client(server: FakeOpenAIServer, store: Store, retry: RetryPolicy, **cfg: Any) -> ModelClient:
    configure_litellm()  # what the entry does: no debug banner on every failed request
    seat = ModelConfig(model="openai/judge", api_base=server.base_url, timeout=5.0, **cfg)
    return ModelClient(ModelsConfig(judge=seat), store=store, run_id="c1", retry=retry)


def _gaps(server: FakeOpenAIServer) -> list[float]:
    at = [r.at for r in chat_requests(server)]
    return [b - a for a, b in itertools.pairwise(at)]


def test_429_without_retry_after_backs_off_exponentially_per_retry_config(data_dir, caplog):
    retry = RetryPolicy(base_delay=0.1, max_delay=0.25, jitter=0.5)
    faults = Faults(rate_429=1.0, retry_after=None, retry_after_ms=None, max_errors_per_body=3)
    with FakeOpenAIServer(scores_reply, faults=faults) as server, Store(data_dir) as store:
        client = _client(server, store, retry, max_retries=3)
        with caplog.at_level("INFO", logger="openmobile_core.llm"):
            result = client.run_detailed(TASK_SCORING, ScoringInput("Clock", "Set an alarm for 7 AM"))
        assert result.info.attempts == 4 and server.fault_log == ["429"] * 3
        planned = [float(m) for m in re.findall(r"retry \d of 3 in ([\d.]+)s", caplog.text)]
        gaps = _gaps(server)
        assert len(planned) == len(gaps) == 3, caplog.text
        # retry n waits base · 2^(n-1), capped at max_delay, times a jitter factor in [1 - jitter, 1];
        # and the client really waited that long before the next request.
        for n, (wait, gap) in enumerate(zip(planned, gaps, strict=True), start=1):
            backoff = min(retry.max_delay, retry.base_delay * 2 ** (n - 1))
            assert backoff * (1 - retry.jitter) - 0.01 <= wait <= backoff + 0.01, (n, planned)
            assert gap >= wait - 0.01, (n, gaps, planned)


def test_429_with_retry_after_waits_what_the_server_says(data_dir):
    retry = RetryPolicy(base_delay=0.001, max_delay=0.002, jitter=0.5, max_retry_after=5.0)
    faults = Faults(rate_429=1.0, retry_after="0.3", retry_after_ms=None, max_errors_per_body=2)
    with FakeOpenAIServer(scores_reply, faults=faults) as server, Store(data_dir) as store:
        result = _client(server, store, retry, max_retries=2).run_detailed(
            TASK_SCORING, ScoringInput("Clock", "Set an alarm for 7 AM")
        )
        assert result.info.attempts == 3
        assert all(gap >= 0.3 for gap in _gaps(server)), _gaps(server)  # not the 1 ms backoff


def test_a_storm_never_exceeds_max_concurrency_and_every_call_gets_through(data_dir):
    """40 calls at concurrency 4 into a storm of 429s without Retry-After, on a slow server: at most 4
    requests are ever in flight (backing off holds no slot), all 4 are used, every call validates
    within its retries, and the ledger holds one ok row per call."""
    faults = Faults(rate_429=0.6, retry_after=None, retry_after_ms=None, max_errors_per_body=3, seed=3)
    inputs = [ScoringInput("Clock", f"Set alarm number {i} for 7 AM") for i in range(40)]
    retry = RetryPolicy(base_delay=0.01, max_delay=0.05, jitter=0.5)
    with FakeOpenAIServer(scores_reply, faults=faults, latency=0.03) as server, Store(data_dir) as store:
        client = _client(server, store, retry, max_retries=3, max_concurrency=4)
        started = time.monotonic()
        outcomes = client.map(TASK_SCORING, inputs, max_workers=16)
        elapsed = time.monotonic() - started
        assert all(o.ok for o in outcomes), [str(o.error) for o in outcomes if not o.ok][:3]
        assert server.max_in_flight == 4, server.max_in_flight
        assert server.served["ok"] == 40 and server.served["429"] == len(chat_requests(server)) - 40 > 10
        calls = LlmCallRepo(store).calls("c1")
        assert len(calls) == 40 and {c.status for c in calls} == {"ok"}
        assert sum(c.attempts for c in calls) == len(chat_requests(server))
    assert elapsed < 30  # a sanity bound only (no timing assertion): a deadlock would hang here


def test_route_answers_a_reask_as_its_first_ask():
    """The responder's premise: a re-ask (the opening + the bad reply + a follow-up) is answered as
    the opening alone would be, for a prompt with a system turn and one without."""
    for opening_messages in (
        [{"role": "system", "content": "s"}, {"role": "user", "content": "u reasonableness"}],
        [{"role": "user", "content": "u"}],
    ):
        first = RecordedRequest(
            "/v1/chat/completions", {}, {"model": "judge", "messages": opening_messages}, 0
        )
        reask = RecordedRequest(
            "/v1/chat/completions",
            {},
            {
                "model": "judge",
                "messages": [*opening_messages, {"role": "assistant", "content": "x"}, {"role": "user", "content": "again"}],
            },
            0,
        )  # fmt: skip
        assert route(first) == route(reask)
        assert re.match(r"[\[{]", route(first))
