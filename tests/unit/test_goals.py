"""Goals: the checker vocabulary's types, goal validation (the "executable" and "not already true"
rules), the ``goal`` role through litellm's real path (the fake server), and the offline generator's
goal-carrying tasks for every simulated app."""

from __future__ import annotations

import inspect
import json
import subprocess
import sys
from pathlib import Path

import pytest

from openmobile_core.config import ROLES, ModelsConfig
from openmobile_core.llm import ModelClient
from openmobile_core.llm.offline.generator import ComposerGenerator
from openmobile_core.llm.prompts.functionality_extraction import ExtractedFunctionality
from openmobile_core.llm.prompts.task_synthesis import (
    TASK_SYNTHESIS,
    SynthesisInput,
    SynthesisScreen,
    SynthesizedTask,
)
from openmobile_core.sim.apps import all_apps, user_packages
from openmobile_core.sim.checks import Check, available, entities, holds, vocabulary
from openmobile_core.sim.phone import Phone
from openmobile_core.store.records.tasks import Goal, GoalCheck
from openmobile_core.synthesis.goals import resolve_goal, validate_goal
from tests.fakes.llm import FAST_RETRY, fake_models
from tests.fakes.openai_server import FakeOpenAIServer

CONTACTS = "com.google.android.contacts"
CLOCK = "com.google.android.deskclock"
SETTINGS = "com.android.settings"
SEED = 5


# -- vocabulary ---------------------------------------------------------------------------------------
def test_every_checker_declares_typed_parameters_matching_its_predicate():
    for app in user_packages():
        specs = vocabulary(app)
        assert specs, app
        kinds = {k.kind for a in all_apps() if a.package == app for k in a.entity_kinds()}
        for spec in specs:
            params = list(inspect.signature(spec.fn).parameters.values())[1:]  # after the state
            assert [p.name for p in params] == [p.name for p in spec.params], (app, spec.name)
            assert [p.default is not inspect.Parameter.empty for p in params] == [
                p.optional for p in spec.params
            ]
            assert spec.doc and len(spec.doc.splitlines()) == 1
            if spec.entity is not None:
                assert spec.entity.kind in kinds and set(spec.entity.params) <= {p.name for p in spec.params}
            json.dumps(spec.to_dict())  # JSON-able for a prompt
        assert sorted(s.name for s in specs) == available()[app]


def test_argument_types_are_checked():
    (volume,) = [s for s in vocabulary(SETTINGS) if s.name == "volume_is"]
    assert volume.arg_problems(["ring", 3]) == []
    assert "one of ['ring', 'media', 'alarm']" in volume.arg_problems(["loud", 3])[0]
    assert "must be int" in volume.arg_problems(["ring", "3"])[0]
    assert "must be int" in volume.arg_problems(["ring", True])[0]  # a bool is not an int here
    assert "takes 2 arguments" in volume.arg_problems(["ring"])[0]
    (exists,) = [s for s in vocabulary(CONTACTS) if s.name == "contact_exists"]
    assert exists.arg_problems(["Ava Chen"]) == [] and exists.arg_problems(["Ava Chen", "555"]) == []
    (event,) = [s for s in vocabulary("com.simplemobiletools.calendar.pro") if s.name == "event_exists"]
    assert "must be date" in event.arg_problems(["Lunch", "15/10/2026"])[0]


def test_holds_reads_a_phone_or_a_state_and_matches_check():
    phone = Phone(seed=SEED)
    wifi = phone.app_state(SETTINGS).wifi
    assert holds(SETTINGS, "wifi_is", [wifi], phone) and holds(
        SETTINGS, "wifi_is", [wifi], phone.app_state(SETTINGS)
    )
    assert not holds(SETTINGS, "wifi_is", [not wifi], phone)
    assert Check(SETTINGS, "wifi_is", (wifi,))(phone)
    assert ("Work",) in entities(CONTACTS, phone)["label"]


def test_checkers_and_entity_exists_compare_names_alike():
    from openmobile_core.sim.checks import entity_exists

    tasks = "org.tasks"
    phone = Phone(seed=SEED)
    title = next(t.title for t in phone.app_state(tasks).tasks if " " in t.title)
    spaced = "  " + "   ".join(title.upper().split()) + " "
    assert entity_exists(tasks, "task", (spaced,), phone)
    assert holds(tasks, "task_exists", [spaced], phone) and not holds(tasks, "task_absent", [spaced], phone)


