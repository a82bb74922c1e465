"""The offline planner's search: enforced hill-climbing over a private simulated phone's states.

A node is a phone state (``Phone.snapshot()``); its children are the phone after each candidate action
(click / long-press an interactable element, type a goal value into the focused field, scroll, Back,
the app's icon on the launcher), executed through the one actuation path on the private phone. From
the current state a breadth-first search runs to the nearest state with a strictly better heuristic
(more checks holding; then more goal values typed into the fields meant for them; then more goal
values on screen), and repeats from there until the goal holds (FF's enforced hill-climbing). The
run's recorded transition graph is not used: the search only needs the phone's own snapshot/restore.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import io
import pickle
import re
from collections import deque
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

from openmobile_core.rollout.goal_values import GoalSpec, field_words, fits, meant_for, norm, to_type
from openmobile_core.sim import theme as T
from openmobile_core.sim.checks import holds
from openmobile_core.sim.phone import LAUNCHER, START_TIME, SYSTEM, Phone
from openmobile_core.ui.actions import Action
from openmobile_core.ui.actuation import perform
from openmobile_core.ui.element import UIElement
from openmobile_core.ui.hierarchy import parse_hierarchy, topmost_at

# Parsed dumps kept per process, by the XML text: a search meets the same screen from many states
# (Back from every row, a tap that changes nothing), and the elements are frozen records.
_PARSED_DUMPS = 4096
# Improvements of one state tried before the climb gives up on it.
_ALTERNATIVES = 3
# Nodes at least that a search still spends, after its first improvement, to finish that depth.
_LEVEL_EXTRA = 200


@dataclass(frozen=True, slots=True)
class Candidate:
    """One action the search may take on a state, with the one-line summary and the element's label."""

    action: Action
    summary: str
    label: str = ""


class PhoneActuator:
    """The ``ui.actuation.Actuator`` over a bare ``Phone``, so the search acts through ``perform``."""

    def __init__(self, phone: Phone) -> None:
        self.phone = phone

    def screen_size(self) -> tuple[int, int]:
        return (T.WIDTH, T.HEIGHT)

    def tap(self, x: int, y: int) -> None:
        self.phone.tap(int(x), int(y))

    def long_press(self, x: int, y: int, seconds: float = 1.0) -> None:
        self.phone.long_press(int(x), int(y))

    def swipe(self, x1: int, y1: int, x2: int, y2: int, seconds: float = 0.3) -> None:
        self.phone.swipe(int(x1), int(y1), int(x2), int(y2))

    def type_text(self, text: str) -> None:
        self.phone.type_text(text)

    def press_key(self, key: str) -> None:
        self.phone.press_key(key)


def state_key(phone: Phone, kept: frozenset[str] = frozenset()) -> bytes:
    """The phone's state without the clock and input counter that tick on every input (call after
    composing a frame: composing settles focus and form defaults).

    Pickled without the memo, so that equal states give equal bytes however their objects happen to
    be shared (a restored state and one reached by live input share strings differently). That is
    several times slower, so with ``kept`` only those apps' states (the ones the search drives) get
    it, the others are pickled plainly: an app nobody typed into keeps the sharing it was built with,
    and a mismatch there costs a re-plan, never a wrong plan.
    """
    steady = dataclasses.replace(phone.s, clock=START_TIME, inputs=0)
    others = {}
    if kept:
        others = {p: st for p, st in steady.apps.items() if p not in kept}
        steady.apps = {p: st for p, st in steady.apps.items() if p in kept}
    buffer = io.BytesIO()
    pickler = pickle.Pickler(buffer, protocol=pickle.HIGHEST_PROTOCOL)
    pickler.fast = True
    pickler.dump(steady)
    digest = hashlib.sha1(buffer.getvalue())
    digest.update(pickle.dumps(sorted(others.items()), protocol=pickle.HIGHEST_PROTOCOL))
    return digest.digest()


@dataclass(slots=True)
class Node:
    """A state the search reached: from ``parent`` by ``candidate`` (the root has a snapshot)."""

    view: bytes  # what the screen shows plus the checks holding: the search's duplicate test
    score: tuple[int, ...]
    done: bool
    elements: tuple[UIElement, ...]
    package: str
    parent: Node | None = None
    candidate: Candidate | None = None
    snapshot: bytes | None = None
    depth: int = 0

    def path(self) -> list[Candidate]:
        out: list[Candidate] = []
        node: Node | None = self
        while node is not None and node.candidate is not None:
            out.append(node.candidate)
            node = node.parent
        return out[::-1]


