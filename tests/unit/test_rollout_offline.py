"""The offline rollout policies: the planner expert reaches the goal and labels itself, the noisy learner
at ε = 0 is the expert action for action and errs when ε > 0, both replay identically from a seed,
and the progress monitor flags the step whose action moved the phone away from the goal."""

from __future__ import annotations

import pytest

from openmobile_core.rollout.offline import (
    EXPERT_PRODUCER,
    LEARNER_PRODUCER,
    MONITOR_PRODUCER,
    OfflineExpert,
    OfflineLearner,
    OfflineMonitor,
)
from openmobile_core.rollout.planner import GoalOracle
from openmobile_core.rollout.policy import MonitorView, StepView
from openmobile_core.store.records.producer import Producer
from openmobile_core.store.records.tasks import Goal, GoalCheck
from openmobile_core.ui.actions import Action, parse_tool_call
from openmobile_core.ui.actuation import perform
from openmobile_core.ui.hierarchy import parse_hierarchy
from tests.unit.rollout_planner_helpers import fresh_device, goal_holds, observe, play, recipe_task

BUDGET = 4000
SETTINGS = "com.android.settings"
CONTACTS = "com.google.android.contacts"


@pytest.fixture(scope="module")
def power_task():
    return recipe_task(SETTINGS, "settings.power", 0)


def test_the_expert_reaches_the_goal_and_says_who_it_is(power_task):
    device = fresh_device(power_task)
    expert = OfflineExpert(GoalOracle(power_task, budget=BUDGET), device, rng_seed=1, error_rate=0.0)
    view = StepView(power_task, observe(device, 0), ())
    first = expert.propose(view)
    assert (expert.actor, expert.model) == ("expert", "offline:planner")
    assert first.producer == EXPERT_PRODUCER == Producer("offline", "offline:planner", "mobile_use_step", "1")
    assert parse_tool_call(first.raw_response) == first.action
    assert first.raw_response.startswith(f'Thought: {first.thought}\nAction: "{first.summary}"\n')
    assert power_task.instruction.rstrip(".") in first.thought
    actions = play(power_task, device, expert)
    assert actions[0] == first.action
    assert actions[-1] == Action.terminate("success")
    assert goal_holds(power_task, device)


def test_the_learner_at_zero_error_is_the_expert_at_zero_error_action_for_action(power_task):
    oracle = GoalOracle(power_task, budget=BUDGET)
    device = fresh_device(power_task)
    expert = play(power_task, device, OfflineExpert(oracle, device, rng_seed=3, error_rate=0.0))
    device = fresh_device(power_task)
    learner = play(power_task, device, OfflineLearner(oracle, device, rng_seed=3, error_rate=0.0))
    assert learner == expert
    assert goal_holds(power_task, device)


def test_a_seeded_noisy_learner_replays_the_same_actions_and_errs(power_task):
    oracle = GoalOracle(power_task, budget=BUDGET)

    def run(seed: int) -> list[Action]:
        device = fresh_device(power_task)
        return play(power_task, device, OfflineLearner(oracle, device, rng_seed=seed, error_rate=0.5), 12)

    clean_device = fresh_device(power_task)
    clean = play(power_task, clean_device, OfflineLearner(oracle, clean_device, rng_seed=0, error_rate=0.0))
    first, again, other = run(11), run(11), run(12)
    assert first == again
    assert first != other or first != clean
    assert first != clean  # at ε = 0.5 over a dozen steps some action is not the plan's


def test_the_learner_proposes_each_kind_of_mistake(power_task):
    oracle = GoalOracle(power_task, budget=BUDGET)
    device = fresh_device(power_task)
    perform(device, oracle.next_action(device).action)  # Settings open: many elements on screen
    planned = oracle.next_action(device).action
    learner = OfflineLearner(oracle, device, rng_seed=0, error_rate=1.0)
    kinds = set()
    for index in range(60):
        proposal = learner.propose(StepView(power_task, observe(device, index), ()))
        assert proposal.action != planned
        assert proposal.producer == LEARNER_PRODUCER
        kinds.add("terminate" if proposal.action.type == "terminate" else proposal.summary.split(" ")[0])
    assert {"Click", "Back", "terminate"} <= kinds


def test_the_monitor_flags_the_action_that_moved_away_from_the_goal():
    task = recipe_task(CONTACTS, "contacts.delete", 0)
    oracle = GoalOracle(task, budget=BUDGET)
    device = fresh_device(task)
    monitor = OfflineMonitor()
    distances = [oracle.distance(device)]
    history: list[str] = []
    previous = observe(device, 0)
    step = oracle.next_action(device)
    perform(device, step.action)
    history.append(step.summary)
    distances.append(oracle.distance(device))
    current = observe(device, 1)
    good = monitor.check(MonitorView(task, tuple(history), current, previous, tuple(distances)))
    assert not good.record.deviated and good.record.producer == MONITOR_PRODUCER
    # A wrong turn: open the list's first contact that is not the one to delete.
    target = task.goal.checks[0].args[0]
    elements = parse_hierarchy(device.hierarchy())
    row = next(
        e
        for e in elements
        if e.resource_id.endswith("contact_row")
        and not any(t.text == target and e.bounds.contains(*t.bounds.center) for t in elements)
    )
    perform(device, Action.from_pixels("click", device.screen_size(), xy=row.bounds.center))
    history.append("Click 'contact row'")
    distances.append(oracle.distance(device))
    bad = monitor.check(MonitorView(task, tuple(history), observe(device, 2), current, tuple(distances)))
    assert distances[-1] > distances[-2]
    assert bad.record.deviated
    assert (
        "Click 'contact row'" in bad.record.reason
        and f"{distances[-2]} → {distances[-1]}" in bad.record.reason
    )
    assert f"about {distances[-1]} steps remain" in bad.record.summary


def test_the_monitor_counts_losing_the_plan_as_a_deviation_and_too_little_history_as_none():
    task = recipe_task(CONTACTS, "contacts.delete", 0)
    obs = observe(fresh_device(task), 0)
    lost = OfflineMonitor().check(MonitorView(task, ("Back",), obs, obs, (4, None)))
    assert lost.record.deviated and "no plan" in lost.record.reason
    early = OfflineMonitor().check(MonitorView(task, (), obs, obs, (4,)))
    assert not early.record.deviated
    steady = OfflineMonitor().check(MonitorView(task, ("Back",), obs, obs, (4, 4)))
    assert not steady.record.deviated


def test_with_no_plan_the_expert_gives_up():
    base = recipe_task(CONTACTS, "contacts.delete", 0)
    goal = Goal(
        (GoalCheck(CONTACTS, "contact_phone_is", ("Nobody Atall", "(000) 555-0000")),), status="valid"
    )
    task = type(base)("nope", CONTACTS, base.app_label, "Give Nobody Atall a number.", goal, 0)
    device = fresh_device(task)
    expert = OfflineExpert(GoalOracle(task, budget=40), device, rng_seed=0)
    proposal = expert.propose(StepView(task, observe(device, 0), ()))
    assert proposal.action == Action.terminate("failure")
