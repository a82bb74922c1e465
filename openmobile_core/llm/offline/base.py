"""The offline backend's contract: one implementation per prompt id, returning the prompt's output record."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any, Protocol, TypeVar, runtime_checkable

In = TypeVar("In", contravariant=True)
Out = TypeVar("Out", covariant=True)


@runtime_checkable
class OfflineRole(Protocol[In, Out]):
    """Answers a prompt without a model: same input record in, same output record out.

    Implementations that need more than the input (the transition graph for a planner expert,
    say) take it in their constructor; stages register such instances on their ``ModelClient``.
    Randomness comes from the input (a ``seed`` field), so answers are reproducible.
    """

    prompt_id: str
    name: str  # recorded as the model, e.g. "offline" or "offline:planner"

    def run(self, inputs: In) -> Out: ...


class OfflineBackend:
    """The offline implementations a client can use, keyed by prompt id."""

    def __init__(self, impls: Iterable[OfflineRole[Any, Any]] = ()) -> None:
        self._impls: dict[str, OfflineRole[Any, Any]] = {}
        for impl in impls:
            self.register(impl)

    def register(self, impl: OfflineRole[Any, Any]) -> None:
        """Add or replace the implementation for ``impl.prompt_id``."""
        self._impls[impl.prompt_id] = impl

    def get(self, prompt_id: str) -> OfflineRole[Any, Any] | None:
        return self._impls.get(prompt_id)

    def prompt_ids(self) -> list[str]:
        return sorted(self._impls)

    def copy(self) -> OfflineBackend:
        return OfflineBackend(self._impls.values())
