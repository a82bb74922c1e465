"""Exploration policies behind one interface: the paper's weighted random walk and a frontier policy."""

from __future__ import annotations

import hashlib
import random
from collections import Counter
from dataclasses import dataclass, field
from typing import Literal, Protocol

from openmobile_core.config import ExploreConfig
from openmobile_core.explore.observe import Observation
from openmobile_core.ui.element import UIElement

MoveKind = Literal["click", "long_press", "type", "scroll_up", "scroll_down", "back"]


@dataclass(frozen=True, slots=True)
class Move:
    """What the policy decided: an action kind and, for element actions, the target element."""

    kind: MoveKind
    element: UIElement | None = None

    @property
    def signature(self) -> str | None:
        return self.element.signature() if self.element is not None else None


@dataclass
class ExplorationLedger:
    """What a policy may know about the app so far (shared by the sessions of one shard): the
    blacklist and how often each element or pseudo-move has been tried."""

    blacklist: set[str] = field(default_factory=set)
    tried: Counter[str] = field(default_factory=Counter)


class Policy(Protocol):
    name: str

    def choose(self, obs: Observation, ledger: ExplorationLedger, rng: random.Random) -> Move: ...


def _element_move(element: UIElement, cfg: ExploreConfig, rng: random.Random) -> Move:
    if element.is_editable:
        return Move("type", element)
    if element.long_clickable and (not element.clickable or rng.random() < cfg.long_press_ratio):
        return Move("long_press", element)
    return Move("click", element)


def _candidates(obs: Observation, ledger: ExplorationLedger) -> list[UIElement]:
    return [e for e in obs.interactable if e.signature() not in ledger.blacklist]


class RandomWalk:
    """The paper's walk: element actions weight 10 (uniform over elements), scroll up / scroll down /
    back weight 3 each; long-press 1 in 10 on long-clickable elements; editable fields get typed text."""

    name = "random"

    def __init__(self, cfg: ExploreConfig) -> None:
        self.cfg = cfg

    def choose(self, obs: Observation, ledger: ExplorationLedger, rng: random.Random) -> Move:
        elements = _candidates(obs, ledger)
        kinds: list[str] = ["scroll_up", "scroll_down", "back"]
        weights = [self.cfg.scroll_weight, self.cfg.scroll_weight, self.cfg.back_weight]
        if elements:
            kinds.insert(0, "element")
            weights.insert(0, self.cfg.element_weight)
        kind = rng.choices(kinds, weights=weights)[0]
        if kind == "element":
            return _element_move(rng.choice(elements), self.cfg, rng)
        return Move(kind)  # type: ignore[arg-type]


def _screen_key(obs: Observation) -> str:
    sigs = sorted({e.signature() for e in obs.interactable})
    return hashlib.sha1(("|".join(sigs) + obs.package).encode()).hexdigest()[:12]


class Frontier:
    """Prefer what this app has never been tried on: untried elements first, then the least tried.
    Scrolls and back on a screen count as pseudo-elements of that screen, so they get tried too."""

    name = "frontier"

    def __init__(self, cfg: ExploreConfig) -> None:
        self.cfg = cfg

    def choose(self, obs: Observation, ledger: ExplorationLedger, rng: random.Random) -> Move:
        screen = _screen_key(obs)
        options: list[tuple[str, Move | None, UIElement | None]] = [
            (e.signature(), None, e) for e in _candidates(obs, ledger)
        ]
        scrollable = any(e.scrollable for e in obs.elements)
        pseudo: list[MoveKind] = ["back"] + (["scroll_down", "scroll_up"] if scrollable else [])
        for kind in pseudo:
            key = f"{kind}@{screen}"
            if key not in ledger.blacklist:
                options.append((key, Move(kind), None))

        # Elements before scroll/back at equal try counts: leaving a screen early wastes the budget.
        def rank(option: tuple[str, Move | None, UIElement | None]) -> tuple[int, bool]:
            return (ledger.tried[option[0]], option[2] is None)

        least = min(rank(o) for o in options)
        pool = [o for o in options if rank(o) == least]
        key, move, element = rng.choice(pool)
        if element is not None:
            return _element_move(element, self.cfg, rng)
        assert move is not None
        return move

    @staticmethod
    def pseudo_key(move: Move, obs: Observation) -> str:
        return f"{move.kind}@{_screen_key(obs)}"


def make_policy(cfg: ExploreConfig) -> Policy:
    if cfg.policy == "frontier":
        return Frontier(cfg)
    return RandomWalk(cfg)