# -- validation ---------------------------------------------------------------------------------------
def _goal(app: str, *checks: tuple[str, tuple], answer: str | None = None) -> Goal:
    return Goal(tuple(GoalCheck(app, n, a) for n, a in checks), answer, "invalid")


def _a_contact() -> str:
    c = Phone(seed=SEED).app_state(CONTACTS).contacts[0]
    return f"{c.first} {c.last}".strip()


def test_a_well_formed_goal_is_valid():
    name = _a_contact()
    goal = validate_goal(_goal(CONTACTS, ("contact_absent", (name,))), app=CONTACTS, seed=SEED)
    assert goal.status == "valid" and goal.reason == ""


@pytest.mark.parametrize(
    ("checks", "reason"),
    [
        ((("contact_teleported", ("x",)),), "'contact_teleported' is not in the vocabulary"),
        ((("contact_starred_is", ("NAME", 1)),), "argument 'on' must be bool, got 1"),
        ((("contact_absent", ("Nobody Nowhere",)),), "no contact 'Nobody Nowhere' on the phone"),
        ((("contact_email_is", ("Nobody Nowhere", "n@example.com")),), "no contact 'Nobody Nowhere'"),
        ((("contact_exists", ("NAME",)),), "already holds on the untouched phone"),
    ],
    ids=["unknown-checker", "wrong-type", "missing-entity", "missing-entity-edit", "already-true"],
)
def test_invalid_goals_are_rejected_with_the_reason(checks, reason):
    name = _a_contact()
    checks = tuple((n, tuple(name if a == "NAME" else a for a in args)) for n, args in checks)
    goal = validate_goal(_goal(CONTACTS, *checks), app=CONTACTS, seed=SEED)
    assert goal.status == "invalid" and reason in goal.reason


def test_the_untouched_phone_is_built_once_per_seed_and_validation_leaves_it_untouched():
    from openmobile_core.synthesis.goals import initial_phone

    shared = initial_phone(SEED)
    assert initial_phone(SEED) is shared and initial_phone(SEED + 1) is not shared
    name = _a_contact()
    for checks in [(("contact_absent", (name,)),), (("contact_exists", (name,)),)]:
        validate_goal(_goal(CONTACTS, *checks), app=CONTACTS, seed=SEED)
    assert entities(CONTACTS, shared) == entities(CONTACTS, Phone(seed=SEED))


def test_an_entity_the_goal_creates_may_be_edited_in_the_same_goal():
    goal = _goal(
        CONTACTS,
        ("contact_exists", ("Nobody Nowhere", "(415) 555-0100")),
        ("contact_email_is", ("Nobody Nowhere", "n@example.com")),
    )
    assert validate_goal(goal, app=CONTACTS, seed=SEED).status == "valid"


def test_a_question_with_an_answer_needs_no_state_change_and_other_apps_are_unverifiable():
    assert validate_goal(_goal(CLOCK, answer="3"), app=CLOCK, seed=SEED).status == "valid"
    assert validate_goal(_goal(CLOCK), app=CLOCK, seed=SEED).status == "invalid"
    wrong_app = validate_goal(_goal(SETTINGS, ("wifi_is", (True,))), app=CLOCK, seed=SEED)
    assert wrong_app.status == "invalid" and "is for 'com.android.settings'" in wrong_app.reason
    real = validate_goal(_goal("com.whatsapp", ("x", ())), app="com.whatsapp", seed=None)
    assert real.status == "unverifiable"


# -- resolve_goal and the goal role ---------------------------------------------------------------------
def test_goal_role_is_configured_and_offline_says_unverifiable_honestly():
    assert "goal" in ROLES and ModelsConfig().goal.is_offline
    client = ModelClient(ModelsConfig())
    task = SynthesizedTask("", "Delete the contact 'Ava Chen' from my phone")
    goal, producer = resolve_goal(
        client, task, app=CONTACTS, app_label="Contacts", seed=SEED, verifiable=True
    )
    assert (
        goal.status == "unverifiable"
        and "offline backend does not read free-form instructions" in goal.reason
    )
    assert producer is not None and producer.is_offline and producer.prompt_id == "task_goal"
    off, none = resolve_goal(client, task, app=CONTACTS, app_label="Contacts", seed=SEED, verifiable=False)
    assert off.status == "unverifiable" and none is None


