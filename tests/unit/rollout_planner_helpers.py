"""Shared by the offline planner and offline policy tests: recipe tasks as episode tasks, a fresh
simulated device at the home screen, and a bare episode loop over ``ui.actuation.perform``."""

from __future__ import annotations

import random

from openmobile_core.device.sim import SimDevice
from openmobile_core.llm.offline.recipes import RecipeCtx, goal_of, recipes_for
from openmobile_core.rollout.policy import EpisodeTask, Observation, Policy, StepView
from openmobile_core.sim.checks import holds
from openmobile_core.sim.phone import Phone
from openmobile_core.ui.actions import Action
from openmobile_core.ui.actuation import perform


def recipe_task(app: str, intent: str, seed: int) -> EpisodeTask | None:
    """The offline generator's task for ``intent`` on the phone of ``seed`` (None: it composes none)."""
    recipe = next(r for r in recipes_for(app) if r.intent == intent)
    phone = Phone(seed=seed)
    label = phone.apps[app].label
    draft = recipe.compose(
        RecipeCtx(app, label, phone.app_state(app), phone.now().date(), random.Random(seed))
    )
    if draft is None:
        return None
    return EpisodeTask(f"{intent}:{seed}", app, label, draft.task, goal_of(app, draft), seed)


def fresh_device(task: EpisodeTask) -> SimDevice:
    """A simulated device holding the task's initial phone, at the home screen (as an episode starts)."""
    device = SimDevice(serial=f"sim-{task.task_id}", seed=task.seed or 0)
    device.reset_app(task.app, task.seed)
    device.press_key("home")
    return device


def observe(device: SimDevice, index: int) -> Observation:
    # The offline policies read the hierarchy only; no screenshot is rendered here.
    return Observation(
        index, b"", "", device.hierarchy(), device.screen_size(), device.phone.foreground_package()
    )


def goal_holds(task: EpisodeTask, device: SimDevice) -> bool:
    return all(holds(c.app, c.name, c.args, device.phone) for c in task.goal.checks)


def play(task: EpisodeTask, device: SimDevice, policy: Policy, max_steps: int = 30) -> list[Action]:
    """Let ``policy`` act until it terminates or answers (or ``max_steps``): the actions taken."""
    actions: list[Action] = []
    history: list[str] = []
    previous = None
    for index in range(max_steps):
        obs = observe(device, index)
        proposal = policy.propose(StepView(task, obs, tuple(history), previous))
        actions.append(proposal.action)
        if proposal.action.type in ("terminate", "answer"):
            break
        perform(device, proposal.action)
        history.append(proposal.summary)
        previous = obs
    return actions
