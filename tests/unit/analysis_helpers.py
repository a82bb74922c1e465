"""A small simulated run for the analysis and report tests: explored and memory-built on the simulated
phone, with planted tasks (three strategies) and trajectories over its real screenshots."""

from __future__ import annotations

import shutil
from pathlib import Path

from openmobile_core.store import Store
from openmobile_core.store.memory import MemoryRepo
from openmobile_core.store.records.producer import Producer
from openmobile_core.store.records.rollout import MonitorRecord, StepRecord, TrajectoryRecord, trajectory_id
from openmobile_core.store.records.tasks import Goal, TaskRecord, TaskScoresRecord
from openmobile_core.store.rollout import TrajectoryRepo
from openmobile_core.store.runs import RunRepo
from openmobile_core.store.tasks import TaskRepo, task_id
from openmobile_core.ui.actions import Action
from tests.unit.synthesis_helpers import CONTACTS, RUN, build_run

GEN = Producer("offline", "offline:composer", "task_synthesis", "1")
EXPERT = Producer("offline", "offline:planner", "mobile_use_step", "1")
LEARNER = Producer("offline", "offline:noisy", "mobile_use_step", "1")
INSTRUCTIONS = {
    "memory": [
        "In Contacts, create a contact named 'Ann Lee' with phone number 5550101",
        "Delete the contact 'Bob Stone' in Contacts",
        "Edit the contact 'Cara Diaz' in Contacts and change her email to cara@example.com",
    ],
    "coupled": [
        "Open Contacts and mark 'Ann Lee' as a favourite",
        "In Contacts, how many contacts are there? Answer with a single number.",
    ],
    "reverse": ["In Contacts, search for 'Dan'"],
}
FILTERED = "Manage something in Contacts if necessary"


def _task(strategy: str, i: int, text: str, status: str = "accepted", reason: str = "") -> TaskRecord:
    source = f"src-{strategy}-{i}"
    return TaskRecord(
        id=task_id(RUN, strategy, source, 0), run_id=RUN, app=CONTACTS, strategy=strategy,  # type: ignore[arg-type]
        source_screen_id="", index=0, instruction=text, reasoning="planted", goal=Goal(), seed=7,
        producer=GEN, scores=TaskScoresRecord(3, 5, 5, "fine", GEN), status=status,  # type: ignore[arg-type]
        reason=reason, source_id=source,
    )  # fmt: skip


def plant(store: Store) -> list[TrajectoryRecord]:
    """Tasks for every strategy (one filtered) and one trajectory per accepted task."""
    RunRepo(store).ensure_run(RUN, {}, 7)
    repo = TaskRepo(store)
    tasks = []
    for strategy, texts in INSTRUCTIONS.items():
        for i, text in enumerate(texts):
            t = _task(strategy, i, text)
            repo.write_source(RUN, CONTACTS, strategy, t.source_id, [t], GEN)
            tasks.append(t)
    bad = _task("memory", 99, FILTERED, "filtered", "low_clarity")
    repo.write_source(RUN, CONTACTS, "memory", bad.source_id, [bad], GEN)
    screens = MemoryRepo(store).screens(RUN, CONTACTS)
    out = []
    for n, t in enumerate(tasks):
        tid = trajectory_id(RUN, t.id, "error_intervention", 0)
        actions = [Action.click(500, 300 + 40 * n), Action.type_text("Ann Lee"), Action.terminate("success")]
        steps = []
        for i, action in enumerate(actions):
            actor = "learner" if i == 0 else "expert"
            screen = screens[(n + i) % len(screens)]
            steps.append(StepRecord(
                trajectory_id=tid, index=i, actor=actor, action=action,  # type: ignore[arg-type]
                thought=f"I should do step {i} of the task now because the screen shows it.",
                summary=f"step {i}", screenshot_sha=screen.screenshot_sha, screen_size=(1080, 2400),
                producer=LEARNER if actor == "learner" else EXPERT, state_id=screen.gt_state_id,
                monitor=MonitorRecord(i == 1, "the learner opened the wrong screen" if i == 1 else "on track")
                if i else None,
                intervention=i == 1, error_recovery=i == 1,
            ))  # fmt: skip
        traj = TrajectoryRecord(
            id=tid, run_id=RUN, task_id=t.id, app=CONTACTS, strategy="error_intervention", round=0, status="done",
            instruction=t.instruction, seed=7, steps=len(steps), end_reason="terminated",
            expert_model="offline:planner", learner_model="offline:noisy", agent_claimed_success=True,
            verified_success=n % 2 == 0, success_source="checks", success=n % 2 == 0, error_recoveries=1,
            interventions=1, expert_steps=2, learner_steps=1, final_screenshot_sha=screens[0].screenshot_sha,
        )  # fmt: skip
        TrajectoryRepo(store).replace(traj, steps)
        out.append(traj)
    return out


_CACHE: dict[str, Path] = {}


def analysis_run(tmp_root: Path, target: Path) -> Path:
    """A copy (in ``target``) of the run built once per session under ``tmp_root``."""
    if "run" not in _CACHE:
        base = tmp_root / "analysis-run"
        build_run(base, apps=(CONTACTS,), sessions=3, steps=8)
        with Store(base) as store:
            plant(store)
        _CACHE["run"] = base
    shutil.copytree(_CACHE["run"], target)
    return target
