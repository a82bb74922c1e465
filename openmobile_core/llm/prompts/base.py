"""The prompt contract: an id and version, a schema, and prompt building kept apart from parsing.

As in distilabel, ``format_input`` turns a typed input record into chat messages and
``format_output`` turns the validated reply into the typed output record the stage consumes.
The same output records are what offline implementations return, so a stage cannot tell (and
need not care) which backend answered — only ``llm_calls.model`` says.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import ClassVar, Generic, TypeVar

from pydantic import BaseModel, ConfigDict

from openmobile_core.config import ROLES
from openmobile_core.llm.messages import Message
from openmobile_core.llm.structured import parse_reply, reask_message

In = TypeVar("In")
Out = TypeVar("Out")


class Reply(BaseModel):
    """Base of a prompt's reply schema: keys a model adds beyond the schema are ignored, not errors."""

    model_config = ConfigDict(extra="ignore")


class Prompt(ABC, Generic[In, Out]):
    """One prompt. Bump ``version`` whenever the text or schema changes: it is part of the cache key."""

    id: ClassVar[str]
    version: ClassVar[str]
    role: ClassVar[str]  # the role that runs it unless the caller names another
    schema: ClassVar[type[BaseModel]]

    def __init_subclass__(
        cls,
        *,
        id: str | None = None,
        version: str | None = None,
        role: str | None = None,
        schema: type[BaseModel] | None = None,
        **kwargs: object,
    ) -> None:
        """A prompt declares who it is in its class line, checked once here:
        ``class MonitorPrompt(Prompt[MonitorInput, MonitorVerdict], id="monitor", version="1",
        role="monitor", schema=VerdictOut)``."""
        super().__init_subclass__(**kwargs)
        given = {"id": id, "version": version, "role": role, "schema": schema}
        for name, value in given.items():
            if value is not None:
                setattr(cls, name, value)
        if id is None:
            return  # an intermediate base, or a prompt written with class attributes
        missing = [name for name in ("id", "version", "role", "schema") if not getattr(cls, name, None)]
        if missing:
            raise TypeError(f"prompt {cls.__name__} ({id!r}) lacks {', '.join(missing)}")
        if role not in ROLES:
            raise TypeError(
                f"prompt {cls.__name__} ({id!r}): unknown role {role!r}; roles are {', '.join(ROLES)}"
            )
        if not (isinstance(cls.schema, type) and issubclass(cls.schema, BaseModel)):
            raise TypeError(f"prompt {cls.__name__} ({id!r}): schema must be a pydantic model class")

    @abstractmethod
    def format_input(self, inputs: In) -> list[Message]:
        """The chat messages for ``inputs``."""

    @abstractmethod
    def format_output(self, parsed: BaseModel, inputs: In) -> Out:
        """The output record from a validated reply; may raise ``OutputInvalid`` to trigger a re-ask."""

    def parse(self, text: str, inputs: In) -> Out:
        """Reply text → output record; raises ``OutputInvalid`` with a message fit for a re-ask."""
        return self.format_output(parse_reply(self.schema, text), inputs)

    def reask(self, problem: str) -> Message:
        """The follow-up turn after an unusable reply (a prompt whose reply is not JSON overrides it)."""
        return reask_message(problem)

    def __repr__(self) -> str:
        return f"<prompt {self.id} v{self.version}>"


def numbered(lines: list[str] | tuple[str, ...], indent: str = "  ") -> str:
    return "\n".join(f"{indent}{i}. {line}" for i, line in enumerate(lines, 1)) or f"{indent}(none)"


def history_block(history: tuple[str, ...] | list[str]) -> str:
    """Action history as numbered steps, or a note that nothing happened yet."""
    if not history:
        return "(no actions yet: this is the first step)"
    return "\n".join(f"Step {i}: {h}" for i, h in enumerate(history, 1))
