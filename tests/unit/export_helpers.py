"""A run with trajectories played on the simulated phone, written straight into a store (test helper).

Independent of the rollout stage on purpose (it is built in parallel): the export needs realistic
rows — real PNG screenshots in the blob store, actions carried out through ``ui.actuation.perform``
whose executed pixels are recorded — under every strategy, with successes, failures and rewrites.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from openmobile_core.device.sim import SimDevice
from openmobile_core.store.db import Store
from openmobile_core.store.records.producer import Producer
from openmobile_core.store.records.rollout import (
    MonitorRecord,
    StepRecord,
    TrajectoryRecord,
    trajectory_id,
)
from openmobile_core.store.records.tasks import Goal, GoalCheck, TaskRecord
from openmobile_core.store.rollout import TrajectoryRepo
from openmobile_core.store.runs import RunRepo
from openmobile_core.store.tasks import TaskRepo
from openmobile_core.ui.actions import Action
from openmobile_core.ui.actuation import perform
from openmobile_core.ui.hierarchy import parse_hierarchy

EXPERT = Producer("offline", "offline:planner", "mobile_use_step", "1")
LEARNER = Producer("offline", "offline:noisy", "mobile_use_step", "1")
REWRITER = Producer("offline", "offline:rewriter", "reasoning_rewrite", "1")


class Recorder:
    """An ``Actuator`` that records the pixel calls ``perform`` makes, then forwards them."""

    def __init__(self, device: SimDevice) -> None:
        self.device = device
        self.calls: list[tuple[Any, ...]] = []

    def screen_size(self) -> tuple[int, int]:
        return self.device.screen_size()

    def tap(self, x: int, y: int) -> None:
        self.calls.append(("tap", x, y))
        self.device.tap(x, y)

    def long_press(self, x: int, y: int, seconds: float = 1.0) -> None:
        self.calls.append(("long_press", x, y))
        self.device.long_press(x, y, seconds)

    def swipe(self, x1: int, y1: int, x2: int, y2: int, seconds: float = 0.3) -> None:
        self.calls.append(("swipe", x1, y1, x2, y2))
        self.device.swipe(x1, y1, x2, y2, seconds)

    def type_text(self, text: str) -> None:
        self.calls.append(("type", text))
        self.device.type_text(text)

    def press_key(self, key: Any) -> None:
        self.calls.append(("key", key))
        self.device.press_key(key)


@dataclass
class Played:
    """What the fixture wrote: per (trajectory id, step index) the pixel call that was executed."""

    run_id: str
    executed: dict[tuple[str, int], tuple[Any, ...]] = field(default_factory=dict)
    trajectories: list[TrajectoryRecord] = field(default_factory=list)


# (actor, action kind, rewrite) per step; kinds pick a target on the live screen.
Plan = list[tuple[str, str, str | None]]


def _action(kind: str, device: SimDevice, n: int) -> Action:
    size = device.screen_size()
    if kind in ("click", "long_press"):
        elements = [e for e in parse_hierarchy(device.hierarchy()) if e.is_interactable]
        x, y = elements[n % len(elements)].bounds.center if elements else (size[0] // 2, size[1] // 2)
        return Action.from_pixels(kind, size, xy=(x, y), **({"time": 1.0} if kind == "long_press" else {}))
    if kind == "swipe":
        return Action.from_pixels("swipe", size, xy=(540, 1800), xy2=(540, 700))
    if kind == "type":
        return Action.type_text(f"note {n}")
    if kind == "back":
        return Action.system_button("Back")
    if kind == "answer":
        return Action.answer("42 minutes")
    if kind == "done":
        return Action.terminate("success")
    if kind == "fail":
        return Action.terminate("failure")
    raise ValueError(kind)


def play(
    store: Store,
    played: Played,
    *,
    app: str,
    strategy: str,
    task: str,
    instruction: str,
    plan: Plan,
    outcome: dict[str, Any],
    seed: int = 0,
) -> TrajectoryRecord:
    device = SimDevice(seed=seed)
    device.phone.launch(app)
    recorder = Recorder(device)
    tid = trajectory_id(played.run_id, task, strategy, 0)
    steps = []
    for index, (actor, kind, rewrite) in enumerate(plan):
        png = device.screenshot()
        sha = store.blobs.put(png)
        action = _action(kind, device, index + seed)
        before = len(recorder.calls)
        perform(recorder, action)
        if len(recorder.calls) > before:
            played.executed[(tid, index)] = recorder.calls[-1]
        deviated = actor == "learner" and kind == "back"
        steps.append(
            StepRecord(
                trajectory_id=tid,
                index=index,
                actor=actor,  # type: ignore[arg-type]
                action=action,
                thought=f"On this screen I should {kind} to move towards: {instruction}",
                summary=f"{kind.replace('_', ' ').capitalize()} (step {index + 1})",
                screenshot_sha=sha,
                screen_size=device.screen_size(),
                producer=EXPERT if actor == "expert" else LEARNER,
                monitor=MonitorRecord(deviated, "it left the task's screen" if deviated else "on track")
                if strategy == "error_intervention" and actor == "learner"
                else None,
                intervention=actor == "expert" and index > 0 and plan[index - 1][0] == "learner",
                error_recovery=actor == "expert" and index > 0 and plan[index - 1][1] == "back",
                rewritten_thought=rewrite,
                rewritten_conclusion=f"Rewritten {kind} (step {index + 1})" if rewrite else None,
                rewrite_producer=REWRITER if rewrite is not None else None,
            )
        )
    final = store.blobs.put(device.screenshot())
    trajectory = TrajectoryRecord(
        id=tid,
        run_id=played.run_id,
        task_id=task,
        app=app,
        strategy=strategy,  # type: ignore[arg-type]
        round=0,
        status=outcome.pop("status", "done"),
        instruction=instruction,
        seed=seed,
        steps=len(steps),
        end_reason="terminated" if plan[-1][1] in ("done", "fail") else "answered",
        expert_model="offline:planner",
        learner_model=None if strategy == "expert" else "offline:noisy",
        expert_steps=sum(1 for s in steps if s.actor == "expert"),
        learner_steps=sum(1 for s in steps if s.actor == "learner"),
        error_recoveries=sum(1 for s in steps if s.error_recovery),
        interventions=sum(1 for s in steps if s.intervention),
        final_screenshot_sha=final,
        answer="42 minutes" if plan[-1][1] == "answer" else None,
        **outcome,
    )
    TrajectoryRepo(store).replace(trajectory, steps)
    played.trajectories.append(trajectory)
    return trajectory


def _ok(verified: bool | None = True, judge: bool | None = None) -> dict[str, Any]:
    source = "checks" if verified is not None else "judge"
    success = verified if verified is not None else judge
    return {
        "agent_claimed_success": True,
        "verified_success": verified,
        "judge_success": judge,
        "success_source": source,
        "success": success,
    }


def build_run(store: Store, run_id: str = "r1") -> Played:
    """Six trajectories: two switching successes (one judged), an expert success with every action
    kind, a learner-only switching one (no expert step), a failure, and a self-evolution success."""
    RunRepo(store).ensure_run(run_id, {"seed": 0, "rollout": {"strategy": "error_intervention"}}, 0)
    played = Played(run_id)
    # one synthesized task row, so the JSONL export has goal checks to carry
    goal = Goal((GoalCheck("com.android.settings", "wifi_is", (True,)),), status="valid")
    task = TaskRecord(
        "t-settings", run_id, "com.android.settings", "memory", "screen-0", 0, "Turn on Wi-Fi", "why",
        goal, 0, EXPERT, status="accepted",
    )  # fmt: skip
    TaskRepo(store).write_source(run_id, task.app, "memory", "screen-0", [task], EXPERT)
    play(
        store,
        played,
        app="com.android.settings",
        strategy="error_intervention",
        task="t-settings",
        instruction="Turn on Wi-Fi",
        plan=[
            ("learner", "click", None),
            ("learner", "back", None),
            ("expert", "click", "The Wi-Fi entry is the first row; open it."),
            ("expert", "click", ""),  # a rewrite that came back empty: dropped
            ("expert", "done", "Wi-Fi is on now, so the task is complete."),
        ],
        outcome=_ok(),
    )
    play(
        store,
        played,
        app="com.google.android.deskclock",
        strategy="expert",
        task="t-clock",
        instruction="How long is the alarm snooze?",
        plan=[
            ("expert", "swipe", None),
            ("expert", "long_press", None),
            ("expert", "click", None),
            ("expert", "back", None),
            ("expert", "answer", None),
        ],
        outcome=_ok(),
        seed=1,
    )
    play(
        store,
        played,
        app="com.google.android.contacts",
        strategy="random_switch",
        task="t-contacts",
        instruction="Open the first contact",
        plan=[("learner", "click", None), ("learner", "click", None)],
        outcome=_ok(),
        seed=2,
    )
    play(
        store,
        played,
        app="org.tasks",
        strategy="expert",
        task="t-tasks",
        instruction="Add a task named groceries",
        plan=[("expert", "click", None), ("expert", "fail", None)],
        outcome={**_ok(verified=False), "agent_claimed_success": False},
        seed=3,
    )
    play(
        store,
        played,
        app="com.simplemobiletools.calendar.pro",
        strategy="self_evolution",
        task="t-calendar",
        instruction="Open today's events",
        plan=[("learner", "click", None), ("learner", "done", None)],
        outcome=_ok(),
        seed=4,
    )
    play(
        store,
        played,
        app="net.gsantner.markor",
        strategy="error_intervention",
        task="t-markor",
        instruction="Create a note",
        plan=[
            ("learner", "click", None),
            ("learner", "type", None),
            ("expert", "click", "Save the note with the check button."),
            ("expert", "done", "The note exists; done."),
        ],
        outcome=_ok(verified=None, judge=True),
        seed=5,
    )
    return played