def test_a_task_that_carries_a_goal_is_validated_without_a_call():
    name = _a_contact()
    task = SynthesizedTask("", f"Delete {name}", Goal((GoalCheck(CONTACTS, "contact_absent", (name,)),)))
    client = ModelClient(ModelsConfig())
    goal, producer = resolve_goal(
        client, task, app=CONTACTS, app_label="Contacts", seed=SEED, verifiable=True
    )
    assert goal.status == "valid" and producer is None and client.stats.calls == 0


def _goal_client(server) -> ModelClient:
    return ModelClient(fake_models(server.base_url, roles=("goal",)), retry=FAST_RETRY)


def test_goal_role_checker_outside_the_vocabulary_is_rejected_with_the_reason_kept():
    reply = json.dumps({"checks": [{"name": "contact_teleported", "args": ["Ava Chen"]}]})
    with FakeOpenAIServer(lambda r: reply) as server:
        task = SynthesizedTask("", "Teleport Ava Chen to the moon")
        goal, producer = resolve_goal(
            _goal_client(server), task, app=CONTACTS, app_label="Contacts", seed=SEED, verifiable=True
        )
        request = server.requests[0].text()
    assert goal.status == "invalid" and "'contact_teleported' is not in the vocabulary" in goal.reason
    assert goal.checks == (GoalCheck(CONTACTS, "contact_teleported", ("Ava Chen",)),)
    assert producer is not None and producer.backend == "model" and producer.call_id is None
    assert "contact_starred_is" in request and _a_contact() in request  # vocabulary and entities sent


def test_goal_role_reply_with_named_arguments_and_unverifiable():
    name = _a_contact()
    replies = iter(
        [
            json.dumps({"checks": [{"name": "contact_starred_is", "args": {"on": True, "name": name}}]}),
            json.dumps({"unverifiable": True, "reason": "needs a phone call"}),
        ]
    )
    with FakeOpenAIServer(lambda r: next(replies)) as server:
        client = _goal_client(server)
        kw = dict(app=CONTACTS, app_label="Contacts", seed=SEED, verifiable=True)
        state = Phone(seed=SEED).app_state(CONTACTS)
        starred = next(c.starred for c in state.contacts if f"{c.first} {c.last}".strip() == name)
        star, _ = resolve_goal(client, SynthesizedTask("", f"Star {name}"), **kw)
        call, _ = resolve_goal(client, SynthesizedTask("", "Call my mother and ask how she is"), **kw)
    assert star.checks[0].args == (name, True)
    assert star.status == ("invalid" if starred else "valid")
    assert call.status == "unverifiable" and call.reason == "needs a phone call"


# -- the offline generator ----------------------------------------------------------------------------
def _screens(app: str) -> list[SynthesisScreen]:
    (a,) = [x for x in all_apps() if x.package == app]
    return [
        SynthesisScreen(
            b"", tuple(ExtractedFunctionality(f.type, f.label, f.description) for f in s.functionalities)
        )
        for s in a.screens.values()
    ]


def _inputs(app: str, i: int, seed: int) -> SynthesisInput:
    screens = _screens(app)
    cur = screens[i % len(screens)]
    succ = tuple(screens[(i + k) % len(screens)] for k in (1, 2, 3))
    related = tuple(e.description for s in screens[:6] for e in s.elements)[:30]
    return SynthesisInput(app, cur, (screens[(i - 1) % len(screens)],), succ, related, app=app, seed=seed)


@pytest.mark.parametrize("app", user_packages())
def test_offline_generator_goals_are_valid_for_every_app(app):
    client = ModelClient(ModelsConfig())
    intents: set[str] = set()
    for i in range(8):
        seed = 100 + i % 3
        tasks = client.run(TASK_SYNTHESIS, _inputs(app, i, seed))
        assert 1 <= len(tasks) <= 3 and len({t.task for t in tasks}) == len(tasks)
        for t in tasks:
            assert t.goal is not None
            goal = validate_goal(t.goal, app=app, seed=seed)
            assert goal.status == "valid", (t.task, goal.reason)
            intents.add(t.reasoning.split(":")[0])
    assert len(intents) >= 5, intents  # spread over the app's functionalities, not a fixed few
    assert client.producer(TASK_SYNTHESIS).model == "offline:composer"