class Search:
    """Plans on a private phone; one instance per goal (it holds the goal's heuristic)."""

    def __init__(self, spec: GoalSpec, phone: Phone | None = None) -> None:
        self.spec = spec
        self.phone = phone or Phone(seed=0)
        self.actuator = PhoneActuator(self.phone)
        self.size = self.actuator.screen_size()
        self.generated = 0  # nodes evaluated over this instance's life (for the per-step cost)
        self._kept = frozenset({spec.app, LAUNCHER, SYSTEM})
        # The other apps' states of the current root: the search never drives those apps (it opens
        # only the task's app), so its snapshots leave them out and share them, which makes a
        # restore several times cheaper.
        self._shared: dict[str, Any] = {}

    # evaluation ------------------------------------------------------------------------------------
    def root(self, snapshot: bytes) -> Node:
        """Evaluate a full phone state (``Phone.snapshot()``) as the start of a search."""
        self.phone.restore(snapshot)
        self._shared = {p: st for p, st in self.phone.s.apps.items() if p not in self._kept}
        node = self._evaluate(None, None)
        node.snapshot = self._light()
        return node

    def _light(self) -> bytes:
        apps = {p: (None if p in self._shared else st) for p, st in self.phone.s.apps.items()}
        steady = dataclasses.replace(self.phone.s, apps=apps)
        return pickle.dumps(steady, protocol=pickle.HIGHEST_PROTOCOL)

    def _restore(self, light: bytes) -> None:
        state = pickle.loads(light)
        state.apps.update(self._shared)
        self.phone.s = state
        self.phone.set_app_state(self.spec.app, state.apps[self.spec.app])  # marks the frame stale

    def _evaluate(self, parent: Node | None, candidate: Candidate | None) -> Node:
        self.generated += 1
        xml = self.phone.hierarchy()
        elements = _parsed(xml)
        goal = self.spec.goal
        held = tuple(holds(c.app, c.name, c.args, self.phone) for c in goal.checks)
        checks = sum(held)
        if goal.answer is not None:
            done = checks == len(goal.checks) and shows(elements, goal.answer)
        else:
            done = bool(goal.checks) and checks == len(goal.checks)
        typed = sum(fits(e, self.spec) for e in elements if e.is_editable and e.text)
        # What the screen shows, counting a form's fields but not a search box: a name typed into a
        # query is not the name found (a field shows it when a goal value is meant for the field).
        screen = " \x1f ".join(
            norm(t)
            for e in elements
            if not e.is_editable or meant_for(field_words(e), self.spec.typed)
            for t in (e.text, e.content_desc)
            if t
        )
        shown = sum(v in screen for v in self.spec.values)
        package = self.phone.foreground_package()
        score = (int(done), checks, typed, shown, int(package == self.spec.app))
        frame = self.phone.frame()
        view = hashlib.sha1(
            f"{frame.state_id}\x1e{held}\x1e{self.phone.s.system_dialog is not None}\x1e".encode()
            + xml.encode()
        ).digest()
        depth = parent.depth + 1 if parent is not None else 0
        return Node(view, score, done, elements, package, parent, candidate, None, depth)

    def child(self, parent: Node, candidate: Candidate) -> Node:
        self._restore(self.snapshot(parent))
        perform(self.actuator, candidate.action)
        return self._evaluate(parent, candidate)

    def snapshot(self, node: Node) -> bytes:
        """The node's phone state, replayed from its parent's the first time it is needed."""
        if node.snapshot is None:
            assert node.parent is not None and node.candidate is not None
            self._restore(self.snapshot(node.parent))
            perform(self.actuator, node.candidate.action)
            self.phone.hierarchy()
            node.snapshot = self._light()
        return node.snapshot

    def key(self, node: Node) -> bytes:
        self._restore(self.snapshot(node))
        return self.current_key()

    def current_key(self) -> bytes:
        """The exact key of the private phone's current state (composing its frame first)."""
        self.phone.hierarchy()
        return state_key(self.phone, self._kept)

    def candidates(self, node: Node) -> list[Candidate]:
        if node.package not in self._kept:
            # Another app in front: the search does not drive it (its state is shared between
            # snapshots), it only leaves it.
            return [
                Candidate(Action.system_button("Back"), "Back"),
                Candidate(Action.system_button("Home"), "Home"),
            ]
        found = list(_candidates(node.elements, self.spec, self.size, node.package))
        # Elements naming a goal value first: the breadth-first order then reaches the subtree of
        # the right row (the 10:05 PM alarm, the contact to delete) before its neighbours'.
        values = self.spec.values
        return sorted(found, key=lambda c: not any(v in norm(c.label) for v in values))

    # search ----------------------------------------------------------------------------------------
    def _bfs(self, start: Node, budget: list[int], accept, cap: int | None = None) -> Iterator[Node]:
        """Breadth-first from ``start``: every state ``accept`` takes, nearest first and the best
        scoring first among those as near (they are not expanded further), until ``budget[0]`` nodes
        are spent (or ``cap`` by this search); states that look alike are expanded once. Finishing
        the depth of the first hit matters: deleting any alarm makes "14 alarms" hold, deleting the
        right one makes both checks hold, at the same depth."""
        seen = {start.view}
        queue: deque[Node] = deque([start])
        spent = 0
        hits: list[Node] = []
        level_end = 0
        while queue:
            node = queue.popleft()
            if hits and (node.depth >= hits[0].depth or spent >= level_end):
                yield from sorted(hits, key=lambda n: n.score, reverse=True)
                hits = []
            for candidate in self.candidates(node):
                if budget[0] <= 0 or (cap is not None and spent >= cap):
                    yield from sorted(hits, key=lambda n: n.score, reverse=True)
                    return
                spent += 1
                child = self.child(node, candidate)
                budget[0] -= 1
                if child.view in seen:
                    continue
                seen.add(child.view)
                if accept(child):
                    if not hits:  # finish this depth, within bounds: a wide level can be huge
                        level_end = spent + max(_LEVEL_EXTRA, spent // 2)
                    hits.append(child)
                else:
                    queue.append(child)
        yield from sorted(hits, key=lambda n: n.score, reverse=True)

    def plan(self, snapshot: bytes, budget: int) -> tuple[list[Candidate], Node] | None:
        """Enforced hill-climbing from ``snapshot`` until the goal holds; None within ``budget`` nodes.
        When a climb gets stuck it backtracks to the next-nearest improvement of the step before (a
        search box holding the name looks like progress and can be a dead end)."""
        box = [budget]
        found = self._climb(self.root(snapshot), box)
        return found

    def _climb(self, node: Node, box: list[int]) -> tuple[list[Candidate], Node] | None:
        if node.done:
            return [], node
        # A stuck climb may spend only part of what is left, so that backtracking has budget.
        cap = max(box[0] * 2 // 3, min(box[0], 100))
        improving = self._bfs(node, box, lambda n, s=node.score: n.score > s, cap)
        for tries, better in enumerate(improving, start=1):
            rest = self._climb(self._rebase(better), box)
            if rest is not None:
                return better.path() + rest[0], rest[1]
            if tries >= _ALTERNATIVES or box[0] <= 0:
                break
        return None

    def _rebase(self, node: Node) -> Node:
        """``node`` as a new root (its snapshot materialised, its ancestors dropped)."""
        snap = self.snapshot(node)
        return Node(node.view, node.score, node.done, node.elements, node.package, None, None, snap, 0)

    def reach(
        self, snapshot: bytes, known: dict[bytes, set[bytes]], budget: int
    ) -> tuple[list[Candidate], bytes] | None:
        """Breadth-first from ``snapshot`` to a state of a known plan (``known``: view digest → the
        exact keys with that view): the actions and that state's key. Only a state whose view matches
        pays for its exact key."""
        hit: list[bytes] = []

        def accept(node: Node) -> bool:
            keys = known.get(node.view)
            if keys:
                k = self.key(node)
                if k in keys:
                    hit.append(k)
                    return True
            return False

        start = self.root(snapshot)
        if accept(start):
            return [], hit[0]
        found = next(self._bfs(start, [budget], accept), None)
        if found is None:
            return None
        return found.path(), hit[-1]

    def trace(self, snapshot: bytes, path: list[Candidate]) -> list[tuple[bytes, bytes]]:
        """The (exact key, view digest) of every state along ``path`` from ``snapshot``, start first."""
        node = self.root(snapshot)
        out = [(self.key(node), node.view)]
        for candidate in path:
            node = self._rebase(self.child(node, candidate))
            out.append((self.key(node), node.view))
        return out


@functools.lru_cache(maxsize=_PARSED_DUMPS)
def _parsed(xml: str) -> tuple[UIElement, ...]:
    return tuple(parse_hierarchy(xml))


def shows(elements: tuple[UIElement, ...] | list[UIElement], answer: str) -> bool:
    """Whether the screen shows ``answer``: an element's text equal to it, or holding it as a whole
    phrase when it is long enough not to match by chance."""
    want = norm(answer)
    if not want:
        return False
    for e in elements:
        for text in (e.text, e.content_desc):
            got = norm(text)
            if got == want or (len(want) >= 4 and re.search(rf"(?<!\w){re.escape(want)}(?!\w)", got)):
                return True
    return False


def element_label(element: UIElement, elements: tuple[UIElement, ...]) -> str:
    """An element's name; for a row without text of its own, the texts drawn inside it."""
    if element.text or element.content_desc:
        return element.label
    if element.is_editable and element.hint:
        return element.hint
    inner = [e.text for e in elements if e.text and e is not element and _within(e, element)]
    return " · ".join(inner[:2]) if inner else element.label


def _within(inner: UIElement, outer: UIElement) -> bool:
    a, b = inner.bounds, outer.bounds
    return a.left >= b.left and a.right <= b.right and a.top >= b.top and a.bottom <= b.bottom


def _candidates(
    elements: tuple[UIElement, ...], spec: GoalSpec, size: tuple[int, int], package: str
) -> Iterator[Candidate]:
    seen: set[tuple[str, tuple[int, int]]] = set()
    if package == LAUNCHER:
        # From the launcher only the task's app is worth opening.
        for e in elements:
            if e.is_interactable and norm(e.label) == norm(spec.app_label):
                yield Candidate(
                    Action.from_pixels("click", size, xy=e.bounds.center), f"Open '{e.label}'", e.label
                )
                break
        return
    focused = next((e for e in elements if e.is_editable and e.focused), None)
    if focused is not None and not focused.text:
        for text in to_type(focused, elements, spec):
            yield Candidate(Action.type_text(text), f"Type '{text}'", focused.hint or focused.label)
    for e in elements:
        if not e.is_interactable or e.class_name.endswith("KeyboardView"):
            continue
        xy = e.bounds.center
        if topmost_at(elements, *xy) is not e:
            continue  # covered there (a dialog over the list): a tap would hit what is on top
        label = element_label(e, elements)
        if (e.clickable or e.checkable or e.is_editable) and ("click", xy) not in seen:
            seen.add(("click", xy))
            yield Candidate(Action.from_pixels("click", size, xy=xy), f"Click '{label}'", label)
        if e.long_clickable and not e.is_editable and ("long", xy) not in seen:
            seen.add(("long", xy))
            yield Candidate(Action.from_pixels("long_press", size, xy=xy), f"Long-press '{label}'", label)
    for e in elements:
        if e.scrollable and e.bounds.height > 300:
            b = e.bounds
            x = b.center[0]
            low, high = b.top + b.height * 3 // 4, b.top + b.height // 4
            yield Candidate(
                Action.from_pixels("swipe", size, xy=(x, low), xy2=(x, high)), "Scroll down", label_of(e)
            )
            yield Candidate(
                Action.from_pixels("swipe", size, xy=(x, high), xy2=(x, low)), "Scroll up", label_of(e)
            )
            break
    if focused is not None:
        yield Candidate(Action.system_button("Enter"), "Press Enter", focused.label)
    yield Candidate(Action.system_button("Back"), "Back", "")
    if package != spec.app:
        yield Candidate(Action.system_button("Home"), "Home", "")


def label_of(element: UIElement) -> str:
    return element.label or "list"
