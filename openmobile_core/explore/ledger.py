"""What exploration knows about an app across the sessions of a shard: the blacklist and try counts.

One update rule (``ExplorationLedger.record``) serves the live walk and the replay of stored
transitions, so a shard resumed after a fault starts from exactly the ledger an uninterrupted shard
would have at that point.
"""

from __future__ import annotations

import hashlib
from collections import Counter
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

from openmobile_core.explore.observe import interactable
from openmobile_core.store.records.exploration import StepHistory
from openmobile_core.ui.element import UIElement
from openmobile_core.ui.hierarchy import parse_hierarchy


def screen_key(elements: Iterable[UIElement], package: str) -> str:
    """A screen as the frontier tells screens apart: the set of its interactable elements."""
    sigs = sorted({e.signature() for e in interactable(elements)})
    return hashlib.sha1(("|".join(sigs) + package).encode()).hexdigest()[:12]


def pseudo_key(kind: str, elements: Sequence[UIElement], package: str) -> str:
    """The try-count key of a move without a target element (scroll, back) on a screen."""
    return f"{kind}@{screen_key(elements, package)}"


@dataclass
class ExplorationLedger:
    """What a policy may know about the app so far (shared by the sessions of one shard).

    ``blacklist`` holds element signatures only (the paper's blacklist): elements whose action
    changed nothing or took the walk out of the app. ``tried`` counts tries of elements (by
    signature) and of scroll/back moves (by ``pseudo_key``)."""

    blacklist: set[str] = field(default_factory=set)
    tried: Counter[str] = field(default_factory=Counter)

    def record(self, key: str, *, is_element: bool, changed: bool, left_app: bool) -> bool:
        """Count one try of ``key``; True when this try put an element on the blacklist."""
        self.tried[key] += 1
        if is_element and (not changed or left_app) and key not in self.blacklist:
            self.blacklist.add(key)
            return True
        return False

    def copy(self) -> ExplorationLedger:
        """An independent copy: a session plays on one, so a session that dies changes nothing."""
        return ExplorationLedger(set(self.blacklist), Counter(self.tried))

    @classmethod
    def replay(cls, history: Iterable[StepHistory]) -> ExplorationLedger:
        """The ledger after the stored steps, in the order they were taken."""
        ledger = cls()
        parsed: dict[str, list[UIElement]] = {}  # each distinct hierarchy parsed once (no-op steps repeat it)
        for h in history:
            if h.target_signature is not None:
                key = h.target_signature
            else:
                if h.from_hierarchy not in parsed:
                    parsed[h.from_hierarchy] = parse_hierarchy(h.from_hierarchy)
                key = pseudo_key(h.action_type, parsed[h.from_hierarchy], h.from_package)
            ledger.record(
                key, is_element=h.target_signature is not None, changed=h.changed, left_app=h.left_app
            )
        return ledger
