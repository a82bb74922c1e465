"""Accepted tasks composed by the offline recipes, as the synthesis stage would write them: a rollout's
input without running explore, memory and synthesis first."""

from __future__ import annotations

import random
from collections.abc import Callable

from openmobile_core.llm.offline.recipes import RecipeCtx, goal_of, recipes_for
from openmobile_core.sim.apps import all_apps
from openmobile_core.sim.phone import Phone
from openmobile_core.store.records.producer import Producer
from openmobile_core.store.records.tasks import TaskRecord
from openmobile_core.store.tasks import TaskRepo, task_id
from openmobile_core.synthesis.goals import validate_goal

PLANTER = Producer("offline", "offline:recipes", "task_synthesis", "1")


def plant(
    repo: TaskRepo, run: str, app: str, count: int, seed_of: Callable[[int], int] = lambda i: i % 3
) -> list[str]:
    """Write up to ``count`` accepted tasks of ``app`` (one recipe each, the recipe's index ``i`` giving
    its phone seed ``seed_of(i)``; goals validated on that initial phone); their ids, in order."""
    label = {a.package: a.label for a in all_apps()}[app]
    source = f"planted-{app}"
    tasks: list[TaskRecord] = []
    for i, recipe in enumerate(recipes_for(app)):
        if len(tasks) == count:
            break
        seed = seed_of(i)
        phone = Phone(seed=seed)
        draft = recipe.compose(
            RecipeCtx(app, label, phone.app_state(app), phone.now().date(), random.Random(seed))
        )
        if draft is None:
            continue
        goal = validate_goal(goal_of(app, draft), app=app, seed=seed, phone=phone)
        if goal.status != "valid":
            continue
        tasks.append(
            TaskRecord(
                id=task_id(run, "memory", source, len(tasks)),
                run_id=run,
                app=app,
                strategy="memory",
                source_screen_id=source,
                index=len(tasks),
                instruction=draft.task,
                reasoning=draft.reasoning,
                goal=goal,
                seed=seed,
                producer=PLANTER,
                status="accepted",
                source_id=source,
            )
        )
    repo.write_source(run, app, "memory", source, tasks, PLANTER)
    return [t.id for t in tasks]
