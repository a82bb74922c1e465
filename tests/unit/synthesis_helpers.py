"""A small explored + memory-built run of the simulated phone for the synthesis tests, and fakes."""

from __future__ import annotations

import hashlib
import json
import re
import shutil
from pathlib import Path

from openmobile_core.config import ExploreConfig, MemoryConfig, ModelsConfig, SynthesisConfig
from openmobile_core.device.sim import SimDevice
from openmobile_core.explore.shard import explore_app
from openmobile_core.explore.text import RoleTextSource
from openmobile_core.llm import ModelClient
from openmobile_core.llm.offline.text_input import HintTextInput
from openmobile_core.llm.prompts.task_synthesis import SynthesizedTask
from openmobile_core.memory.embed import make_embedder
from openmobile_core.memory.stage import build_app_memory
from openmobile_core.store import Store
from openmobile_core.store.records.tasks import Goal, GoalCheck
from openmobile_core.synthesis.stage import synthesize_app
from tests.fakes.llm import FAST_RETRY
from tests.fakes.openai_server import RecordedRequest

RUN = "s1"
CONTACTS = "com.google.android.contacts"
CLOCK = "com.google.android.deskclock"
LABELS = {CONTACTS: "Contacts", CLOCK: "Clock"}
TEXT = RoleTextSource(lambda req: HintTextInput().run(req).text)


def build_run(data_dir: Path, apps=(CONTACTS, CLOCK), sessions: int = 4, steps: int = 10) -> None:
    """Explore ``apps`` on a simulated phone and build their memory with the offline annotator."""
    with Store(data_dir) as store:
        device = SimDevice("sim-0", seed=3)
        client = ModelClient(ModelsConfig(), store=store, run_id=RUN)
        for app in apps:
            explore_app(
                store, device, run_id=RUN, app=app, session_indices=range(sessions), run_seed=7,
                cfg=ExploreConfig(steps=steps), text=TEXT,
            )  # fmt: skip
            build_app_memory(
                store, client, make_embedder(), run_id=RUN, app=app, config=MemoryConfig(), app_labels=LABELS
            )


def copy_run(source: Path, target: Path) -> Path:
    shutil.copytree(source, target)
    return target


def double_goal(client, task: SynthesizedTask, *, app, app_label, seed, verifiable):
    """Test double of ``synthesis.goals.resolve_goal``: a valid one-check goal unless the
    instruction says 'broken' (an invalid goal); unverifiable off the simulated phone."""
    if not verifiable:
        return Goal(status="unverifiable", reason="real device"), None
    if "broken" in task.task:
        return Goal((GoalCheck(app, "no_such_checker"),), status="invalid", reason="unknown checker"), None
    return Goal((GoalCheck(app, "exists", (task.task[:20],)),), status="valid"), None


def tasks_reply(request: RecordedRequest) -> str:
    """Two concrete, distinct tasks per request (words chosen from the request's hash, so requests
    for different screens get tasks that do not deduplicate into one)."""
    digest = hashlib.sha256(request.text().encode() + "".join(request.images()).encode()).hexdigest()
    app = re.search(r"\*\*App\*\*: (.*)", request.text()) or re.search(r"^App: (.*)$", request.text(), re.M)
    name = app.group(1) if app else "the app"
    words = ["Gym", "Dentist", "Piano", "Budget", "Garden", "Flight", "Yoga", "Chess", "Laundry", "Taxes"]
    a, b = words[int(digest[:2], 16) % 10], words[int(digest[2:4], 16) % 10]
    h = int(digest[4:6], 16) % 12 + 1
    if '"low_level"' in request.text():  # the reverse baseline's prompt: one object
        return json.dumps(
            {"low_level": "Tap the highlighted control", "reasoning": "widen it",
             "task": f"In {name}, add an entry titled '{a} {digest[:4]}' for {h}:30 and share it with 'Ann Lee'"}
        )  # fmt: skip
    return json.dumps(
        [
            {"reasoning": "combine the form and the list", "task": f"In {name}, create an entry titled '{a} {digest[:4]}' at {h}:15 and mark it as a favourite"},
            {"reasoning": "question", "task": f"In {name}, how many entries mention '{b} {digest[4:8]}'? Answer with a single number."},
        ]
    )  # fmt: skip


def model_client(store: Store, base_url: str, roles=("generator",), **overrides) -> ModelClient:
    from tests.fakes.llm import fake_models

    return ModelClient(
        fake_models(base_url, roles=roles, model="openai/fake-vlm", **overrides),
        store=store,
        run_id=RUN,
        retry=FAST_RETRY,
    )


def synthesize(store: Store, client: ModelClient, app: str = CONTACTS, **kwargs):
    config = kwargs.pop("config", SynthesisConfig())
    return synthesize_app(
        store,
        client.bind(run_id=RUN, shard_id=f"synthesize:{app}"),
        make_embedder(),
        kwargs.pop("resolve_goal", double_goal),
        run_id=RUN,
        app=app,
        app_label=LABELS[app],
        strategy=kwargs.pop("strategy", "memory"),
        config=config,
        memory=MemoryConfig(),
        run_seed=7,
        budget=kwargs.pop("budget", config.max_screens_per_app),
        verifiable=kwargs.pop("verifiable", True),
        **kwargs,
    )
