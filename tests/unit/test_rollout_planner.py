"""The offline planner: its plans, executed through the one actuation path on a fresh simulated device,
make the goal hold; its distance is positive on the untouched phone, grows after a wrong action and is
answered from the cache (one search per task, however many episodes replay it); and it solves a
measured share of the offline generator's tasks."""

from __future__ import annotations

import time

import pytest

from openmobile_core.llm.offline.recipes import recipes_for
from openmobile_core.rollout import planner
from openmobile_core.rollout.goal_values import GoalSpec
from openmobile_core.rollout.planner import GoalOracle
from openmobile_core.rollout.search import shows
from openmobile_core.store.records.tasks import Goal, GoalCheck
from openmobile_core.ui.actions import Action
from openmobile_core.ui.actuation import perform
from openmobile_core.ui.hierarchy import parse_hierarchy
from tests.unit.rollout_planner_helpers import fresh_device, goal_holds, recipe_task

BUDGET = 4000
CONTACTS = "com.google.android.contacts"
SETTINGS = "com.android.settings"


def _execute(oracle: GoalOracle, device, max_steps: int = 30) -> list[str]:
    """Follow the oracle's next steps on ``device`` until it terminates or answers: the summaries."""
    summaries = []
    for _ in range(max_steps):
        step = oracle.next_action(device)
        assert step is not None, f"no plan after {summaries}"
        summaries.append(step.summary)
        if step.action.type in ("terminate", "answer"):
            return summaries
        perform(device, step.action)
    raise AssertionError(f"no end within {max_steps} steps: {summaries}")


@pytest.mark.parametrize(
    ("app", "intent", "seed"),
    [
        (CONTACTS, "contacts.delete", 0),
        (CONTACTS, "contacts.create", 7),
        (SETTINGS, "settings.pair_bluetooth", 0),
        (SETTINGS, "settings.display", 7),
        ("org.tasks", "tasks.complete", 0),
    ],
)
def test_the_plan_executed_on_a_fresh_device_makes_every_check_hold(app, intent, seed):
    task = recipe_task(app, intent, seed)
    oracle = GoalOracle(task, budget=BUDGET)
    device = fresh_device(task)
    assert not goal_holds(task, device)
    start = oracle.distance(device)
    assert start is not None and start > 0
    summaries = _execute(oracle, device)
    assert summaries[-1] == "Task complete"
    assert goal_holds(task, device), summaries
    assert oracle.distance(device) == 0
    # Steps taken (the terminate is not a step) never exceed the distance first promised.
    assert len(summaries) - 1 <= start


def test_an_answer_task_ends_with_the_expected_answer_while_the_screen_shows_it():
    task = recipe_task(CONTACTS, "contacts.ask_phone", 0)
    oracle = GoalOracle(task, budget=BUDGET)
    device = fresh_device(task)
    assert oracle.distance(device) > 1
    summaries = _execute(oracle, device)
    step = oracle.next_action(device)
    assert step.action == Action.answer(task.goal.answer)
    assert summaries[-1] == f"Answer '{task.goal.answer}'"
    assert shows(tuple(parse_hierarchy(device.hierarchy())), task.goal.answer)
    assert oracle.distance(device) == 1  # the answer is still to be given


def test_a_wrong_action_raises_the_distance_and_back_undoes_it_cheaply():
    task = recipe_task(CONTACTS, "contacts.delete", 0)
    oracle = GoalOracle(task, budget=BUDGET)
    device = fresh_device(task)
    perform(device, oracle.next_action(device).action)  # open Contacts
    before = oracle.distance(device)
    # Open another contact than the one to delete: its row on the list.
    target = task.goal.checks[0].args[0]
    rows = [e for e in parse_hierarchy(device.hierarchy()) if e.resource_id.endswith("contact_row")]
    texts = {
        e.bounds.center: " ".join(
            t.text for t in parse_hierarchy(device.hierarchy()) if t.text and _inside(t, e)
        )
        for e in rows
    }
    other = next(xy for xy, text in texts.items() if target not in text)
    perform(device, Action.from_pixels("click", device.screen_size(), xy=other))
    nodes = oracle.nodes
    after = oracle.distance(device)
    assert after is not None and after > before
    # Found by a short search back onto the cached plan, not a new plan from scratch.
    assert oracle.nodes - nodes <= planner.REACH_BUDGET
    assert oracle.next_action(device).summary == "Back" or after == before + 1


def _inside(inner, outer) -> bool:
    a, b = inner.bounds, outer.bounds
    return a.left >= b.left and a.right <= b.right and a.top >= b.top and a.bottom <= b.bottom


def test_a_second_episode_of_the_same_task_pays_no_search():
    task = recipe_task(SETTINGS, "settings.power", 0)
    planner.clear_cache()
    first = GoalOracle(task, budget=BUDGET)
    _execute(first, fresh_device(task))
    spent = first.nodes
    assert spent > 0
    # Another strategy's oracle of the same task, on another fresh device: every state is a cache hit.
    second = GoalOracle(task, budget=BUDGET)
    device = fresh_device(task)
    started = time.perf_counter()
    summaries = _execute(second, device)
    per_step = (time.perf_counter() - started) / len(summaries)
    assert second.nodes == spent
    assert goal_holds(task, device)
    print(f"oracle cost per step on cache hits: {per_step * 1000:.1f} ms")


