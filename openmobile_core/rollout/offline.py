"""The offline rollout backend: the planner expert, the noisy learner and the progress monitor.

None of them is a model. The expert (``offline:planner``) follows the goal oracle's plan and errs at a
small rate; the learner (``offline:noisy``) takes the plan's action with probability 1 − ε and a
plausible wrong one otherwise; the monitor calls a step a deviation when the plan's distance to the
goal grew. Every choice draws from ``random.Random`` seeded by (seed, step index, actor), so replaying
an episode gives exactly the same actions.
"""

from __future__ import annotations

import random
from dataclasses import dataclass

from openmobile_core.device.sim import SimDevice
from openmobile_core.errors import HierarchyParseError
from openmobile_core.rollout.planner import GoalOracle, PlannedStep
from openmobile_core.rollout.policy import MonitorOutcome, MonitorView, Proposal, StepView
from openmobile_core.rollout.search import element_label
from openmobile_core.store.records.producer import Producer
from openmobile_core.store.records.rollout import Actor, MonitorRecord
from openmobile_core.ui.actions import Action, format_tool_call
from openmobile_core.ui.element import UIElement
from openmobile_core.ui.hierarchy import parse_hierarchy

PROMPT_ID = "mobile_use_step"
PROMPT_VERSION = "1"
EXPERT_PRODUCER = Producer("offline", "offline:planner", PROMPT_ID, PROMPT_VERSION)
LEARNER_PRODUCER = Producer("offline", "offline:noisy", PROMPT_ID, PROMPT_VERSION)
MONITOR_PRODUCER = Producer("offline", "offline", "monitor", "1")

# The learner's kinds of mistake and how often each is picked when it applies.
MISTAKES: dict[str, float] = {"other_element": 0.5, "wrong_value": 0.2, "terminate": 0.1, "back": 0.2}
# The expert errs like a careful person: a neighbouring element or an unneeded Back, never a
# premature end.
EXPERT_MISTAKES: dict[str, float] = {"other_element": 0.6, "wrong_value": 0.2, "back": 0.2}


@dataclass(frozen=True, slots=True)
class _Choice:
    action: Action
    summary: str
    reason: str
    mistake: str = ""


def _rng(seed: int, index: int, actor: str) -> random.Random:
    return random.Random(f"offline:{seed}:{index}:{actor}")


def _targets(view: StepView) -> list[tuple[UIElement, str]]:
    """The interactable elements of the observed screen (not the keyboard) with their labels."""
    try:
        elements = tuple(parse_hierarchy(view.observation.hierarchy))
    except HierarchyParseError:  # a malformed dump leaves only Back as a mistake
        return []
    return [
        (e, element_label(e, elements))
        for e in elements
        if e.is_interactable and not e.class_name.endswith("KeyboardView")
    ]


def _mistake(view: StepView, step: PlannedStep, rng: random.Random, kinds: dict[str, float]) -> _Choice:
    """A plausible wrong action instead of ``step``: another element on screen, a wrong value typed,
    a premature terminate or an unneeded Back (the kinds that apply to this step)."""
    size = view.observation.size
    planned_xy = step.action.pixel(size) if step.action.coordinate is not None else None
    others = [(e, lb) for e, lb in _targets(view) if planned_xy is None or not e.bounds.contains(*planned_xy)]
    usable = dict(kinds)
    if not others:
        usable.pop("other_element", None)
    if step.action.type != "type":
        usable.pop("wrong_value", None)
    if step.action.type in ("terminate", "answer"):
        usable.pop("terminate", None)
    names = sorted(usable)
    kind = rng.choices(names, weights=[usable[n] for n in names])[0] if names else "back"
    if kind == "other_element":
        element, label = others[rng.randrange(len(others))]
        action = Action.from_pixels("click", size, xy=element.bounds.center)
        return _Choice(action, f"Click '{label}'", f"'{label}' looks like the way forward", kind)
    if kind == "wrong_value":
        text = step.action.text or ""
        wrong = _misspell(text, rng)
        return _Choice(Action.type_text(wrong), f"Type '{wrong}'", "this is the value the field needs", kind)
    if kind == "terminate":
        return _Choice(Action.terminate("success"), "Task complete", "the task looks done already", kind)
    return _Choice(
        Action.system_button("Back"), "Back", "this screen does not seem to be the right one", kind
    )


def _misspell(text: str, rng: random.Random) -> str:
    if len(text) < 2:
        return text + "x"
    i = rng.randrange(len(text) - 1)
    swapped = text[:i] + text[i + 1] + text[i] + text[i + 2 :]
    return swapped if swapped != text else text[:-1]


def _screen(view: StepView) -> str:
    labels = [lb for _, lb in _targets(view) if lb][:4]
    app = view.task.app_label if view.observation.package == view.task.app else view.observation.package
    shown = ", ".join(f"'{lb}'" for lb in labels)
    return f"{app} is open" + (f", showing {shown}" if shown else "")


