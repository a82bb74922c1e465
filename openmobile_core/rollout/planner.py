"""The offline planner's oracle: the next planned step and the remaining plan length from a simulated
device's current state, with plans cached by state so that every strategy replaying a task pays a
search once.

The search itself (``rollout.search``) runs on a private phone restored from the device's phone state;
the device is only read. The run's transition graph is not consulted: the search needs only the
phone's own snapshot/restore, so the oracle works on a run with no exploration data.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from dataclasses import dataclass, field

from openmobile_core.device.sim import SimDevice
from openmobile_core.rollout.goal_values import GoalSpec
from openmobile_core.rollout.policy import EpisodeTask
from openmobile_core.rollout.search import Candidate, Search
from openmobile_core.ui.actions import Action

# Nodes a search back onto a cached plan may spend before the oracle plans afresh.
REACH_BUDGET = 300
# After a full search found no plan, later full searches of the same goal get this share of the
# budget: an unsolvable goal must not cost a full search on every state the learner wanders into.
AFTER_FAILURE_SHARE = 10
# Plan books kept per process (one per goal).
BOOKS = 128


@dataclass(frozen=True, slots=True)
class PlannedStep:
    """The first step of the current plan: the action, its one-line summary and the element's label;
    ``distance`` is the remaining plan length before the step, ``expect`` the state it leads to."""

    action: Action
    summary: str
    label: str
    distance: int
    expect: bytes | None = None


@dataclass
class _Book:
    """The plans known for one goal: per exact state key, the next step and the remaining length."""

    search: Search
    remaining: dict[bytes, int] = field(default_factory=dict)
    step: dict[bytes, tuple[Candidate, bytes]] = field(default_factory=dict)
    by_view: dict[bytes, set[bytes]] = field(default_factory=dict)
    no_plan: set[bytes] = field(default_factory=set)
    failures: int = 0
    lock: threading.Lock = field(default_factory=threading.Lock)


_books: OrderedDict[tuple[str, ...], _Book] = OrderedDict()
_books_lock = threading.Lock()


def _book(task: EpisodeTask) -> _Book:
    ident = (task.app, task.app_label, task.goal.to_json(), task.instruction)
    with _books_lock:
        book = _books.get(ident)
        if book is None:
            book = _Book(Search(GoalSpec.of(task.app, task.app_label, task.goal, task.instruction)))
            _books[ident] = book
            while len(_books) > BOOKS:
                _books.popitem(last=False)
        _books.move_to_end(ident)
        return book


def clear_cache() -> None:
    """Forget every cached plan (tests measuring a cold search)."""
    with _books_lock:
        _books.clear()


class GoalOracle:
    """Plans toward ``task.goal`` from whatever state a simulated device is in."""

    def __init__(self, task: EpisodeTask, *, budget: int) -> None:
        if not task.goal.checks and task.goal.answer is None:
            raise ValueError(f"task {task.task_id} has no goal checks and no answer to plan toward")
        self.task = task
        self.budget = budget
        self._book = _book(task)

    @staticmethod
    def supports(device: object) -> bool:
        """Whether the oracle can plan on ``device``: a simulated phone it can copy."""
        return isinstance(device, SimDevice)

    @property
    def nodes(self) -> int:
        """Phone states the goal's searches evaluated so far (all oracles of the goal together)."""
        return self._book.search.generated

    # the two questions -----------------------------------------------------------------------------
    def distance(self, device: SimDevice) -> int | None:
        """Remaining plan length from the device's state: 0 when the goal holds (an answer task: 1
        while the answer is still to be given); None when no plan was found within the budget."""
        with self._book.lock:
            _, remaining = self._lookup(device.phone_state())
        if remaining is None:
            return None
        return remaining + (1 if self.task.goal.answer is not None else 0)

    def next_action(self, device: SimDevice) -> PlannedStep | None:
        """The first step of the plan from the device's state (``terminate(success)`` or the answer
        when the goal holds); None when no plan was found within the budget."""
        with self._book.lock:
            key, remaining = self._lookup(device.phone_state())
            if remaining is None:
                return None
            if remaining == 0:
                answer = self.task.goal.answer
                if answer is not None:
                    return PlannedStep(Action.answer(answer), f"Answer '{answer}'", "", 1)
                return PlannedStep(Action.terminate("success"), "Task complete", "", 0)
            candidate, expect = self._book.step[key]
        extra = 1 if self.task.goal.answer is not None else 0
        return PlannedStep(candidate.action, candidate.summary, candidate.label, remaining + extra, expect)

    def state_key(self, device: SimDevice) -> bytes:
        """The device's state as the plans know it (to tell whether a step led where it should)."""
        with self._book.lock:
            search = self._book.search
            search.phone.restore(device.phone_state())
            return search.current_key()

    # the plan book -------------------------------------------------------------------------------
    def _lookup(self, snapshot: bytes) -> tuple[bytes, int | None]:
        book = self._book
        search = book.search
        search.phone.restore(snapshot)
        key = search.current_key()
        if key in book.remaining:  # the cache hit: no evaluation of the state at all
            return key, book.remaining[key]
        if key in book.no_plan:
            return key, None
        root = search.root(snapshot)
        if root.done:
            self._register(snapshot, [])
            return key, 0
        if book.remaining:
            back = search.reach(snapshot, self._known(), min(REACH_BUDGET, self.budget))
            if back is not None:
                path, _target = back
                self._register(snapshot, path)
                return key, book.remaining[key]
        budget = self.budget if not book.failures else max(self.budget // AFTER_FAILURE_SHARE, 10)
        found = search.plan(snapshot, budget)
        if found is None:
            book.failures += 1
            book.no_plan.add(key)
            return key, None
        self._register(snapshot, found[0])
        return key, book.remaining[key]

    def _known(self) -> dict[bytes, set[bytes]]:
        return self._book.by_view

    def _register(self, snapshot: bytes, path: list[Candidate]) -> None:
        """Record every state along ``path`` from ``snapshot`` (its end is a goal state or a state of
        a known plan): walking back from the end keeps the shorter remainder where a path loops."""
        book = self._book
        states = book.search.trace(snapshot, path)  # (key, view) of each state, start to end
        end_key, end_view = states[-1]
        base = book.remaining.get(end_key, 0)
        book.remaining.setdefault(end_key, base)
        book.by_view.setdefault(end_view, set()).add(end_key)
        for i in range(len(path) - 1, -1, -1):
            key, view = states[i]
            rem = base + len(path) - i
            if key not in book.remaining or book.remaining[key] > rem:
                book.remaining[key] = rem
                book.step[key] = (path[i], states[i + 1][0])
                book.by_view.setdefault(view, set()).add(key)
