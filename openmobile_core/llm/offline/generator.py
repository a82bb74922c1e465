"""The offline ``task_synthesis`` (``offline:composer``): composes 1–3 concrete multi-step tasks, each with
its goal, from the synthesis context — without a model.

It reads what a model would see — the focal screen's elements, its predecessor's and successors'
elements and the long-term related descriptions — and ranks the app's task recipes by how well
their words match that context (the focal screen counts most); a seeded draw (seed from the input)
picks distinct recipes among the best-matching ones. A recipe fills in names, dates and amounts from
the app's data on ``Phone(seed)`` (the data the screenshots show) and states its goal with the app's
checkers, or the expected answer for a question. It is a template composer, honest about it: the
instructions are as varied as its recipes (``recipes/``), never copied from a benchmark.

For an app without recipes (a real device) it combines the context's own functionality
descriptions into instructions whose goal is ``unverifiable``.
"""

from __future__ import annotations

import hashlib
import random

from openmobile_core.llm.offline.recipes import Recipe, RecipeCtx, goal_of, recipes_for
from openmobile_core.llm.prompts.functionality_extraction import ExtractedFunctionality
from openmobile_core.llm.prompts.task_synthesis import SynthesisInput, SynthesizedTask
from openmobile_core.store.records.tasks import Goal

NAME = "offline:composer"
_UNVERIFIABLE = "offline composer: not a simulated app, so no checker can verify the task"


def _texts(elements: tuple[ExtractedFunctionality, ...]) -> str:
    return " ".join(f"{e.label} {e.description}" for e in elements).lower()


def _seed(inputs: SynthesisInput) -> str:
    parts = [inputs.app, str(inputs.seed), _texts(inputs.current.elements)]
    parts += [_texts(s.elements) for s in (*inputs.preceding, *inputs.successors)]
    return hashlib.sha256("\x1f".join(parts).encode()).hexdigest()


def _score(recipe: Recipe, focal: str, around: str) -> float:
    hits_focal = sum(k in focal for k in recipe.keywords)
    hits_around = sum(k in around for k in recipe.keywords)
    return 1.0 + 4.0 * hits_focal + 1.5 * hits_around


def _draw(recipes: tuple[Recipe, ...], inputs: SynthesisInput, rng: random.Random) -> list[Recipe]:
    """All recipes in a seeded order that favours those matching the context (weighted, no repeats)."""
    focal = _texts(inputs.current.elements)
    around = " ".join(
        [_texts(s.elements) for s in (*inputs.preceding, *inputs.successors)] + list(inputs.related)
    )
    around = around.lower()
    pool = [(r, _score(r, focal, around)) for r in recipes]
    order: list[Recipe] = []
    while pool:
        total = sum(w for _, w in pool)
        x = rng.random() * total
        for i, (r, w) in enumerate(pool):
            x -= w
            if x <= 0 or i == len(pool) - 1:
                order.append(r)
                pool.pop(i)
                break
    return order


def compose(inputs: SynthesisInput) -> list[SynthesizedTask]:
    rng = random.Random(_seed(inputs))
    want = max(1, min(3, inputs.max_tasks))
    recipes = recipes_for(inputs.app)
    if not recipes:
        return _unverifiable(inputs, rng, want)
    from openmobile_core.sim.phone import Phone  # lazily: a real-device run never imports the simulator

    phone = Phone(seed=0 if inputs.seed is None else inputs.seed)
    ctx = RecipeCtx(inputs.app, inputs.app_name, phone.app_state(inputs.app), phone.now().date(), rng)
    tasks: list[SynthesizedTask] = []
    for recipe in _draw(recipes, inputs, rng):
        draft = recipe.compose(ctx)
        if draft is None:
            continue
        reasoning = f"offline composer, recipe {recipe.intent}: {draft.reasoning}"
        tasks.append(SynthesizedTask(reasoning, draft.task, goal_of(inputs.app, draft)))
        if len(tasks) == want:
            break
    return tasks


def _phrase(e: ExtractedFunctionality) -> str:
    return e.description.strip().rstrip(".") or e.label.strip()


def _unverifiable(inputs: SynthesisInput, rng: random.Random, want: int) -> list[SynthesizedTask]:
    """Instructions from the context's own functionality descriptions; no checker can verify them."""
    funcs = [e for e in inputs.current.elements if e.type == "functionality" and e.label.strip()]
    funcs += [
        e for s in inputs.successors for e in s.elements if e.type == "functionality" and e.label.strip()
    ]
    data = [e.label.strip() for e in inputs.current.elements if e.type == "data" and e.label.strip()]
    if not funcs:
        return []
    tasks = []
    for _ in range(want):
        a, b = rng.sample(funcs, 2) if len(funcs) >= 2 else (funcs[0], funcs[0])
        item = f" for '{rng.choice(data)}'" if data else ""
        text = f"In {inputs.app_name}, use '{a.label.strip()}'{item} and then '{b.label.strip()}'"
        if a is b:
            text = f"In {inputs.app_name}, use '{a.label.strip()}'{item} and confirm the result"
        reasoning = f"offline composer (no recipes for this app): combines {_phrase(a)!r} and {_phrase(b)!r}"
        task = SynthesizedTask(reasoning, text + ".", Goal(status="unverifiable", reason=_UNVERIFIABLE))
        if task.task not in {t.task for t in tasks}:
            tasks.append(task)
    return tasks


class ComposerGenerator:
    """The offline ``task_synthesis``."""

    prompt_id = "task_synthesis"
    name = NAME

    def run(self, inputs: SynthesisInput) -> list[SynthesizedTask]:
        return compose(inputs)
