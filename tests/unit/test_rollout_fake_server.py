"""Error-intervention switching with every seat a model on the fake OpenAI server (through litellm):
the monitor is asked with exactly the last two screenshots and the history, an intervention hands the
monitor's reason to the expert, there are at most 2 interventions with ≥ 3 expert steps after each,
and after the last one the expert keeps control. The agent's claim of success is verified by the
goal checks, not believed."""

from __future__ import annotations

import base64
import json
import re

import pytest

from openmobile_core.config import ModelConfig, ModelsConfig, RolloutConfig
from openmobile_core.device.sim import SimDevice
from openmobile_core.llm.client import ModelClient
from openmobile_core.llm.prompts.mobile_use_step import assistant_text
from openmobile_core.rollout.stage import rollout_tasks
from openmobile_core.store import Store
from openmobile_core.store.rollout import TrajectoryRepo
from openmobile_core.ui.actions import Action
from tests.fakes.llm import FAST_RETRY
from tests.fakes.openai_server import FakeOpenAIServer, RecordedRequest
from tests.unit.test_rollout_stage import RUN, plant_tasks

pytestmark = pytest.mark.network

APP = "com.google.android.contacts"
LEARNER_SUMMARY = "Go back to the home screen"
REASON = "The agent pressed Home and left the Contacts app instead of opening the form."
EXPERT_TERMINATES_AT = 7  # the expert's 7th call ends the episode (claiming success)


class Script:
    """Answers by seat: the request's model name says which role is asking."""

    def __init__(self) -> None:
        self.expert_calls = 0
        self.monitor_requests: list[RecordedRequest] = []
        self.expert_requests: list[RecordedRequest] = []

    def __call__(self, request: RecordedRequest) -> str:
        model = request.body["model"]
        if model == "learner-model":
            return assistant_text("I will go home.", LEARNER_SUMMARY, Action.system_button("Home"))
        if model == "monitor-model":
            self.monitor_requests.append(request)
            last = re.findall(r"Step \d+: (.*)", request.text())[-1]
            deviated = LEARNER_SUMMARY in last
            return json.dumps(
                {"deviated": deviated, "reason": REASON if deviated else "fine", "summary": "s"}
            )
        self.expert_requests.append(request)
        self.expert_calls += 1
        if self.expert_calls >= EXPERT_TERMINATES_AT:
            return assistant_text("The task is done.", "Finish", Action.terminate("success"))
        return assistant_text(
            "Let the screen settle.", f"Wait {self.expert_calls}", Action.wait(self.expert_calls)
        )


def _models(base_url: str) -> ModelsConfig:
    def seat(name: str) -> ModelConfig:
        return ModelConfig(model=f"openai/{name}", api_base=base_url, timeout=5.0, max_retries=2, reasks=1)

    return ModelsConfig(
        expert=seat("expert-model"), learner=seat("learner-model"), monitor=seat("monitor-model")
    )


def test_error_intervention_with_model_seats_follows_the_papers_protocol(tmp_path):
    script = Script()
    config = RolloutConfig(strategy="error_intervention", rewrite_reasoning=False)
    with FakeOpenAIServer(script) as server, Store(tmp_path / "data") as store:
        (task_id,) = plant_tasks(store, 1, apps=(APP,))[APP]
        client = ModelClient(_models(server.base_url), store=store, run_id=RUN, retry=FAST_RETRY)
        result = rollout_tasks(
            store, client, SimDevice(seed=3), run_id=RUN, app=APP, app_label="Contacts",
            task_ids=[task_id], config=config, stable_timeout=2.0,
        )  # fmt: skip
        repo = TrajectoryRepo(store)
        (traj,) = repo.trajectories(RUN)
        steps = repo.steps(traj.id)
        stored = all(store.blobs.exists(s.screenshot_sha) for s in steps)

    actors = [s.actor for s in steps]
    # learner, 3 expert steps (intervention 1), learner, then the expert to the end (intervention 2)
    assert actors == ["learner", "expert", "expert", "expert", "learner"] + ["expert"] * 4, actors
    assert [s.index for s in steps if s.intervention] == [1, 5]
    assert traj.interventions == result.interventions == 2
    assert traj.steps == len(steps) and steps[-1].action == Action.terminate("success")
    # Every monitor verdict sits on the step it preceded: before each learner step after the first.
    assert [s.index for s in steps if s.monitor is not None] == [1, 4, 5]
    assert [s.monitor.deviated for s in steps if s.monitor is not None] == [True, False, True]

    for request, step in zip(
        script.monitor_requests, [s for s in steps if s.monitor is not None], strict=True
    ):
        images = [base64.b64decode(u.split(",", 1)[1]) for u in request.images()]
        assert len(images) == 2, "the monitor sees exactly the last two screenshots"
        for i, earlier in enumerate(steps[: step.index]):
            assert f"Step {i + 1}: {earlier.summary}" in request.text()
    # The takeovers carry the monitor's analysis to the expert, later expert steps do not.
    takeover = [r for r in script.expert_requests if REASON in r.text()]
    assert len(takeover) == 2 and REASON in script.expert_requests[0].text()
    assert REASON not in script.expert_requests[1].text()
    # The expert claimed success; the goal checks say the contact was never created.
    assert traj.agent_claimed_success is True and traj.verified_success is False
    assert traj.success_source == "checks" and traj.success is False
    assert stored, "every step's screenshot is in the blob store"