def test_offline_generator_is_seeded_by_its_input_and_follows_the_context():
    gen = ComposerGenerator()
    a = gen.run(_inputs(CLOCK, 0, 1))
    assert gen.run(_inputs(CLOCK, 0, 1)) == a
    runs = {tuple(t.task for t in gen.run(_inputs(CLOCK, i, 1))) for i in range(6)}
    assert len(runs) > 3
    timer_screen = SynthesisScreen(
        b"", (ExtractedFunctionality("functionality", "Start", "Start the countdown timer"),)
    )
    picked = [
        gen.run(SynthesisInput("Clock", timer_screen, app=CLOCK, seed=s, max_tasks=1))[0] for s in range(12)
    ]
    assert sum("timer" in t.reasoning for t in picked) >= 3  # the focal screen's words weigh most


def test_offline_generator_on_a_real_app_composes_unverifiable_instructions():
    screen = SynthesisScreen(
        b"",
        (
            ExtractedFunctionality("functionality", "New chat", "Starts a conversation with a contact"),
            ExtractedFunctionality("functionality", "Starred messages", "Opens the starred messages"),
            ExtractedFunctionality("data", "Family group", "A group chat"),
        ),
    )
    tasks = ComposerGenerator().run(SynthesisInput("WhatsApp", screen, app="com.whatsapp", seed=3))
    assert tasks and all(t.goal is not None and t.goal.status == "unverifiable" for t in tasks)
    assert all("WhatsApp" in t.task and ("New chat" in t.task or "Starred messages" in t.task) for t in tasks)


def test_no_synthesis_code_reads_the_benchmark_instructions():
    # Only the analyses (overlap, coverage, removal) read the benchmark, to measure against it; no
    # other core module names its file or the analysis package's reader of it.
    root = Path(__file__).resolve().parents[2] / "openmobile_core"
    names = ("androidworld_test_instructions", "default_benchmark_path", "benchmark_instructions")
    offenders = [
        p
        for p in root.rglob("*.py")
        if p.relative_to(root).parts[0] != "analysis" and any(n in p.read_text() for n in names)
    ]
    assert offenders == []


def test_goals_and_the_offline_backend_never_load_the_simulator_for_a_real_device():
    code = """
import json, sys
from openmobile_core.config import ModelsConfig
from openmobile_core.llm import ModelClient
from openmobile_core.llm.offline.generator import ComposerGenerator
from openmobile_core.llm.prompts.functionality_extraction import ExtractedFunctionality as F
from openmobile_core.llm.prompts.task_synthesis import SynthesisInput, SynthesisScreen, SynthesizedTask
from openmobile_core.synthesis.goals import resolve_goal
screen = SynthesisScreen(b"", (F("functionality", "New chat", "Starts a chat"), F("functionality", "Archive", "x")))
tasks = ComposerGenerator().run(SynthesisInput("Mail", screen, app="com.example.mail", seed=1))
goal, _ = resolve_goal(ModelClient(ModelsConfig()), tasks[0], app="com.example.mail", app_label="Mail",
                       seed=1, verifiable=False)
print(json.dumps([goal.status, [m for m in sys.modules if m.startswith("openmobile_core.sim")]]))
"""
    root = Path(__file__).resolve().parents[2]
    out = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True, text=True, check=True)
    assert json.loads(out.stdout.strip().splitlines()[-1]) == ["unverifiable", []]


def test_each_app_has_eight_or_more_intents_that_are_not_near_duplicates():
    """One instruction per recipe on one phone; greedy dedup at the filter's cosine 0.8 (the default
    all-MiniLM-L6-v2 embedder) keeps at least 8 per app."""
    import random

    from openmobile_core.llm.offline.recipes import MODULES, RecipeCtx, recipes_for
    from openmobile_core.memory.embed import make_embedder

    embedder = make_embedder()
    phone = Phone(seed=3)
    for app in MODULES:
        ctx = RecipeCtx(app, app, phone.app_state(app), phone.now().date(), random.Random(1))
        texts = [d.task for r in recipes_for(app) if (d := r.compose(ctx)) is not None]
        vectors = embedder.embed(texts)
        kept: list[int] = []
        for i in range(len(texts)):
            if all(float(vectors[i] @ vectors[j]) < 0.8 for j in kept):
                kept.append(i)
        assert len(kept) >= 8, (app, texts)