def _thought(view: StepView, choice: _Choice, note: str = "") -> str:
    goal = view.task.instruction.rstrip(".")
    parts = [f"The goal: {goal}.", f"The screen: {_screen(view)}."]
    if view.guidance:
        parts.append(f"The monitor noted: {view.guidance}")
    if note:
        parts.append(note)
    parts.append(f"Next: {choice.summary}, because {choice.reason}.")
    return " ".join(parts)


def _planned(step: PlannedStep) -> _Choice:
    if step.action.type == "terminate":
        return _Choice(step.action, step.summary, "every part of the task is done")
    if step.action.type == "answer":
        return _Choice(step.action, step.summary, "the screen shows what was asked")
    where = f"'{step.label}'" if step.label else "this screen"
    return _Choice(step.action, step.summary, f"{where} brings the task a step closer to done")


def _proposal(view: StepView, choice: _Choice, producer: Producer, note: str = "") -> Proposal:
    thought = _thought(view, choice, note)
    raw = f'Thought: {thought}\nAction: "{choice.summary}"\n' + format_tool_call(choice.action)
    return Proposal(choice.action, thought, choice.summary, producer, raw_response=raw)


_NO_PLAN = _Choice(Action.terminate("failure"), "Give up", "no way to reach the goal from here was found")


class OfflineExpert:
    """The planner expert: follows the oracle's plan, re-plans when the screen is not the one the last
    step should have led to, and errs at ``error_rate`` (ε_e) with a plausible wrong action."""

    actor: Actor = "expert"
    model = "offline:planner"

    def __init__(
        self, oracle: GoalOracle, device: SimDevice, rng_seed: int, error_rate: float = 0.05
    ) -> None:
        self.oracle = oracle
        self.device = device
        self.rng_seed = rng_seed
        self.error_rate = error_rate
        self._expect: tuple[int, bytes] | None = None  # (next step index, the state it should see)

    def propose(self, view: StepView) -> Proposal:
        rng = _rng(self.rng_seed, view.observation.index, self.actor)
        note = ""
        index = view.observation.index
        expect = self._expect
        if expect is not None and expect[0] == index and self.oracle.state_key(self.device) != expect[1]:
            note = "This is not the screen my last step should have led to, so I re-plan from here."
        step = self.oracle.next_action(self.device)
        self._expect = None
        if step is None:
            return _proposal(view, _NO_PLAN, EXPERT_PRODUCER, note)
        erring = step.action.type not in ("terminate", "answer") and rng.random() < self.error_rate
        if erring:
            return _proposal(view, _mistake(view, step, rng, EXPERT_MISTAKES), EXPERT_PRODUCER, note)
        self._expect = (index + 1, step.expect) if step.expect is not None else None
        return _proposal(view, _planned(step), EXPERT_PRODUCER, note)


class OfflineLearner:
    """The noisy learner: the plan's action with probability 1 − ``error_rate``, else a plausible wrong
    one. The caller passes the effective ε (``learner_error_rate * learner_error_decay ** round``)."""

    actor: Actor = "learner"
    model = "offline:noisy"

    def __init__(self, oracle: GoalOracle, device: SimDevice, rng_seed: int, error_rate: float) -> None:
        self.oracle = oracle
        self.device = device
        self.rng_seed = rng_seed
        self.error_rate = error_rate

    def propose(self, view: StepView) -> Proposal:
        rng = _rng(self.rng_seed, view.observation.index, self.actor)
        step = self.oracle.next_action(self.device)
        if step is None:
            return _proposal(view, _NO_PLAN, LEARNER_PRODUCER)
        if rng.random() < self.error_rate:
            return _proposal(view, _mistake(view, step, rng, MISTAKES), LEARNER_PRODUCER)
        return _proposal(view, _planned(step), LEARNER_PRODUCER)


class OfflineMonitor:
    """Deviation = the plan's distance to the goal grew with the last action (a number turning into
    None, no plan any more, counts as lost)."""

    def check(self, view: MonitorView) -> MonitorOutcome:
        last = view.history[-1] if view.history else "the last action"
        if len(view.distances) < 2:
            record = MonitorRecord(False, "Too early to judge: no earlier distance.", "", MONITOR_PRODUCER)
            return MonitorOutcome(record)
        before, after = view.distances[-2], view.distances[-1]
        if before is not None and after is None:
            deviated = True
            reason = f"'{last}' left the phone where no plan reaches the goal (it was {before} steps away)."
        elif before is not None and after is not None and after > before:
            deviated = True
            reason = f"'{last}' moved the phone away from the goal: {before} → {after} steps."
        else:
            deviated = False
            shown = "unknown" if after is None else str(after)
            reason = f"'{last}' kept the task on track: {before} → {shown} steps."
        remaining = "no known way to the goal" if after is None else f"about {after} steps remain"
        summary = f"{len(view.history)} actions so far; {remaining} to: {view.task.instruction}"
        return MonitorOutcome(MonitorRecord(deviated, reason, summary, MONITOR_PRODUCER))