def test_an_unreachable_goal_gives_no_plan_and_no_distance():
    # A contact that does not exist cannot get a phone number (editing needs the contact).
    goal = Goal(
        (GoalCheck(CONTACTS, "contact_phone_is", ("Nobody Atall", "(000) 555-0000")),), status="valid"
    )
    base = recipe_task(CONTACTS, "contacts.delete", 0)
    task = type(base)("nope", CONTACTS, base.app_label, "Give Nobody Atall a number.", goal, 0)
    oracle = GoalOracle(task, budget=60)
    device = fresh_device(task)
    assert oracle.distance(device) is None
    assert oracle.next_action(device) is None


def test_a_goal_with_nothing_to_plan_toward_is_refused():
    base = recipe_task(CONTACTS, "contacts.delete", 0)
    task = type(base)("empty", CONTACTS, base.app_label, "Do something.", Goal(), 0)
    with pytest.raises(ValueError, match="no goal checks"):
        GoalOracle(task, budget=BUDGET)


def test_goal_values_are_typed_in_the_forms_they_fit():
    task = recipe_task(CONTACTS, "contacts.create", 0)
    spec = GoalSpec.of(task.app, task.app_label, task.goal, task.instruction)
    name = task.goal.checks[0].args[0]
    first, last = name.split(" ", 1)
    tags = {t.text: t.tags for t in spec.typed}
    assert "first" in tags[first] and "last" in tags[last] and "phone" in tags[task.goal.checks[0].args[1]]


def test_device_support_is_the_simulated_phone_only():
    task = recipe_task(CONTACTS, "contacts.delete", 0)
    assert GoalOracle.supports(fresh_device(task))
    assert not GoalOracle.supports(object())


# Solved tasks out of the app's recipe tasks for one seed (every intent), as measured with the default
# budget (106 of 154 in all); the test allows one task less.
MEASURED: dict[tuple[str, int], tuple[int, int]] = {
    ("com.android.settings", 0): (8, 10),
    ("com.android.settings", 7): (8, 10),
    ("com.google.android.deskclock", 0): (8, 12),
    ("com.google.android.deskclock", 7): (10, 12),
    ("com.google.android.contacts", 0): (7, 9),
    ("com.google.android.contacts", 7): (7, 9),
    ("com.simplemobiletools.calendar.pro", 0): (4, 9),
    ("com.simplemobiletools.calendar.pro", 7): (4, 9),
    ("org.tasks", 0): (5, 10),
    ("org.tasks", 7): (4, 10),
    ("net.gsantner.markor", 0): (5, 9),
    ("net.gsantner.markor", 7): (6, 9),
    ("com.arduia.expense", 0): (7, 9),
    ("com.arduia.expense", 7): (8, 9),
    ("com.simplemobiletools.smsmessenger", 0): (7, 10),
    ("com.simplemobiletools.smsmessenger", 7): (8, 10),
}


# The cases `make test` runs; the other 14 (minutes each, mostly spent on tasks with no plan) run
# with `pytest --exhaustive`.
DEFAULT_CASES = {("com.android.settings", 0), ("com.google.android.contacts", 7)}


@pytest.mark.slow
@pytest.mark.parametrize(
    ("app", "seed"),
    [
        pytest.param(*case, marks=() if case in DEFAULT_CASES else pytest.mark.exhaustive)
        for case in sorted(MEASURED)
    ],
)
def test_the_planner_solves_a_measured_share_of_the_offline_recipe_tasks(app, seed):
    """Every intent of the app for one seed (0 and 7 each a case): the plan executed on a fresh device
    must make the checks hold (and, for a question, end on the expected answer)."""
    results = []
    for recipe in recipes_for(app):
        task = recipe_task(app, recipe.intent, seed)
        if task is None:
            continue
        ok = _solved(task)
        results.append(ok)
        print(f"  {'solved' if ok else 'unsolved':8} {recipe.intent} seed {seed}")
    solved, total = sum(results), len(results)
    print(f"{app} seed {seed}: solved {solved}/{total} = {solved / total:.0%}")
    floor, measured_total = MEASURED[(app, seed)]
    assert total == measured_total
    assert solved >= floor - 1


def _solved(task) -> bool:
    oracle = GoalOracle(task, budget=BUDGET)
    device = fresh_device(task)
    for _ in range(40):
        step = oracle.next_action(device)
        if step is None:
            return False
        if step.action.type == "answer":
            return step.action.text == task.goal.answer and goal_holds(task, device)
        if step.action.type == "terminate":
            return step.action.status == "success" and goal_holds(task, device)
        perform(device, step.action)
    return False


def test_from_another_app_the_plan_first_leaves_it():
    task = recipe_task(SETTINGS, "settings.pair_bluetooth", 0)
    oracle = GoalOracle(task, budget=BUDGET)
    device = fresh_device(task)
    device.launch_app(CONTACTS)  # a learner's stray tap on another app's icon
    assert oracle.next_action(device).summary in ("Back", "Home")
    _execute(oracle, device)
    assert goal_holds(task, device)
