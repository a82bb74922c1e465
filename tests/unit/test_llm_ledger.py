"""The batched model-call ledger (llm/ledger.py) keeps the guarantees of one row per call: rows are in
the store when ``map``/``run`` return, identical requests in flight pay once, and a row that cannot be
written fails its item instead of vanishing."""

from __future__ import annotations

import threading
from collections.abc import Sequence
from typing import Any

import pytest

from openmobile_core.config import ModelsConfig
from openmobile_core.errors import StoreError
from openmobile_core.llm import ModelClient
from openmobile_core.llm.prompts.task_scoring import TASK_SCORING, ScoringInput
from openmobile_core.store import Store
from tests.fakes.llm import FAST_RETRY, fake_models, scores_reply
from tests.fakes.openai_server import FakeOpenAIServer


class FullDiskStore(Store):
    """A store whose ``llm_calls`` writes fail while ``full`` is set (a disk-full fault, not a mock:
    every other statement runs for real)."""

    full = False

    def upsert(self, table: str, rows: Sequence[dict[str, Any]], *args: Any, **kwargs: Any) -> int:
        if self.full and table == "llm_calls":
            raise StoreError("disk full (simulated)", transient=True)
        return super().upsert(table, rows, *args, **kwargs)


def test_identical_requests_in_one_map_pay_once_and_leave_one_row(tmp_path):
    with FakeOpenAIServer(scores_reply, latency=0.05) as server, Store(tmp_path) as store:
        client = ModelClient(fake_models(server.base_url, max_concurrency=4), store=store, run_id="r")
        same = ScoringInput("Clock", "Set an alarm for 7 AM")
        outcomes = client.map(TASK_SCORING, [same] * 8 + [ScoringInput("Clock", "Delete the alarm")])
        assert all(o.ok for o in outcomes)
        assert len(server.requests) == 2
        assert sum(o.info.cached for o in outcomes) == 7
        assert store.count("llm_calls") == 2
        assert len({o.info.call_id for o in outcomes[:8]}) == 1


def test_offline_rows_are_committed_when_map_returns(tmp_path):
    with Store(tmp_path) as store:
        client = ModelClient(ModelsConfig(), store=store, run_id="r")
        inputs = [ScoringInput("Clock", f"Set alarm {i}") for i in range(70)]  # > one batch
        outcomes = client.map(TASK_SCORING, inputs)
        assert all(o.ok for o in outcomes)
        # Counted on another thread's cursor: committed, not just visible to the writer.
        counted: list[int] = []
        reader = threading.Thread(target=lambda: counted.append(store.count("llm_calls", "run_id = 'r'")))
        reader.start()
        reader.join()
        assert counted == [70]


def test_a_row_that_cannot_be_written_fails_its_item_and_a_later_map_pays_once(tmp_path):
    with FakeOpenAIServer(scores_reply) as server, FullDiskStore(tmp_path) as store:
        client = ModelClient(
            fake_models(server.base_url, max_concurrency=4), store=store, run_id="r", retry=FAST_RETRY
        )
        inputs = [ScoringInput("Clock", f"Set alarm {i}") for i in range(6)]
        store.full = True
        outcomes = client.map(TASK_SCORING, inputs)
        assert [type(o.error) for o in outcomes] == [StoreError] * 6
        with pytest.raises(StoreError):
            client.run(TASK_SCORING, ScoringInput("Clock", "one more"))
        assert store.count("llm_calls") == 0
        store.full = False
        # Nothing was cached from the lost rows: they are asked again (once each) and recorded.
        server.reset_log()
        again = client.map(TASK_SCORING, inputs)
        assert all(o.ok and not o.info.cached for o in again)
        assert len(server.requests) == 6
        assert store.count("llm_calls") == 6
