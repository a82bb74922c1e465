"""Exploration policies behind one interface: the paper's random walk (with our scroll/back moves)
and a frontier policy.

The paper's part (appendix "Environment Exploration Algorithm", after OS-Genesis): sessions of 10
steps, each picking a random interactable element of the accessibility tree to click or type into,
and a blacklist of "non-interactable" elements (here: whose action changed nothing). Ours: the scroll up / scroll down / back moves, their
weights (element 10 against 3 each), long-press 1 in 10 on long-clickable elements, scroll offered
only where something scrolls (``explore/scroll.py``) and elements that leave the app blacklisted too.
"""

from __future__ import annotations

import random
from dataclasses import dataclass
from typing import Literal

from openmobile_core.config import ExploreConfig
from openmobile_core.explore.ledger import ExplorationLedger, pseudo_key
from openmobile_core.explore.observe import Observation
from openmobile_core.explore.scroll import ScrollKind, offered_by_hierarchy
from openmobile_core.ui.element import UIElement

MoveKind = Literal["click", "long_press", "type", "scroll_up", "scroll_down", "back"]

__all__ = [
    "Choices",
    "ExplorationLedger",
    "Frontier",
    "Move",
    "MoveKind",
    "Policy",
    "RandomWalk",
    "make_policy",
]


@dataclass(frozen=True, slots=True)
class Move:
    """What the policy decided: an action kind and, for element actions, the target element."""

    kind: MoveKind
    element: UIElement | None = None

    @property
    def signature(self) -> str | None:
        return self.element.signature() if self.element is not None else None


def _element_move(element: UIElement, cfg: ExploreConfig, rng: random.Random) -> Move:
    if element.is_editable:
        return Move("type", element)
    if element.long_clickable and (not element.clickable or rng.random() < cfg.long_press_ratio):
        return Move("long_press", element)
    return Move("click", element)


@dataclass(frozen=True, slots=True)
class Choices:
    """What a policy picks among on one screen: the candidate elements (interactable, not
    blacklisted) and the scroll moves offered (back is always there)."""

    elements: list[UIElement]
    scrolls: tuple[ScrollKind, ...]


class Policy:
    """An exploration policy: ``choose`` narrows the screen to the candidates (interactable, not
    blacklisted) and the scroll moves offered, then the policy's ``pick`` decides."""

    name = ""

    def __init__(self, cfg: ExploreConfig) -> None:
        self.cfg = cfg

    def choose(
        self,
        obs: Observation,
        ledger: ExplorationLedger,
        rng: random.Random,
        scrolls: tuple[ScrollKind, ...] | None = None,
    ) -> Move:
        """The next move on ``obs``. ``scrolls``: the scroll moves the screen offers (the session
        knows where its lists are); ``None`` means what the hierarchy alone tells."""
        candidates = [e for e in obs.interactable if e.signature() not in ledger.blacklist]
        offered = offered_by_hierarchy(obs.elements) if scrolls is None else scrolls
        return self.pick(obs, ledger, rng, Choices(candidates, offered))

    def pick(self, obs: Observation, ledger: ExplorationLedger, rng: random.Random, on: Choices) -> Move:
        """The next move among the candidates, the scrolls offered and back (``on``)."""
        raise NotImplementedError


class RandomWalk(Policy):
    """The paper's walk over the interactable, non-blacklisted elements (weight ``element_weight``,
    uniform among them), plus our moves: each offered scroll direction with ``scroll_weight`` and
    back with ``back_weight``."""

    name = "random"

    def pick(self, obs: Observation, ledger: ExplorationLedger, rng: random.Random, on: Choices) -> Move:
        kinds: list[str] = [*on.scrolls, "back"]
        weights = [self.cfg.scroll_weight] * (len(kinds) - 1) + [self.cfg.back_weight]
        if on.elements:
            kinds.insert(0, "element")
            weights.insert(0, self.cfg.element_weight)
        kind = rng.choices(kinds, weights=weights)[0]
        if kind == "element":
            return _element_move(rng.choice(on.elements), self.cfg, rng)
        return Move(kind)  # type: ignore[arg-type]


class Frontier(Policy):
    """Prefer what this app has never been tried on: untried elements first, then the least tried.
    Back and the offered scrolls on a screen count as pseudo-elements of that screen, so they get
    tried too (their tries are counted in the ledger, never blacklisted)."""

    name = "frontier"

    def pick(self, obs: Observation, ledger: ExplorationLedger, rng: random.Random, on: Choices) -> Move:
        options: list[tuple[str, Move | None, UIElement | None]] = [
            (e.signature(), None, e) for e in on.elements
        ]
        pseudo: list[MoveKind] = ["back", *sorted(on.scrolls)]
        for kind in pseudo:
            options.append((self.pseudo_key(Move(kind), obs), Move(kind), None))

        # Elements before scroll/back at equal try counts: leaving a screen early wastes the budget.
        def rank(option: tuple[str, Move | None, UIElement | None]) -> tuple[int, bool]:
            return (ledger.tried[option[0]], option[2] is None)

        least = min(rank(o) for o in options)
        pool = [o for o in options if rank(o) == least]
        _key, move, element = rng.choice(pool)
        if element is not None:
            return _element_move(element, self.cfg, rng)
        assert move is not None
        return move

    @staticmethod
    def pseudo_key(move: Move, obs: Observation) -> str:
        return pseudo_key(move.kind, obs.elements, obs.package)


def make_policy(cfg: ExploreConfig) -> Policy:
    if cfg.policy == "frontier":
        return Frontier(cfg)
    return RandomWalk(cfg)
